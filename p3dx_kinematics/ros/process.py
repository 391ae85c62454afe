"""
The life of a node's process: rclpy init, the executor, signals, exit codes, the run loop.

Used by every node's ``main`` and by ``p3dx_demo``: one error line for a user mistake,
``SignalLatch`` for Ctrl-C, SIGTERM and SIGHUP (the robot stopped and the run saved), and
the spin loop in slices.
"""

import contextlib
import io
import signal
import sys
import threading

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.ros.parameters import warn_undeclared_parameters
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.signals import SignalHandlerOptions

try:
    from rclpy.experimental import EventsExecutor
except ImportError:  # pragma: no cover - rclpy before Jazzy
    EventsExecutor = None

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
"""Exit code of Ctrl-C (SIGINT); SIGTERM gives 143 and SIGHUP 129 (128 + the signal)."""
SPIN_SLICE_S = 0.1
"""Longest wait [s, wall clock] of run_node's executor before it looks for a signal."""


def with_sim_time_default(args):
    """
    Return ``args`` (default ``sys.argv``) with ``use_sim_time:=true`` unless they set it.

    The scenario nodes belong to the simulated robot, so ``ros2 run`` needs no extra
    argument; ``-p use_sim_time:=false`` still selects the wall clock.
    """
    args = list(sys.argv if args is None else args)
    if not any('use_sim_time' in arg for arg in args):
        args += ['--ros-args', '-p', 'use_sim_time:=true']
    return args


def print_error(program, message):
    """Print a user mistake as one line on stderr: ``<program>: error: <message>``."""
    print(f'{program}: error: {message}', file=sys.stderr)


def init_rclpy(args, program, **init_options):
    """
    Call ``rclpy.init``; return False after one error line if rcl rejects the ROS arguments.

    ``program`` names the executable in that line; ``init_options`` go to ``rclpy.init``
    (``context``, ``signal_handler_options``).
    """
    try:
        rclpy.init(args=args, **init_options)
    except rclpy_implementation.RCLError as error:
        print_error(program, f'invalid ROS arguments: {str(error).splitlines()[0]}')
        return False
    return True


def make_executor(context=None):
    """
    Return the executor of the package's nodes: rclpy's EventsExecutor where it exists.

    It dispatches a callback in about 15 us against about 200 us for the wait-set
    SingleThreadedExecutor, whose wait-set rebuild grows with every publisher, subscription
    and service of its nodes: that is what lets a lockstep run, with several callbacks per
    sample, go many times faster than real time. It serves callbacks in arrival order;
    lockstep makes the results independent of that order. It has no guard conditions and
    its ``spin()`` does not return on shutdown in rclpy 7.1, so the nodes use timers and
    ``spin_once`` slices only.
    """
    if EventsExecutor is None:
        return SingleThreadedExecutor(context=context)
    try:
        return EventsExecutor(context=context)
    except io.UnsupportedOperation:
        # It enables faulthandler on sys.stderr, which needs a file descriptor: a captured
        # stderr (pytest, an IDE console) has none, the process's own stderr has.
        with contextlib.redirect_stderr(sys.__stderr__):
            return EventsExecutor(context=context)


class SignalLatch:
    """
    SIGINT, SIGTERM and SIGHUP noted as a request to stop, never as an exception.

    A node's callbacks and its ``shutdown()`` (zero command, saving results) are never cut
    short: the first signal asks the spin loop to end, a second one while the node shuts
    down is noted and not obeyed, a third raises KeyboardInterrupt to abort the rest, but
    not inside an ``abort_deferred()`` block (stopping the robot, writing the data files):
    there it is noted (``abort_pending``) and raised by the next ``abort_if_requested()``,
    which comes after the data and before the figures, or when the block ends.
    ``received`` is the first signal's number, or None.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
    ABORT_COUNT = 3
    installed = None
    """The latch whose handlers are installed (the process has one), or None."""

    def __init__(self):
        """Install the handlers (main thread only)."""
        self.received = None
        self.count = 0
        self.abort_pending = False
        self._deferring = 0
        self._previous = {number: signal.signal(number, self._on_signal)
                          for number in self.SIGNALS}
        SignalLatch.installed = self

    def uninstall(self):
        """Put the handlers back that were there before (for a caller that goes on)."""
        for number, handler in self._previous.items():
            signal.signal(number, handler)
        if SignalLatch.installed is self:
            SignalLatch.installed = None

    @property
    def stop_requested(self):
        """Return whether a signal asked the process to stop."""
        return self.received is not None

    def _on_signal(self, signal_number, _frame):
        self.count += 1
        name = signal.Signals(signal_number).name
        if self.received is None:
            self.received = signal_number
        elif self.count < self.ABORT_COUNT:
            _say(f'{name}: still finishing (saving, stopping the robot); send it '
                 f'{self.ABORT_COUNT - self.count} more time(s) to abort')
        elif self._deferring:
            self.abort_pending = True
            _say(f'{name}: aborting once the data files are written')
        else:
            raise KeyboardInterrupt

    @contextlib.contextmanager
    def deferring_abort(self, polled=False):
        """
        Run a block that a third signal may not cut short; it aborts when the block ends.

        Inside, the third signal only sets ``abort_pending``, which ``abort_if_pending()``
        obeys at an earlier point of the block's own choosing (after the data files). A
        ``polled`` block asks ``abort_requested()`` itself and stops (a video, between two
        frames): its abort is then done, and nothing is raised when it ends.
        """
        self._deferring += 1
        try:
            yield
        finally:
            self._deferring -= 1
            if not self._deferring:
                if polled:
                    self.abort_pending = False
                else:
                    self.abort_if_pending()

    def abort_if_pending(self):
        """Raise the KeyboardInterrupt that a third signal deferred (main thread only)."""
        if self.abort_pending and threading.current_thread() is threading.main_thread():
            self.abort_pending = False
            raise KeyboardInterrupt

    @property
    def exit_code(self):
        """Return the conventional exit code of the first signal (128 + its number)."""
        return 128 + int(self.received)


def abort_deferred():
    """
    Return a context in which the installed SignalLatch's abort waits (no latch: no effect).

    For the few quick steps that must end once begun whatever the user presses: writing a
    run's CSV and JSON, stopping the robot. ``abort_if_requested()`` after them obeys it.
    """
    latch = SignalLatch.installed
    return latch.deferring_abort() if latch is not None else contextlib.nullcontext()


def abort_requested():
    """Return whether a third signal asked to abort what is left (asked from any thread)."""
    latch = SignalLatch.installed
    return latch is not None and latch.count >= latch.ABORT_COUNT


def abort_polled():
    """
    Return a context for a block that stops itself once ``abort_requested()``.

    A third signal then raises no KeyboardInterrupt in the middle of its work (no latch:
    no effect).
    """
    latch = SignalLatch.installed
    return latch.deferring_abort(polled=True) if latch is not None else contextlib.nullcontext()


def abort_if_requested():
    """Raise KeyboardInterrupt if a third signal came during an ``abort_deferred`` block."""
    if SignalLatch.installed is not None:
        SignalLatch.installed.abort_if_pending()


def _say(message):
    # The terminal may be gone (SIGHUP): a message that cannot be shown is not an error.
    with contextlib.suppress(OSError):
        print(message, file=sys.stderr)


def run_node(node_factory, program, args=None, executor_factory=make_executor):
    """
    Run one node the ROS 2 way and return the process exit code.

    ``node_factory(args)`` builds the node (after ``rclpy.init``); ``program`` (the
    executable's name) starts its error lines. A node with a
    ``finished`` attribute (an rclpy Future) is spun until that future is done and the
    process exits with the node's ``exit_code``; other nodes spin until a signal. A node
    with a ``run_in_main_thread(executor, should_stop)`` method (a GUI) runs it instead of
    the spin loop.

    An ``InputError`` raised while building or spinning the node is a user mistake: one
    error line, exit code 2, no traceback; so are ROS arguments that rcl cannot parse, and
    so is a node's ``refusal`` attribute (an InputError) once set, which ends the spinning.
    SIGINT (Ctrl-C), SIGTERM and SIGHUP (the terminal closed) end it quietly through a
    ``SignalLatch``: the executor spins in slices of ``SPIN_SLICE_S`` and looks for the
    signal between them, so it is seen within that time whatever the node is waiting for
    (sim time standing still, a paused simulator). The node's ``shutdown()`` method, if it
    has one, then runs with the ROS context still alive (to publish a zero command, leave
    lockstep, save results) before the node is destroyed. A node with a ``finished``
    future that a signal interrupts exits 128 + the signal's number (130 for Ctrl-C, 143
    for SIGTERM, 129 for SIGHUP), as does one whose ``shutdown()`` a third signal aborts.
    Once built, the node warns about every parameter it was given but does not declare.
    """
    if not init_rclpy(args, program, signal_handler_options=SignalHandlerOptions.NO):
        return EXIT_USAGE
    latch = SignalLatch()
    node = None
    code = EXIT_OK
    try:
        node = node_factory(args)
        warn_undeclared_parameters(node)
        executor = executor_factory()
        executor.add_node(node)
        foreground = getattr(node, 'run_in_main_thread', None)
        finished = getattr(node, 'finished', None)

        def should_stop():
            return latch.stop_requested or getattr(node, 'refusal', None) is not None

        if callable(foreground):
            foreground(executor, should_stop)
        else:
            spin_in_slices(executor, should_stop, finished)
        if getattr(node, 'refusal', None) is not None:
            raise node.refusal
        if latch.stop_requested:
            interrupt_node(node, latch.received)
        if latch.stop_requested and finished is not None and not finished.done():
            node.get_logger().warning(
                f'interrupted by {signal.Signals(latch.received).name}: robot stopped')
            code = latch.exit_code
    except InputError as error:
        print_error(program, error)
        code = EXIT_USAGE
    except (KeyboardInterrupt, ExternalShutdownException):
        code = latch.exit_code if latch.stop_requested else EXIT_INTERRUPTED
    finally:
        code = _shut_down_node(node, latch, code)
    if latch.count >= latch.ABORT_COUNT:
        code = latch.exit_code  # a third signal, obeyed without an exception (a video)
    return code


def interrupt_node(node, signal_number):
    """Tell ``node`` (its ``interrupt(name)`` method, if any) that a signal ends its run."""
    interrupt = getattr(node, 'interrupt', None)
    if callable(interrupt):
        interrupt(signal.Signals(signal_number).name)


def _shut_down_node(node, latch, code):
    """Run ``node.shutdown()``, destroy the node and shut rclpy down; return the exit code."""
    try:
        if node is not None:
            shutdown = getattr(node, 'shutdown', None)
            if callable(shutdown):
                with latch.deferring_abort():
                    shutdown()
            code = getattr(node, 'exit_code', code) if code == EXIT_OK else code
            node.destroy_node()
    except KeyboardInterrupt:
        _say(f'{signal.Signals(latch.received).name} x{latch.count}: aborted (the data files '
             'of a run being saved are written; its figures may be missing)')
        code = latch.exit_code
    finally:
        with contextlib.suppress(KeyboardInterrupt):
            if rclpy.ok():
                rclpy.shutdown()
            latch.uninstall()
    return code


def spin_in_slices(executor, should_stop, finished=None):
    """Spin in SPIN_SLICE_S slices until ``should_stop()``, ``finished`` is done or shutdown."""
    while executor.context.ok() and not should_stop() \
            and not (finished is not None and finished.done()):
        if finished is None:
            executor.spin_once(timeout_sec=SPIN_SLICE_S)
        else:
            executor.spin_once_until_future_complete(finished, timeout_sec=SPIN_SLICE_S)
