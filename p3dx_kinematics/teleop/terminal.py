"""
The keyboard of the controlling terminal, read without blocking: ``TerminalKeySource``.

No ROS here: teleop_keyboard and ``p3dx_demo teleop`` poll it (``poll()``), tests give them
any other object with that method (``teleop.keys.QueueKeySource``).
"""

import contextlib
import os
import select
import sys
import termios
import time

from p3dx_kinematics.teleop import keys as teleop_keys


class TerminalKeySource:
    """
    The keyboard of the controlling terminal, read without blocking.

    Use it as a context manager: entering puts the terminal in raw mode (no echo, no
    line buffering, Ctrl-C arrives as a key instead of a signal), leaving restores the
    saved settings whatever happens in between. Raises ``termios.error`` if the stream
    is not a terminal.
    """

    def __init__(self, stream=None, esc_timeout_s=teleop_keys.DEFAULT_ESC_TIMEOUT_S):
        """Read from ``stream`` (default ``sys.stdin``)."""
        self._stream = stream if stream is not None else sys.stdin
        self._fd = None
        self._saved_attributes = None
        self._decoder = teleop_keys.KeyDecoder(esc_timeout_s)

    def __enter__(self):
        """Save the terminal settings and switch to raw input; return self."""
        self._fd = self._stream.fileno()
        self._saved_attributes = termios.tcgetattr(self._fd)
        raw = termios.tcgetattr(self._fd)
        raw[0] &= ~(termios.IXON | termios.ICRNL | termios.INLCR | termios.IGNCR)
        raw[3] &= ~(termios.ICANON | termios.ECHO | termios.ISIG | termios.IEXTEN)
        raw[6][termios.VMIN] = 0
        raw[6][termios.VTIME] = 0
        # Output processing stays on: '\n' still returns the cursor to column 0.
        termios.tcsetattr(self._fd, termios.TCSADRAIN, raw)
        return self

    def __exit__(self, *exc_info):
        """Restore the saved terminal settings."""
        self.restore()
        return False

    def restore(self):
        """Put the terminal back as it was (safe to call more than once, and once it closed)."""
        if self._saved_attributes is not None:
            saved, self._saved_attributes = self._saved_attributes, None
            # A terminal that closed (SIGHUP) has no settings left to restore: EIO.
            with contextlib.suppress(termios.error, OSError):
                termios.tcsetattr(self._fd, termios.TCSADRAIN, saved)

    def poll(self):
        """Return the key names typed since the last call; never blocks."""
        keys = []
        while select.select([self._fd], [], [], 0.0)[0]:
            try:
                data = os.read(self._fd, 1024)
            except OSError:  # EIO: the terminal closed
                data = b''
            if not data:  # readable but empty: the terminal hung up
                keys.append(teleop_keys.KEY_EOF)
                break
            keys.extend(self._decoder.feed(data, time.monotonic()))
        keys.extend(self._decoder.flush(time.monotonic()))
        return keys
