"""
``p3dx_demo``: run whole scenarios in one process, for machines without ``ros2 launch``.

``p3dx_demo profile go_to_pose real_time_factor:=0`` runs the profile scenario, then the
go-to-pose scenario, each with the simulator, the scenario node and path_plotter in one
executor, and prints a table of the metrics at the end. The arguments are those of the
launch files, written ``name:=value`` as for ``ros2 launch`` (or ``--name value``);
``video:=true`` adds each run's video (``run.mp4``, see ``p3dx_replay``) to its folder;
``--ros-args ...`` is passed on to every node; a parameter that no node of the scenario
declares, or one that p3dx_demo sets itself (``-p results_dir:=X``: write
``results_dir:=X``), is refused before the simulator runs (``apps.demo_arguments``).
``p3dx_demo teleop gui:=true`` opens speed_gui's window as well: one Qt application in the
main thread holds it and the live plot, and its node spins with the others.

Ctrl-C, SIGTERM and SIGHUP end the scenario as in the nodes (``ros.signal_latch``): the
robot is stopped and the run saved, CSV and JSON first; a second signal is noted, a third
aborts the figures or the video. The exit code is then 128 + the first signal's number,
unless the scenario had ended by itself before the first one came (its run being saved,
its video rendered, its window held): then the run is whole and the code is its own.
"""

import contextlib
import math
import secrets
import sys
import time

from p3dx_kinematics.apps.demo_arguments import build_argument_parser, check_options, \
    launch_style_to_options, ros_argument_problems, split_ros_arguments, \
    unknown_argument_problem
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.nodes.go_to_pose import GoToPoseNode
from p3dx_kinematics.nodes.path_plotter import PathPlotterNode, run_live_window
from p3dx_kinematics.nodes.profile_follower import ProfileFollowerNode
from p3dx_kinematics.nodes.speed_gui import open_speed_window, SpeedGuiNode
from p3dx_kinematics.nodes.teleop_keyboard import TeleopKeyboardNode
from p3dx_kinematics.package_paths import default_results_directory
from p3dx_kinematics.ros.process import EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, \
    init_rclpy, interrupt_node, make_executor, SPIN_SLICE_S
from p3dx_kinematics.ros.signal_latch import SignalLatch
from p3dx_kinematics.ros.spin_thread import SpinThread
from p3dx_kinematics.teleop.screen import StderrThroughScreen, TeleopScreen
from p3dx_kinematics.teleop.terminal import TerminalKeySource
from p3dx_sim.ros.simulator_node import SimulatorNode
import rclpy
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

SAVE_WAIT_AFTER_QUIT_S = 10.0
"""How long [s, wall clock] a teleop scenario waits for its run to be saved after the quit."""
GO_TO_POSE_START = (0.0, 0.0, -math.pi)
NO_TTY_MESSAGE_DEMO = (
    'p3dx_demo teleop reads the keyboard and needs an interactive terminal (stdin is not '
    'a TTY): start it from a terminal')


class Scenario:
    """The nodes of one scenario and the rule that says when it is over."""

    def __init__(self, name, options, context, key_source=None, screen=None):
        """
        Create the scenario node, path_plotter and the simulator for ``name``.

        ``key_source`` and ``screen`` (a TeleopScreen) are the teleop's keyboard and
        terminal screen.

        In that order, so that bad input (a profile, a goal, gains, a results folder) is
        refused before a simulator exists; the nodes already made are destroyed then.
        """
        self.name = name
        self.nodes = []
        self.set_by_demo = set()
        self._quit_at = self._saves_at_quit = None
        self._release_keyboard = getattr(key_source, 'restore', None) \
            if name == 'teleop' else None
        self.qt_objects = []  # speed_gui's controller: kept until the nodes are destroyed
        # This scenario's simulator, the only one its nodes work with (ros.sim_identity).
        sim_id = secrets.token_hex(4)
        try:
            self.task = self._add(_task_node(name, options, context, key_source, screen,
                                             self._parameters, sim_id))
            # show 'auto' leaves path_plotter its default: a window when Qt can open one.
            shown = {} if options.show == 'auto' else {'show': options.show == 'true'}
            self.plotter = self._add(PathPlotterNode(
                context=context, parameter_overrides=self._parameters(
                    scenario=name, results_dir=options.results_dir, use_sim_time=True,
                    run_name=options.run_name, video=options.video == 'true',
                    bag=options.bag == 'true', sim_id=sim_id, **shown)))
            initial_pose = options.start or (
                GO_TO_POSE_START if name == 'go_to_pose' else (0.0, 0.0, 0.0))
            # The simulator starts once its lockstep clients are there: path_plotter, and
            # the scenario node unless it is teleop (which drives unsynchronised).
            clients = [node for node in self.nodes if getattr(node, 'lockstep', None)]
            self.simulator = self._add(SimulatorNode(
                context=context, parameter_overrides=self._parameters(
                    real_time_factor=float(options.real_time_factor),
                    motor_model=options.motor_model,
                    initial_pose=[float(v) for v in initial_pose], sim_id=sim_id,
                    wait_for_clients=sum(node.lockstep.enabled for node in clients))))
            self.speed_gui = None
            if name == 'teleop' and options.gui == 'true':
                self.speed_gui = self._add(SpeedGuiNode(
                    context=context, parameter_overrides=self._parameters(use_sim_time=True)))
            problems = ros_argument_problems(self.nodes, self.set_by_demo)
            if problems:
                raise InputError('\n'.join(problems))
        except BaseException:
            for node in self.nodes:
                node.destroy_node()
            raise

    def _parameters(self, **values):
        self.set_by_demo.update(values)
        return [Parameter(name, value=value) for name, value in values.items()]

    def _add(self, node):
        self.nodes.append(node)
        return node

    def results_written(self):
        """Return whether path_plotter saved a run at a sim stop (or gave up trying)."""
        # A save at a sim reset is not the end: the scenario goes on with a new run.
        return bool(self.plotter.failed_saves
                    or any(run.reason == 'stopped' for run in self.plotter.saved_runs))

    def is_over(self):
        """
        Return whether the scenario has ended (called in the executor's thread).

        profile and go_to_pose end when their task is done and the results are saved; a
        failed task (the user stopped or reset the simulation) once path_plotter has its
        final word, which says why. teleop ends when the driver quits: the simulation is
        then stopped, so that path_plotter saves the run at once (a held live window shows
        a saved run) and it ends where the driver left it. A stop of the simulation before
        (speed_gui's Stop) saves that run into its folder, and the next Start begins a new
        run in a new folder.
        """
        task_done = self.task.finished.done()
        if self.name == 'teleop':
            if not task_done:
                return False
            if self._quit_at is None:
                self._quit_at = time.monotonic()
                self._saves_at_quit = len(self.plotter.saved_runs)
                if self._release_keyboard is not None:
                    # Out of raw mode at once: while the run is saved (and a video
                    # rendered, and a live window held), Ctrl-C is a signal again.
                    self._release_keyboard()
                self.simulator.stop_run()
            return (len(self.plotter.saved_runs) > self._saves_at_quit
                    or bool(self.plotter.failed_saves) or not self.plotter.has_unsaved_data
                    or time.monotonic() - self._quit_at > SAVE_WAIT_AFTER_QUIT_S)
        if not task_done or self.results_written():
            return task_done
        if self.task.exit_code == EXIT_OK:
            return False
        # A failed task (the sim stopped or reset by the user, a timeout without a stop):
        # its final word, which says why (``aborted``), must reach path_plotter before the
        # run is saved, as in separate processes; the simulation then ends with it.
        self.simulator.stop_run()
        return self.plotter.final_infos > 0 and not self.plotter.holding_run

    def exit_code(self):
        """Return 0 when the task succeeded and the results were written."""
        if self.plotter.failed_saves or not self.plotter.saved_runs:
            return EXIT_FAILURE
        return self.task.exit_code if self.task.finished.done() else EXIT_OK

    def destroy(self):
        """
        Stop the robot and destroy the nodes (path_plotter saves unsaved data first).

        Every node is destroyed even when a third signal aborts path_plotter's figures; that
        KeyboardInterrupt is raised again afterwards.
        """
        aborted = None
        for node in (self.task, self.plotter, self.simulator, self.speed_gui):
            if node is None:
                continue
            try:
                node.shutdown()  # each one a ProcessNode (ros.node_protocol)
            except KeyboardInterrupt as abort:
                aborted = abort
            node.destroy_node()
        self.qt_objects.clear()
        if aborted is not None:
            raise aborted


def _task_node(name, options, context, key_source, screen, parameters, sim_id):
    """Return the node that does scenario ``name``'s task, on sim time, on ``sim_id``."""
    if name == 'profile':
        return ProfileFollowerNode(context=context, parameter_overrides=parameters(
            profile=options.profile, use_sim_time=True, sim_id=sim_id))
    if name == 'go_to_pose':
        # Only the gains given: the others stay go_to_pose's own, and --ros-args may set them.
        return GoToPoseNode(context=context, parameter_overrides=parameters(
            goal=[options.x, options.y, options.theta], use_sim_time=True, sim_id=sim_id,
            **options.gains))
    return TeleopKeyboardNode(
        key_source=key_source, screen=screen, context=context,
        parameter_overrides=parameters(speed=options.speed, use_sim_time=True))


class _ScenarioWatch:
    """Say when a scenario's spinning must end: it is over, refused, or out of time."""

    def __init__(self, scenario, timeout_s):
        """Watch ``scenario`` for ``timeout_s`` [s, wall clock] from now."""
        self.scenario = scenario
        self.deadline_s = time.monotonic() + timeout_s
        self.completed = False  # the scenario ended by itself (not by a signal)
        self.timed_out = False
        self.refusal = None

    def __call__(self):
        """Return whether to stop spinning (called between two spin slices)."""
        if self.scenario.is_over():
            self.completed = True
        elif self.scenario.simulator.refusal is not None:
            self.refusal = self.scenario.simulator.refusal
        elif time.monotonic() > self.deadline_s:
            self.timed_out = True
        return self.completed or self.refusal is not None or self.timed_out


def run_scenario(name, options, context, latch, key_source=None, screen=None):
    """
    Run one scenario to its end; return ``(exit code, its last RunSave or None)``.

    One executor (``make_executor``) spins the scenario's nodes in a ``SpinThread``; the main
    thread keeps the live plot window (Qt wants it) and watches ``latch`` (a SignalLatch).
    The simulator waits for its lockstep clients (path_plotter and the scenario node)
    before it starts and before every step, so the run gives the same samples as under
    ``ros2 launch`` or in separate terminals. ``screen`` (teleop) is the TeleopScreen whose
    status line the scenario's log lines go above. After a signal the robot is stopped and the
    run saved (its CSV and JSON whatever signals follow); a third signal raises
    KeyboardInterrupt out of the figures.
    """
    executor = make_executor(context=context)
    scenario = Scenario(name, options, context, key_source, screen)
    for node in scenario.nodes:
        executor.add_node(node)
    watch = _ScenarioWatch(scenario, options.timeout)
    spinner = SpinThread(executor, should_stop=watch, name=f'p3dx_demo {name}')

    def should_quit():
        return latch.stop_requested or not spinner.running

    def run_over():
        return not spinner.running

    try:
        spinner.start()
        with _speed_window(scenario.speed_gui, should_quit,
                           scenario.qt_objects) as run_speed_window:
            if scenario.plotter.show:
                # A finished scenario's window holds (path_plotter's hold) until closed.
                run_live_window(scenario.plotter, lambda: latch.stop_requested,
                                run_over=run_over)
            run_speed_window()
        while not should_quit():
            spinner.join(SPIN_SLICE_S)
    finally:
        # Stopping the robot ends whatever signals come; so do the run's data files, after
        # which a third signal skips the figures (SignalLatch, path_plotter).
        with latch.sheltered(obey_after=False):
            spinner.stop()
            executor.shutdown()
            # A signal after the task ended by itself (its run being saved, its video
            # rendered, its window held) changes neither the run nor the exit code.
            interrupted = latch.stop_requested and not watch.completed \
                and not scenario.task.finished.done()
            if interrupted:
                scenario.task.get_logger().info(f'{name}: interrupted, saving what was recorded')
                for node in scenario.nodes:
                    interrupt_node(node, latch.received)
        scenario.destroy()
    error = spinner.error or watch.refusal
    if interrupted or latch.abort_requested:
        code = latch.exit_code
    elif isinstance(error, InputError):
        print(f'p3dx_demo: error: {error}', file=sys.stderr)
        code = EXIT_USAGE
    elif error is not None:
        print(f'p3dx_demo: {name} failed: {error!r}', file=sys.stderr)
        code = EXIT_FAILURE
    elif watch.timed_out:
        print(f'p3dx_demo: {name} not over after {options.timeout:g} s of wall-clock time',
              file=sys.stderr)
        code = EXIT_FAILURE
    else:
        code = scenario.exit_code()
    saved = scenario.plotter.saved_runs
    return code, (saved[-1] if saved else None)


@contextlib.contextmanager
def _speed_window(node, should_quit, keep):
    """
    Show the speed window of ``node`` (a SpeedGuiNode, or None: no window) in this thread.

    Yields a function that runs the Qt event loop while the window is open: the live
    plot's loop serves the window while the plot is open, this one when there is no plot
    or after it has closed. The window closes once ``should_quit()`` (the scenario is over
    or a signal came; a held plot window stays) and when the block ends. The controller is
    appended to ``keep``, which must outlive the node's spinning: a callback in flight in the
    executor's thread may still reach it.
    """
    if node is None:
        yield lambda: None
        return
    from PyQt5.QtCore import QTimer
    from PyQt5.QtWidgets import QApplication

    application = QApplication.instance() or QApplication(['p3dx_demo'])
    controller = open_speed_window(node)
    keep.append(controller)
    # At the screen's right edge, clear of the live plot (which opens at the left).
    screen = application.primaryScreen().availableGeometry()
    controller.window.move(screen.right() - controller.window.frameGeometry().width(),
                           screen.top())
    own_loop = []

    def watch_scenario():
        if should_quit():
            controller.window.close()
            if own_loop:
                application.quit()
    watch = QTimer()  # also lets the Python signal handlers run while Qt waits
    watch.timeout.connect(watch_scenario)
    watch.start(int(1000 * SPIN_SLICE_S))

    def run():
        if controller.window.isVisible():
            own_loop.append(True)
            application.exec_()
    try:
        yield run
    finally:
        watch.stop()
        controller.close()


def format_metrics_table(results):
    """Return a short text table of the scenarios' main figures."""
    rows = [('scenario', 'sim time [s]', 'path [m]', 'final err [m]', 'max err [m]',
             'rms err [m]', 'to goal [m]')]
    for name, saved in results:
        metrics = saved.metrics if saved else None

        def cell(key, digits=3):
            value = metrics.get(key) if metrics else None
            return '-' if value is None else f'{value:.{digits}f}'
        rows.append((name, cell('sim_duration_s', 1), cell('path_length_sim_m', 2),
                     cell('final_position_error_m'),
                     cell('max_position_error_m'), cell('rms_position_error_m'),
                     cell('final_distance_to_goal_m')))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    return '\n'.join('  '.join(c.rjust(w) if i else c.ljust(w)
                               for i, (c, w) in enumerate(zip(row, widths))) for row in rows)


def main(args=None, key_source=None):
    """
    Run the scenarios named on the command line; return the exit code.

    ``key_source`` drives the teleop scenario instead of this terminal's keyboard (tests).
    """
    argv = sys.argv if args is None else list(args)
    own_arguments, ros_arguments = split_ros_arguments(argv)
    parser = build_argument_parser()
    problem = unknown_argument_problem(parser, own_arguments)
    if problem is not None:
        print(f'p3dx_demo: error: {problem}', file=sys.stderr)
        return EXIT_USAGE
    options = parser.parse_args(launch_style_to_options(own_arguments))
    try:
        check_options(options)
    except InputError as error:
        print(f'p3dx_demo: error: {error}', file=sys.stderr)
        return EXIT_USAGE
    if 'teleop' in options.scenarios and key_source is None and not sys.stdin.isatty():
        print(NO_TTY_MESSAGE_DEMO, file=sys.stderr)
        return EXIT_USAGE
    results_dir = options.results_dir or str(default_results_directory())
    context = rclpy.Context()
    if not init_rclpy(argv[:1] + ros_arguments, 'p3dx_demo', context=context,
                      signal_handler_options=SignalHandlerOptions.NO):
        return EXIT_USAGE
    latch, own_latch = SignalLatch.obtain()
    results, code = [], EXIT_OK
    try:
        with contextlib.ExitStack() as stack:
            if 'teleop' in options.scenarios and key_source is None:
                key_source = stack.enter_context(TerminalKeySource(sys.stdin))
            for name in options.scenarios:
                # The teleop's status line stays at the bottom of this terminal: every
                # node's log lines (fd 2) go above it while the teleop scenario runs.
                screen = TeleopScreen(sys.stdout) \
                    if name == 'teleop' and sys.stdout.isatty() else None
                with StderrThroughScreen(screen) if screen else contextlib.nullcontext():
                    scenario_code, saved = run_scenario(name, options, context, latch,
                                                        key_source, screen)
                results.append((name, saved))
                code = code or scenario_code
                if latch.stop_requested:
                    break
    except InputError as error:
        print(f'p3dx_demo: error: {error}'.replace('\n', '\np3dx_demo: error: '),
              file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        # A third signal: the run's CSV and JSON are on disk, its figures may not be.
        print('p3dx_demo: aborted; the data files of the run are saved', file=sys.stderr)
        return latch.exit_code if latch.stop_requested else EXIT_INTERRUPTED
    finally:
        if context.ok():
            rclpy.shutdown(context=context)
        if own_latch:
            latch.uninstall()  # an in-process caller (tests): every rclpy object is gone
    with contextlib.suppress(OSError):  # the terminal may be gone (SIGHUP): runs are saved
        print()
        print(f'Results in {results_dir}:')
        for name, saved in results:
            if saved is not None:
                print(f'  {name}: {saved.folder}')
        print(format_metrics_table(results), flush=True)
    return code


if __name__ == '__main__':
    sys.exit(main())
