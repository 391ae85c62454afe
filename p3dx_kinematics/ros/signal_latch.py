"""
SIGINT, SIGTERM and SIGHUP as requests to stop, never as exceptions out of nowhere.

Only the standard library here: an executable installs its latch on its first line
(``p3dx_kinematics.ros.executables``), before rclpy, numpy or Qt load, and keeps it to its
last. Python's own SIGINT handler raises KeyboardInterrupt in whatever code runs when the
signal comes; with rclpy that may be Python called from C++ (a callback of the executor,
a destructor), where the exception cannot pass and the process aborts
(``terminate called after throwing an instance of 'pybind11::error_already_set'``). So
that handler never comes back while the process lives, and the latch's own handler raises
only inside an ``abortable()`` block: Python code of the main thread that nothing but
Python and matplotlib is under (drawing the figures).

The contract (docs/reliability.md, "Signals"): the first signal asks the process to stop;
the second is noted ("still finishing") and not obeyed; the third and later ask to abort
what is left, which happens at the next check (``abort_requested()``,
``abort_if_requested()``, between two video frames, after the data files) or at once in an
``abortable()`` block. ``received`` is the first signal's number, or None.
"""

import contextlib
import os
import signal
import sys
import threading

from p3dx_kinematics.ros.launch_parent import LAUNCH_PID_VARIABLE

EXIT_INTERRUPTED = 130
"""Exit code of Ctrl-C (SIGINT); SIGTERM gives 143 and SIGHUP 129 (128 + the signal)."""


class SignalLatch:
    """
    The process's handler of SIGINT, SIGTERM and SIGHUP (see the module's docstring).

    ``installed`` is the latch whose handlers are installed (a process has one), or None.
    Under the package's launch files each Ctrl-C reaches a node twice, from the terminal
    and from launch: there the abort comes with the fourth signal (``abort_count``), which
    is again the third Ctrl-C.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
    ABORT_COUNT = 3
    installed = None

    def __init__(self):
        """Install the handlers (main thread only)."""
        self.received = None
        self.count = 0
        self._bytes_read = self._handler_calls = 0
        self.abort_count = self.ABORT_COUNT + (LAUNCH_PID_VARIABLE in os.environ)
        self._abortable = 0
        self._sheltered = 0
        # Python runs a handler once for all the signals that came while it was in C code
        # (rclpy waiting): its wakeup fd gets one byte per signal delivered, so counting
        # those bytes counts every Ctrl-C, however close together they came.
        self._deliveries, writer = os.pipe2(os.O_NONBLOCK | os.O_CLOEXEC)
        self._previous_wakeup = signal.set_wakeup_fd(writer, warn_on_full_buffer=False)
        self._writer = writer
        self._previous = {number: signal.signal(number, self._on_signal)
                          for number in self.SIGNALS}
        SignalLatch.installed = self

    @classmethod
    def obtain(cls):
        """
        Return ``(latch, made)``: the installed latch, or a new one (``made`` True).

        A caller that made it uninstalls it when it is done; one that found it leaves it:
        the executable installed it for the life of the process.
        """
        if cls.installed is not None:
            return cls.installed, False
        return cls(), True

    def uninstall(self):
        """
        Put back the handlers that were there before, for an in-process caller that goes on.

        Never while rclpy objects of this process may still run Python code: Python's own
        handler would then raise KeyboardInterrupt inside them.
        """
        for number, handler in self._previous.items():
            signal.signal(number, handler)
        signal.set_wakeup_fd(self._previous_wakeup)
        os.close(self._writer)
        os.close(self._deliveries)
        if SignalLatch.installed is self:
            SignalLatch.installed = None

    @property
    def stop_requested(self):
        """Return whether a signal asked the process to stop."""
        return self.received is not None

    @property
    def abort_requested(self):
        """Return whether a third signal asked to abort what is left."""
        return self.count >= self.abort_count

    @property
    def exit_code(self):
        """Return the conventional exit code of the first signal (128 + its number)."""
        return 128 + int(self.received)

    def note(self, signal_number):
        """Take ``signal_number`` as if it had come (a launch that is gone: SIGHUP)."""
        self._bytes_read += 1  # its delivery, which the pipe will not show
        self._on_signal(signal_number, None)

    def _delivered(self):
        """Return how many of the latch's signals were delivered since the last call."""
        count = 0
        with contextlib.suppress(BlockingIOError):  # read them all
            while data := os.read(self._deliveries, 4096):
                count += sum(byte in self.SIGNALS for byte in data)
        return count

    def _on_signal(self, signal_number, _frame):
        # One byte a delivery on the wakeup pipe: several signals that came while Python
        # waited in C run the handler once (same kind) or run it once each after one read
        # took all their bytes (different kinds). So the count is the bytes read, and never
        # less than the handler's calls (a wakeup pipe someone else replaced).
        self._bytes_read += self._delivered()
        self._handler_calls += 1
        self.count = max(self._bytes_read, self._handler_calls)
        name = signal.Signals(signal_number).name
        if self.received is None:
            self.received = signal_number
        elif self.count < self.abort_count:
            # Under launch the second one is launch's copy of the first Ctrl-C: not news.
            launch_copies = self.abort_count - self.ABORT_COUNT
            if self.count > 1 + launch_copies:
                say(f'{name}: still finishing (saving, stopping the robot); send it '
                    f'{self.abort_count - self.count} more time(s) to abort')
        elif self._abortable and not self._sheltered:
            raise KeyboardInterrupt
        elif self.count == self.abort_count:
            say(f'{name}: aborting what is left once the data files are written')

    @contextlib.contextmanager
    def abortable(self):
        """
        Run a block that a third signal ends at once with KeyboardInterrupt (main thread).

        For pure Python work of the main thread with no rclpy call under it (the figures).
        Entered after the third signal, it raises at once. In another thread it is a plain
        block: signals reach the main thread only.
        """
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        if self.abort_requested and not self._sheltered:
            raise KeyboardInterrupt
        self._abortable += 1
        try:
            yield
        finally:
            self._abortable -= 1

    @contextlib.contextmanager
    def sheltered(self, obey_after=True):
        """
        Run a block that no signal cuts short, even inside an ``abortable()`` block.

        With ``obey_after`` an abort asked meanwhile raises KeyboardInterrupt when the block
        ends (main thread), after it; without, the block obeys it itself (a video that
        stops between two frames) and nothing is raised.
        """
        self._sheltered += 1
        try:
            yield
        finally:
            self._sheltered -= 1
        if obey_after:
            self.abort_if_requested()

    def abort_if_requested(self):
        """Raise KeyboardInterrupt if a third signal came (main thread, outside a shelter)."""
        if self.abort_requested and not self._sheltered \
                and threading.current_thread() is threading.main_thread():
            raise KeyboardInterrupt


def hang_up():
    """
    Take a terminal that closed as its SIGHUP, which may come a moment later or not at all.

    Returns False when no latch is installed to take it (the caller then ends by itself).
    """
    latch = SignalLatch.installed
    if latch is None:
        return False
    if not latch.stop_requested:
        latch.note(signal.SIGHUP)
    return True


def abort_deferred():
    """
    Return a context that ends whatever signals come, then obeys an abort (no latch: none).

    For the few quick steps that must end once begun whatever the user presses: writing a
    run's CSV and JSON, stopping the robot.
    """
    latch = SignalLatch.installed
    return latch.sheltered() if latch is not None else contextlib.nullcontext()


def abort_polled():
    """
    Return a context for a block that stops itself once ``abort_requested()``.

    A third signal then raises no KeyboardInterrupt in the middle of its work, nor when it
    ends (no latch: no effect).
    """
    latch = SignalLatch.installed
    return latch.sheltered(obey_after=False) if latch is not None else contextlib.nullcontext()


def abortable():
    """Return a context that a third signal ends at once (no latch: no effect)."""
    latch = SignalLatch.installed
    return latch.abortable() if latch is not None else contextlib.nullcontext()


def abort_requested():
    """Return whether a third signal asked to abort what is left (asked from any thread)."""
    latch = SignalLatch.installed
    return latch is not None and latch.abort_requested


def abort_if_requested():
    """Raise KeyboardInterrupt if a third signal asked to abort (main thread, see the latch)."""
    if SignalLatch.installed is not None:
        SignalLatch.installed.abort_if_requested()


def say(message):
    """Print ``message`` on stderr; a terminal that is gone (SIGHUP) is not an error."""
    with contextlib.suppress(OSError, ValueError):
        print(message, file=sys.stderr, flush=True)
