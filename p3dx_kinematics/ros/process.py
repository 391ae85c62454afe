"""
The life of a node's process: rclpy init, the executor, signals, exit codes, the run loop.

Used by every node's ``main`` and by ``p3dx_demo``: one error line for a user mistake,
the process's ``SignalLatch`` (``signal_latch``) for Ctrl-C, SIGTERM and SIGHUP (the robot
stopped and the run saved), and the spin loop in slices.
"""

import contextlib
import io
import signal
import sys

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.ros.launch_parent import INTERRUPTED_LINE, LaunchParentWatch
from p3dx_kinematics.ros.node_protocol import ProcessNode
from p3dx_kinematics.ros.parameters import warn_undeclared_parameters
from p3dx_kinematics.ros.signal_latch import EXIT_INTERRUPTED, say, SignalLatch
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


def run_node(node_factory, program, args=None, executor_factory=make_executor):
    """
    Run one node the ROS 2 way and return the process exit code.

    ``node_factory(args)`` builds the node (after ``rclpy.init``): a ``ProcessNode``
    (``ros.node_protocol``, whose docstring is the protocol: ``finished``, ``exit_code``,
    ``refusal``, ``final_record``, ``run_in_main_thread``, ``interrupt``, ``shutdown``);
    anything else is a programming error (TypeError). ``program`` (the executable's name)
    starts its error lines. A node whose ``finished`` is a Future is spun until it is done
    and its ``final_record``, if any, acknowledged, and the process exits with its
    ``exit_code``; other nodes spin until a signal. A ``run_in_main_thread`` callable (a
    GUI) runs instead of the spin loop.

    An ``InputError`` raised while building or spinning the node is a user mistake: one
    error line, exit code 2, no traceback; so are ROS arguments that rcl cannot parse, and
    so is a node's ``refusal`` once set, which ends the spinning.
    SIGINT (Ctrl-C), SIGTERM and SIGHUP (the terminal closed) end it quietly through the
    process's ``SignalLatch`` (``p3dx_kinematics.ros.signal_latch``): the executor spins in
    slices of ``SPIN_SLICE_S`` and looks for the signal between them, so it is seen within
    that time whatever the node is waiting for (sim time standing still, a paused
    simulator). So is the end of the launch that started the node (``launch_parent``): as
    SIGHUP. The node's ``interrupt(signal_name)`` then ``shutdown()`` run with the ROS
    context still alive (to publish a zero command, leave lockstep, save results) before the
    node is destroyed; a scenario node whose run the signal ended is spun, after
    ``shutdown()``, until its final record is acknowledged (``ros.final_record``). A node
    with a ``finished`` future that a signal interrupts exits 128 + the signal's number (130
    for Ctrl-C, 143 for SIGTERM, 129 for SIGHUP), or 0 under the package's launch files,
    where its log line says it was interrupted; one whose ``shutdown()`` a third signal
    aborts exits 128 + the first signal's number.
    Once built, the node warns about every parameter it was given but does not declare.
    """
    latch, made = SignalLatch.obtain()
    try:
        return _run_node(node_factory, program, args, executor_factory, latch)
    finally:
        if made:
            latch.uninstall()  # an in-process caller: every rclpy object is gone now


def _run_node(node_factory, program, args, executor_factory, latch):
    if not init_rclpy(args, program, signal_handler_options=SignalHandlerOptions.NO):
        return EXIT_USAGE
    launch = LaunchParentWatch()
    node = executor = interrupted_record = None
    code = EXIT_OK
    try:
        node = node_factory(args)
        if not isinstance(node, ProcessNode):
            built, node = node, None  # nothing of the protocol to call at the end
            raise TypeError(f'{program}: run_node needs a ProcessNode '
                            f'(p3dx_kinematics.ros.node_protocol), got {type(built).__name__}')
        warn_undeclared_parameters(node)
        executor = executor_factory()
        executor.add_node(node)
        finished = node.finished

        def should_stop():
            if not latch.stop_requested and launch.gone():
                node.get_logger().warning(
                    f'the launch that started this node (pid {launch.pid}) is gone: ending '
                    'as on SIGHUP')
                latch.note(signal.SIGHUP)
            return latch.stop_requested or node.refusal is not None

        if node.run_in_main_thread is not None:
            node.run_in_main_thread(executor, should_stop)
        else:
            spin_in_slices(executor, should_stop, finished)
        if node.final_record is not None and finished is not None and finished.done():
            # Not before the recorder holds the task's final word (ros.final_record).
            spin_in_slices(executor, should_stop, node.final_record.acknowledgement())
        if node.refusal is not None:
            raise node.refusal
        if latch.stop_requested:
            interrupt_node(node, latch.received)
        if latch.stop_requested and finished is not None and not finished.done():
            node.get_logger().warning(
                f'{INTERRUPTED_LINE} {signal.Signals(latch.received).name}: robot stopped')
            code = EXIT_OK if launch.active else latch.exit_code
            interrupted_record = node.final_record
    except InputError as error:
        print_error(program, error)
        code = EXIT_USAGE
    except (KeyboardInterrupt, ExternalShutdownException):
        code = latch.exit_code if latch.stop_requested else EXIT_INTERRUPTED
    finally:
        code = _shut_down_node(node, executor, latch, code, interrupted_record)
    if latch.abort_requested:
        code = latch.exit_code  # the rest aborted (a video stopped between two frames)
    return code


def interrupt_node(node, signal_number):
    """Tell ``node`` (a ProcessNode) that the signal ``signal_number`` ends its run."""
    node.interrupt(signal.Signals(signal_number).name)


def _shut_down_node(node, executor, latch, code, interrupted_record=None):
    """
    Run ``node.shutdown()``, destroy the node and shut rclpy down; return the exit code.

    ``interrupted_record``: the FinalRecord of a run a signal ended, whose acknowledgement
    the node, its robot stopped by ``shutdown()``, is spun for until the third signal.
    """
    try:
        if node is not None:
            node.shutdown()  # a third signal may end it only in its abortable() figures
            code = node.exit_code if code == EXIT_OK else code
        if interrupted_record is not None:
            spin_in_slices(executor, lambda: latch.abort_requested,
                           interrupted_record.acknowledgement(after_signal=True))
    except KeyboardInterrupt:
        say(f'{signal.Signals(latch.received).name} x{latch.count}: aborted (the data files '
            'of a run being saved are written; its figures may be missing)')
        code = latch.exit_code
    finally:
        # No signal raises from here on (the latch stays installed): rclpy's C++ objects
        # go away, with Python code of theirs, and an exception there would abort.
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            # Its default uninstalls rclpy's signal handlers, which were never installed, by
            # setting SIGINT and SIGTERM to SIG_DFL for a moment: a signal then kills.
            rclpy.shutdown(uninstall_handlers=False)
    return code


def spin_in_slices(executor, should_stop, finished=None):
    """Spin in SPIN_SLICE_S slices until ``should_stop()``, ``finished`` is done or shutdown."""
    while executor.context.ok() and not should_stop() \
            and not (finished is not None and finished.done()):
        if finished is None:
            executor.spin_once(timeout_sec=SPIN_SLICE_S)
        else:
            executor.spin_once_until_future_complete(finished, timeout_sec=SPIN_SLICE_S)
