r"""
The teleop terminal: lines scroll up above one status line that stays at the bottom.

``TeleopScreen`` owns the status line. It is redrawn in place (``\r`` ... ``ESC [ K``),
cut to the terminal's width less one column so that it never wraps, and every other line
(the key map, notes, log lines) is written above it: clear the status line, write the
line and a newline, draw the status again. One lock serialises the writers (the node's
timers and the log pump).

``StderrThroughScreen`` sends the process's file descriptor 2 through the screen while
the teleop screen is active. rclpy's console logging is C code (rcutils) writing to fd 2,
as are Python's ``sys.stderr`` and every node of an in-process demo; a Python-level
handler would not see the C writes, a pipe on fd 2 sees them all. A thread reads the
pipe and writes each complete line above the status line, to the original stderr.
"""

import os
import sys
import threading

DEFAULT_COLUMNS = 80
"""Width assumed when the output is not a terminal (or its size is unknown)."""
_CLEAR_LINE = '\r\x1b[K'


class TeleopScreen:
    """
    A status line at the bottom of ``stream`` (a text stream on a terminal), lines above.

    A write that fails (the terminal went away) turns the screen off instead of raising.
    """

    def __init__(self, stream, columns=None):
        """Draw on ``stream``; ``columns`` fixes the width (default: the terminal's)."""
        self._stream = stream
        self._columns = columns
        self._lock = threading.RLock()
        self._status = None

    @property
    def columns(self):
        """Return the width [characters] of the terminal (DEFAULT_COLUMNS if unknown)."""
        if self._columns is not None:
            return self._columns
        try:
            return os.get_terminal_size(self._stream.fileno()).columns or DEFAULT_COLUMNS
        except (AttributeError, OSError, ValueError):
            return DEFAULT_COLUMNS

    def fit(self, text):
        """Return ``text`` cut to one column less than the width: it can never wrap."""
        return text[:max(1, self.columns - 1)]

    def show_status(self, text):
        """Draw ``text`` as the status line, in place of the previous one."""
        with self._lock:
            self._status = self.fit(text)
            self._write('\r' + self._status + '\x1b[K')

    def write_lines(self, lines, fd=None):
        """
        Write ``lines`` (strings without newlines) above the status line.

        The screen's own lines are cut to the width like the status line. ``fd``: write
        them whole to this file descriptor instead (the original stderr, for log lines),
        the status line being cleared and redrawn on the stream.
        """
        with self._lock:
            if fd is None:
                self._write(_CLEAR_LINE + ''.join(self.fit(line) + '\n' for line in lines))
            else:
                if self._status is not None:
                    self._write(_CLEAR_LINE)
                try:
                    os.write(fd, ''.join(line + '\n' for line in lines).encode(errors='replace'))
                except OSError:
                    pass
            if self._status is not None:
                self._write('\r' + self._status + '\x1b[K')

    def end(self):
        """Leave the status line as it is and move to a new line (the screen is done)."""
        with self._lock:
            if self._status is not None:
                self._write('\n')
                self._status = None

    def _write(self, text):
        if self._stream is None:
            return
        try:
            self._stream.write(text)
            self._stream.flush()
        except (OSError, ValueError):
            self._stream = None


class StderrThroughScreen:
    """
    While entered, route file descriptor 2 through ``screen.write_lines``.

    Does nothing when fd 2 is not a terminal (logs going to a file or a pipe cannot spoil
    the screen). Leaving restores fd 2 and writes what was still in the pipe.
    """

    def __init__(self, screen):
        """Prepare to route stderr above ``screen``'s status line."""
        self._screen = screen
        self._saved_fd = None
        self._thread = None

    @property
    def active(self):
        """Return whether fd 2 goes through the screen now."""
        return self._saved_fd is not None

    def __enter__(self):
        """Put a pipe on fd 2 and start the thread that copies it above the status line."""
        if not os.isatty(2):
            return self
        sys.stderr.flush()
        self._saved_fd = os.dup(2)
        read_fd, write_fd = os.pipe()
        os.dup2(write_fd, 2)
        os.close(write_fd)
        self._thread = threading.Thread(target=self._pump, args=(read_fd,),
                                        name='teleop stderr', daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc_info):
        """Give fd 2 back; the pipe's end closes, the thread writes the rest and ends."""
        if self._saved_fd is None:
            return False
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        os.dup2(self._saved_fd, 2)
        self._thread.join(5.0)
        os.close(self._saved_fd)
        self._saved_fd = None
        return False

    def _pump(self, read_fd):
        pending = b''
        try:
            while True:
                data = os.read(read_fd, 65536)
                if not data:
                    break
                pending += data
                *lines, pending = pending.split(b'\n')
                if lines:
                    self._screen.write_lines([line.decode(errors='replace').rstrip('\r')
                                              for line in lines], fd=self._saved_fd)
            if pending:
                self._screen.write_lines([pending.decode(errors='replace')],
                                         fd=self._saved_fd)
        finally:
            os.close(read_fd)
