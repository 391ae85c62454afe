r"""
A small model of an 80-column terminal, for the tests that read a teleop screen in a pty.

It knows what the teleop and rcutils send: printable text with autowrap (xterm's: the
cursor waits at the last column and wraps on the next character), ``\r``, ``\n``,
``ESC [ K`` (clear to the end of the line) and other CSI sequences (colours), which it
ignores. Rows are never dropped (an endless scrollback), and every row that a wrap
started is remembered, so a test can tell a line that fits from one that wrapped.
"""

import re

_CSI = re.compile(r'\x1b\[[0-9;?]*[@-~]')


class TerminalModel:
    """The rows a terminal ``columns`` wide shows after ``feed``-ing it output."""

    def __init__(self, columns=80, onlcr=False):
        r"""
        Start with one empty row and the cursor at its start.

        ``onlcr``: a newline also returns the cursor to column 0, as a terminal's output
        processing does (output read from a pty master has had it already: ``\r\n``).
        """
        self.columns = columns
        self.onlcr = onlcr
        self.rows = [[]]
        self.wrapped_rows = set()
        """Indices of the rows that an autowrap began (the previous row overflowed)."""
        self._row = 0
        self._column = 0
        self._wrap_pending = False

    def feed(self, text):
        """Interpret ``text`` (str) as terminal output."""
        position = 0
        while position < len(text):
            match = _CSI.match(text, position)
            if match:
                if match.group().endswith('K'):
                    del self.rows[self._row][self._column:]
                position = match.end()
                continue
            character = text[position]
            position += 1
            if character == '\r':
                self._column, self._wrap_pending = 0, False
            elif character == '\n':
                self._new_row()
                self._wrap_pending = False
                if self.onlcr:
                    self._column = 0
            elif character == '\x1b' or ord(character) < 0x20:
                continue
            else:
                self._put(character)

    def _new_row(self):
        self._row += 1
        if self._row == len(self.rows):
            self.rows.append([])

    def _put(self, character):
        if self._wrap_pending:
            self._new_row()
            self.wrapped_rows.add(self._row)
            self._column, self._wrap_pending = 0, False
        row = self.rows[self._row]
        row.extend(' ' * (self._column - len(row)))
        if self._column < len(row):
            row[self._column] = character
        else:
            row.append(character)
        if self._column == self.columns - 1:
            self._wrap_pending = True
        else:
            self._column += 1

    def lines(self):
        """Return every row as a string (trailing blanks removed)."""
        return [''.join(row).rstrip() for row in self.rows]

    @property
    def cursor_line(self):
        """Return the row the cursor is on: the teleop's status line."""
        return ''.join(self.rows[self._row]).rstrip()

    def line_fits(self, index):
        """Return whether row ``index`` did not overflow into the next row."""
        return index + 1 not in self.wrapped_rows
