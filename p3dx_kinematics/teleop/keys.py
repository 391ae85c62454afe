"""
Decode the bytes a terminal sends for key presses into key names; no ROS, no terminal I/O.

A terminal in raw mode sends printable keys as themselves and the arrow keys as escape
sequences: ``ESC [ A`` (up), ``ESC [ B`` (down), ``ESC [ C`` (right), ``ESC [ D`` (left),
or ``ESC O A`` ... in "application cursor" mode, and ``ESC [ 1 ; 5 A`` with a modifier
(Ctrl, Shift, ...). One ``read()`` may end in the middle of a sequence, so the decoder is
incremental: it keeps the unfinished part and completes it with the next bytes.

The Esc key alone sends a bare ``ESC`` byte, the same byte that starts a sequence. The
decoder cannot know at once which one it is: it reports ``esc`` once ``esc_timeout_s``
has passed with nothing after it (``flush(now_s)``). Time is passed in by the caller, so
the decoder never blocks and tests need no real clock.
"""

import collections

KEY_UP = 'up'
KEY_DOWN = 'down'
KEY_LEFT = 'left'
KEY_RIGHT = 'right'
KEY_HOME = 'home'
KEY_END = 'end'
KEY_ESC = 'esc'
KEY_ENTER = 'enter'
KEY_TAB = 'tab'
KEY_BACKSPACE = 'backspace'
KEY_CTRL_C = 'ctrl-c'
KEY_CTRL_D = 'ctrl-d'
KEY_UNKNOWN = 'unknown'
"""A complete escape sequence the decoder does not name (F-keys, Insert, ...)."""
KEY_EOF = 'eof'
"""The terminal went away (a read returned no bytes); emitted by key sources, not the decoder."""

DEFAULT_ESC_TIMEOUT_S = 0.05
"""Long enough for the rest of a sequence to arrive over ssh, short enough not to be felt."""

_ESC = 0x1b
_CSI_FINAL_KEYS = {'A': KEY_UP, 'B': KEY_DOWN, 'C': KEY_RIGHT, 'D': KEY_LEFT,
                   'H': KEY_HOME, 'F': KEY_END}
_TILDE_KEYS = {'1': KEY_HOME, '7': KEY_HOME, '4': KEY_END, '8': KEY_END}
_CONTROL_KEYS = {0x03: KEY_CTRL_C, 0x04: KEY_CTRL_D, 0x09: KEY_TAB, 0x0a: KEY_ENTER,
                 0x0d: KEY_ENTER, 0x08: KEY_BACKSPACE, 0x7f: KEY_BACKSPACE}
_MAX_SEQUENCE_BYTES = 16
"""A longer "sequence" is garbage: give up on it rather than buffer without bound."""


class KeyDecoder:
    """
    Turn terminal bytes into key names, one ``feed`` at a time.

    Key names: the character itself for printable keys (``'w'``, ``'W'``, ``' '``,
    ``'+'``), and the ``KEY_*`` constants of this module for the others.
    """

    def __init__(self, esc_timeout_s=DEFAULT_ESC_TIMEOUT_S):
        """Start with nothing pending; a lone Esc is reported ``esc_timeout_s`` [s] after it."""
        if not esc_timeout_s >= 0.0:
            raise ValueError(f'esc_timeout_s must be >= 0, got {esc_timeout_s!r}')
        self._esc_timeout_s = float(esc_timeout_s)
        self._pending = bytearray()
        self._pending_since_s = None
        self._utf8 = bytearray()

    @property
    def pending(self):
        """Return whether an unfinished escape sequence is waiting for more bytes."""
        return bool(self._pending)

    def feed(self, data, now_s):
        """
        Decode ``data`` (bytes) received at ``now_s`` [s]; return the completed key names.

        An escape sequence left unfinished stays pending until the next ``feed`` or until
        ``flush`` finds it older than the Esc timeout.
        """
        keys = self.flush(now_s)
        for byte in bytes(data):
            if byte == _ESC and len(self._pending) > 1:
                # A new sequence starts inside an unfinished one: drop the broken one.
                keys.extend(self._finish(KEY_UNKNOWN))
                self._start_sequence(now_s)
            elif self._pending:
                self._pending.append(byte)
                keys.extend(self._try_complete_sequence())
            elif byte == _ESC:
                self._start_sequence(now_s)
            else:
                keys.extend(self._plain_byte(byte))
        return keys

    def flush(self, now_s):
        """Return ``['esc']`` (plus any keys after it) if a lone Esc has timed out, else ``[]``."""
        if not self._pending or now_s - self._pending_since_s < self._esc_timeout_s:
            return []
        rest = bytes(self._pending[1:])
        self._pending.clear()
        self._pending_since_s = None
        # What followed the Esc (only possible for a cut-off sequence) is decoded as keys.
        return [KEY_ESC] + self.feed(rest, now_s)

    def _start_sequence(self, now_s):
        self._pending = bytearray([_ESC])
        self._pending_since_s = now_s

    def _plain_byte(self, byte):
        if byte in _CONTROL_KEYS:
            return [_CONTROL_KEYS[byte]]
        if byte < 0x20:
            return [KEY_UNKNOWN]
        if byte < 0x80 and not self._utf8:
            return [chr(byte)]
        # A UTF-8 multi-byte character (e.g. 'ñ' on a Spanish keyboard): collect it whole.
        self._utf8.append(byte)
        try:
            character = self._utf8.decode('utf-8')
        except UnicodeDecodeError:
            if len(self._utf8) < 4:
                return []
            self._utf8.clear()
            return [KEY_UNKNOWN]
        self._utf8.clear()
        return [character]

    def _try_complete_sequence(self):
        """Return the keys of the pending sequence if it is complete, else ``[]``."""
        sequence = self._pending
        if len(sequence) < 2:
            return []
        introducer = sequence[1]
        if introducer == _ESC:
            # Esc pressed twice: the first one is a lone Esc, the second may start a sequence.
            since = self._pending_since_s
            self._pending = bytearray([_ESC])
            self._pending_since_s = since
            return [KEY_ESC]
        if introducer == ord('O'):
            if len(sequence) < 3:
                return []
            return self._finish(_CSI_FINAL_KEYS.get(chr(sequence[2]), KEY_UNKNOWN))
        if introducer != ord('['):
            # Alt+key sends ESC then the key: report both rather than lose the key.
            self._finish(None)
            return [KEY_ESC] + self._plain_byte(introducer)
        last = sequence[-1]
        if len(sequence) > 2 and 0x40 <= last <= 0x7e:
            return self._finish(self._csi_key(bytes(sequence[2:-1]).decode('ascii', 'replace'),
                                              chr(last)))
        if len(sequence) >= _MAX_SEQUENCE_BYTES or not 0x20 <= last <= 0x7e:
            return self._finish(KEY_UNKNOWN)
        return []

    @staticmethod
    def _csi_key(parameters, final):
        if final == '~':
            return _TILDE_KEYS.get(parameters.split(';')[0], KEY_UNKNOWN)
        return _CSI_FINAL_KEYS.get(final, KEY_UNKNOWN)

    def _finish(self, key):
        self._pending.clear()
        self._pending_since_s = None
        return [] if key is None else [key]


def decode_keys(data, esc_timeout_s=DEFAULT_ESC_TIMEOUT_S):
    r"""
    Decode one complete chunk of bytes; a trailing lone Esc counts as pressed.

    A convenience for tests and one-shot use: ``decode_keys(b'\x1b[Aw')`` is
    ``['up', 'w']``.
    """
    decoder = KeyDecoder(esc_timeout_s)
    keys = decoder.feed(data, 0.0)
    return keys + decoder.flush(float('inf'))


class QueueKeySource:
    """
    A key source fed by code instead of a keyboard: for tests and in-process demos.

    Same interface as the terminal reader: ``poll()`` returns the key names that arrived
    since the previous call and never blocks.
    """

    def __init__(self):
        """Start empty."""
        self._keys = collections.deque()

    def push(self, *keys):
        """Queue ``keys`` (key names) to be returned by the next ``poll``."""
        self._keys.extend(keys)

    def __len__(self):
        """Return how many keys wait for the next ``poll``."""
        return len(self._keys)

    def poll(self):
        """Return and forget the queued key names."""
        keys = list(self._keys)
        self._keys.clear()
        return keys
