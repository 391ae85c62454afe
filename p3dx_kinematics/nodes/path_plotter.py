"""
ROS 2 node ``path_plotter``: live path plot, error over sim time, results at the end.

Subscribes ``odom`` (the simulated robot), ``ideal_odom`` (the exact model, when the
scenario publishes it), ``joint_states`` (measured wheel speeds), the lockstep answers
(the scenario node's wheel command for each sample), ``p3dx_sim/state``, ``p3dx_sim/config``
(the simulator's motor model and parameters, recorded with the run), and the project topics
``scenario_info`` and ``goal_pose``. A sample's time is its header stamp (simulation time).
It is a lockstep client (``p3dx_kinematics.ros.lockstep``, parameter ``lockstep``): it
answers every odom sample once it is recorded, so the simulator never runs ahead of it.
When the sim reports ``stopped`` (which it does only after this node answered the last
sample) and the run is complete, that is the exact model has reached the last odom stamp
and the scenario node's final ``scenario_info`` is in, it writes
``<scenario>_trajectory.png``, ``<scenario>_error.png`` (not for teleop),
``<scenario>_controller.png`` (go_to_pose), ``<scenario>_trajectory.csv`` and
``<scenario>_metrics.json`` into the run's own folder (and with ``video`` true, last,
``run.mp4``: ``p3dx_kinematics.handin.video``),
``results_dir/<scenario>/<YYYYmmdd-HHMMSS>[_<run_name>]/`` (``p3dx_kinematics.runs.folders``;
``results_dir/<scenario>/latest`` points at the newest); on shutdown (Ctrl-C, SIGTERM) it
saves what it has. A run of a single sample is saved only when the scenario's final word
came with it (a goal reached where the robot stands): it is then the whole run.

An odom stamp older than the run's last one (a sim reset) starts a new run; the old run,
if it has unsaved data, is saved first (once the final word of its scenario node, which
says how the reset ended it, is in: at most ``COMPLETE_WAIT_LIMIT_S`` later); the new run
gets a folder of its own. ideal_odom samples that go back in time before that first odom
of the new run are held and handed to the new run; stamps repeated within a stream are
ignored. ideal_odom that comes before this node's simulator is known (``sim_id`` set, its
config not yet in) is kept until it is. Each ``scenario_info``
(``p3dx_kinematics.ros.scenario_info``) goes to the run it speaks of (its ``t_s``), and
brings only the events since the one before.

The odom stamps come at the simulator's fixed period: a step of more than 1.5 periods
between two of them is a gap in the record (samples lost on the way, e.g. while this node
was stopped by SIGSTOP). Each gap is logged as a warning when it is seen and listed in the
metrics (``gaps``: ``from_s``, ``to_s``, ``missing_samples``; ``missing_samples`` in all).

With ``show`` true, the main thread runs the Qt event loop of the live windows and rclpy
spins in a background thread; data cross over under a lock, as a copied snapshot.

The bookkeeping of the runs (which run a sample belongs to, the run held after a reset,
whether a run is worth saving, the save and its abort points) is ROS-free, in
``runs.run_keeper``; this node has the subscriptions, the timers that decide when to save,
and the logging. (About 550 lines: the parameters, eight subscriptions, the bag's topics,
the save timers and the live window's thread, each short.)
"""

import json
import math
import threading

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.gui.qt_display import display_available, qt_window_problem
from p3dx_kinematics.kinematics.limits import pose_problem
from p3dx_kinematics.kinematics.wheel_model import WHEEL_JOINTS
from p3dx_kinematics.package_paths import default_results_directory
from p3dx_kinematics.ros.bag_recorder import BagRecorder
from p3dx_kinematics.ros.final_record import FinalRecordReceipt
from p3dx_kinematics.ros.lockstep import ANSWER_TOPIC, LockstepClient
from p3dx_kinematics.ros.messages import pose_from_odometry, quaternion_to_yaw, \
    stamp_to_seconds
from p3dx_kinematics.ros.node_protocol import ProcessNode
from p3dx_kinematics.ros.parameters import declare_parameter
from p3dx_kinematics.ros.process import run_node, spin_in_slices, with_sim_time_default
from p3dx_kinematics.ros.qos import BAG_STREAM_QOS, BAG_TF_STATIC_QOS, LATCHED_QOS, \
    LOCKSTEP_ANSWER_HISTORY_QOS, RECORDER_IDEAL_ODOM_QOS, RECORDER_ODOM_QOS, SCENARIO_INFO_QOS
from p3dx_kinematics.ros.scenario_info import decode as decode_scenario_info
from p3dx_kinematics.ros.signal_latch import abort_deferred, abort_if_requested, abort_polled, \
    abort_requested, abortable
from p3dx_kinematics.ros.sim_identity import SimulatorIdentity
from p3dx_kinematics.ros.spin_thread import SpinThread
from p3dx_kinematics.runs.folders import RunFolders
from p3dx_kinematics.runs.run_keeper import AbortPoints, RunKeeper
from p3dx_kinematics.runs.writer import ResultsWriter
from rclpy.clock import Clock, ClockType
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String

SCENARIOS = ('teleop', 'profile', 'go_to_pose')
# Longest wall-clock wait [s] after ``stopped`` for the last ideal_odom sample and the final
# scenario_info (other topics than odom, so they may arrive just after it): a scenario
# node that died must not keep the results unsaved.
COMPLETE_WAIT_LIMIT_S = 5.0
# Wall-clock period [s] of the check for a complete run after ``stopped``.
COMPLETE_CHECK_PERIOD_S = 0.05


class PathPlotterNode(ProcessNode):
    """
    Record the simulated and exact paths of a run, plot them, save the results.

    The runs and their saves are ``runs`` (a RunKeeper): ``saved_runs`` (a list of
    RunSave) and ``failed_saves`` (error messages) grow with every save, so an in-process
    caller can wait until a run was written; ``final_infos`` counts the scenario's final
    words received, and ``holding_run`` says whether a run that a reset ended still waits
    for its own.
    """

    def __init__(self, **kwargs):
        """Declare and validate the parameters, subscribe, start an empty run."""
        super().__init__('path_plotter', **kwargs)
        self.scenario = declare_parameter(
            self, 'scenario', 'teleop',
            'Scenario whose run is recorded; the prefix of the result files: '
            + ', '.join(SCENARIOS), read_only=True)
        # An empty value (the launch files' default) means the default folder too.
        self.results_dir = declare_parameter(
            self, 'results_dir', str(default_results_directory()),
            'Folder of the result files (created when missing); empty: the package '
            'results/ in a source checkout, else ./results', read_only=True).strip() \
            or str(default_results_directory())
        window_problem = qt_window_problem()
        self.show = declare_parameter(
            self, 'show', display_available() and window_problem is None,
            'Open the live plot window (default: only when a display exists)', read_only=True)
        if self.show and window_problem is not None:
            # The results matter more than the window: record headless and say why.
            self.get_logger().warning(
                f'show is true, but {window_problem}: recording without a live window')
            self.show = False
        elif display_available() and window_problem is not None:
            self.get_logger().warning(f'no live window: {window_problem}')
        self.hold = declare_parameter(
            self, 'hold', True,
            'With the live window: keep it open when the run is over (p3dx_demo) until it '
            'is closed; false closes it at once', read_only=True)
        self.redraw_rate_hz = declare_parameter(
            self, 'redraw_rate', 10.0, 'Live window redraw rate [Hz] (wall clock)',
            value_range=(0.5, 60.0), read_only=True)
        self.video = declare_parameter(
            self, 'video', False,
            'Also write run.mp4 into the run folder, after the CSV, JSON and PNGs (the '
            'video of p3dx_replay: about 20 s of rendering for a 53 s run)', read_only=True)
        lockstep = declare_parameter(
            self, 'lockstep', True,
            'Answer every odom sample (lockstep client): the simulator never runs ahead of '
            'the recording', read_only=True)
        if self.scenario not in SCENARIOS:
            raise InputError(f'parameter scenario: {self.scenario!r} is not a scenario; '
                             f'expected one of {", ".join(SCENARIOS)}')
        bag = declare_parameter(
            self, 'bag', True,
            'Also record the run as a rosbag2 bag (MCAP) in its folder, bag/, as it goes; '
            'false: no bag', read_only=True)
        run_name = declare_parameter(
            self, 'run_name', '',
            'Suffix of the run folders (results_dir/<scenario>/<YYYYmmdd-HHMMSS>_<run_name>): '
            'letters, digits, ".", "_", "-"', read_only=True)
        self.writer = ResultsWriter(self.results_dir)
        self.run_folders = RunFolders(self.results_dir, self.scenario, run_name)
        problem = self.writer.check_writable()
        if problem is not None:
            # Found now, not after the whole run: nothing would be saved.
            raise InputError(problem)

        self.sim_state = None
        self._timer_lock = threading.Lock()
        self._save_timer = None
        self._stopped_at = None
        self._shut_down = False
        self._steady_clock = Clock(clock_type=ClockType.STEADY_TIME)

        # Every topic read here goes into the run's bag too (one subscription each); the
        # bag also has the robot model, TF, the clock and the commands.
        self.bag_recorder = BagRecorder(self, self.run_folders.folder, enabled=bag)
        # The runs and their saves (ROS-free); the figures, the video and the bag are
        # this node's, and so are the signal latch's abort points.
        self.runs = RunKeeper(
            self.scenario, self.run_folders, self.get_logger(),
            write_figures=self._write_figures,
            write_video=self._write_video if self.video else None,
            close_bag=self.bag_recorder.close_run,
            abort=AbortPoints(deferred=abort_deferred, abortable=abortable,
                              check=abort_if_requested))
        subscribe = self.bag_recorder.subscribe
        subscribe(Odometry, 'odom', self._on_odom, RECORDER_ODOM_QOS, run_sample=True)
        subscribe(Odometry, 'ideal_odom', self._on_ideal_odom, RECORDER_IDEAL_ODOM_QOS)
        subscribe(String, 'p3dx_sim/state', self._on_state, LATCHED_QOS, latched=True)
        subscribe(String, 'scenario_info', self._on_scenario_info, SCENARIO_INFO_QOS,
                  latched=True)
        subscribe(String, 'p3dx_sim/config', self._on_simulator_config, LATCHED_QOS,
                  latched=True)
        subscribe(PoseStamped, 'goal_pose', self._on_goal, LATCHED_QOS, latched=True)
        subscribe(JointState, 'joint_states', self._on_joint_states, RECORDER_ODOM_QOS)
        # The scenario node's lockstep answers carry its wheel command for each sample;
        # the writers keep them, so a late discovery loses none.
        subscribe(JointState, ANSWER_TOPIC, self._on_lockstep_answer,
                  LOCKSTEP_ANSWER_HISTORY_QOS)
        _record_bag_only_topics(self.bag_recorder)
        # The simulator of this launch only (ros.sim_identity), when it says which.
        self.sim_identity = SimulatorIdentity(self)
        self._file_exact = self.sim_identity.held(self._file_exact_now)
        self.lockstep = LockstepClient(self, enabled=lockstep, identity=self.sim_identity)
        # A scenario node exits once this node holds its final record (ros.final_record).
        self._receipt = FinalRecordReceipt(self)
        self.get_logger().info(
            f'recording scenario {self.scenario!r} into {self.writer.results_dir} '
            f'({"live window" if self.show else "headless"})')

    # ---- state shared with the live window and callers ---------------------------------

    @property
    def run_index(self):
        """Return the index of the current run (0 for the first, +1 per reset)."""
        return self.runs.run_index

    @property
    def has_unsaved_data(self):
        """Return whether the current run has samples or info not yet saved."""
        return self.runs.has_unsaved_data

    @property
    def holding_run(self):
        """Return whether a run ended by a sim reset waits for its scenario's final word."""
        return self.runs.holding_run

    @property
    def saved_runs(self):
        """Return the saves so far, a list of RunSave."""
        return self.runs.saved_runs

    @property
    def failed_saves(self):
        """Return the error messages of the failed saves so far."""
        return self.runs.failed_saves

    @property
    def final_infos(self):
        """Return the number of the scenario's final words received."""
        return self.runs.final_infos

    def recording_snapshot(self):
        """Return a copy of the current run (a RunRecording) that the caller may keep."""
        return self.runs.recording_snapshot()

    def snapshot_if_changed(self):
        """Return a copy of the current run if it changed since the last call, else None."""
        return self.runs.snapshot_if_changed()

    # ---- subscriptions ------------------------------------------------------------------

    def _on_odom(self, msg, data):
        if not self.sim_identity.accepts_samples:
            return
        self._record_odom(msg)
        run_index, samples = self.runs.run_size()
        # In the bag of the run that holds it, before the answer lets the simulator go on.
        self.bag_recorder.write_sample('odom', data, run_index, samples)
        self.lockstep.answer(msg.header.stamp)
        self._receipt.note_sample('odom', stamp_to_seconds(msg.header.stamp))
        self._save_if_complete()

    def _record_odom(self, msg):
        time_s = stamp_to_seconds(msg.header.stamp)
        pose = pose_from_odometry(msg)
        problem = pose_problem(pose, f'odom at {time_s:.3f} s:')
        if problem is not None:
            # Not finite, or too far for the figures (their extent would overflow).
            self.get_logger().warning(f'{problem}; ignored', throttle_duration_sec=5.0)
            return
        twist = msg.twist.twist
        result = self.runs.record_odom(time_s, pose, twist.linear.x, twist.angular.z)
        if result.reset_from_s is not None:
            with self._timer_lock:
                self._cancel_save_timer()
            self._stopped_at = None
            self.get_logger().info(
                f'odom time went back from {result.reset_from_s:.3f} s to {time_s:.3f} s '
                f'(sim reset): run {self.runs.run_index} starts')
        gap = result.gap
        if gap is not None:
            self.get_logger().warning(
                f'odom samples lost: none between t={gap["from_s"]:.3f} s and '
                f't={gap["to_s"]:.3f} s ({gap["missing_samples"]} missing): the record of '
                f'run {self.runs.run_index} has a gap (metrics "gaps")')
        if result.ended is not None:
            # Saved now, or held until its scenario's final word (RunKeeper.end_run).
            for run in self.runs.end_run(result.ended, self._steady_clock.now()):
                self.runs.save_if_worth(run, 'reset')
            if self.runs.holding_run:
                self._schedule_save()

    def _on_joint_states(self, msg):
        speeds = dict(zip(msg.name, msg.velocity))
        if all(name in speeds for name in WHEEL_JOINTS):
            self.runs.record_wheel_speeds(stamp_to_seconds(msg.header.stamp),
                                          *(speeds[name] for name in WHEEL_JOINTS))

    def _on_lockstep_answer(self, msg):
        if list(msg.name) == list(WHEEL_JOINTS) and len(msg.velocity) == 2:
            self.runs.record_wheel_command(stamp_to_seconds(msg.header.stamp), *msg.velocity)

    def _on_ideal_odom(self, msg):
        pose = pose_from_odometry(msg)
        if all(math.isfinite(v) for v in pose):
            # Kept until this node's simulator is known (the scenario node knew it first).
            self._file_exact(stamp_to_seconds(msg.header.stamp), pose)

    def _file_exact_now(self, time_s, pose):
        self._receipt.note_sample('ideal_odom', time_s)
        self.runs.record_exact(time_s, pose)
        self._save_if_complete()

    def _on_state(self, msg):
        self.sim_state = msg.data
        if msg.data == 'stopped' and self.has_unsaved_data:
            self._stopped_at = self._steady_clock.now()
            self._schedule_save()
            self._save_if_complete()

    def _on_scenario_info(self, msg):
        try:
            info = decode_scenario_info(msg.data)
        except ValueError as error:
            self.get_logger().warning(f'scenario_info ignored ({error}): {msg.data[:200]!r}')
            return
        if info.scenario is not None and info.scenario != self.scenario:
            self.get_logger().warning(
                f'scenario_info is about {info.scenario!r} but parameter scenario is '
                f'{self.scenario!r}; files keep the prefix {self.scenario!r}')
        completed, missing = self.runs.file_info(info)
        if missing:
            self.get_logger().warning(
                f'{missing} scenario event(s) lost before this scenario_info (metrics '
                '"missing_events")')
        if completed is not None:
            self.runs.save_if_worth(completed, 'reset')
        self._receipt.note_info(info)
        self._save_if_complete()

    def _on_simulator_config(self, msg):
        try:
            config = json.loads(msg.data)
            if not isinstance(config, dict):
                raise ValueError('not a JSON object')
        except ValueError as error:
            self.get_logger().warning(f'p3dx_sim/config ignored ({error}): {msg.data[:200]!r}')
            return
        self.runs.set_simulator(config)
        # The commands of the type the simulator takes (DDS keeps one type per topic in a
        # process: a Twist subscription here would keep p3dx_demo's stamped simulator out).
        self.bag_recorder.record(TwistStamped if config.get('cmd_vel_stamped') else Twist,
                                 'cmd_vel', BAG_STREAM_QOS)

    def _on_goal(self, msg):
        position = msg.pose.position
        goal = (position.x, position.y, quaternion_to_yaw(msg.pose.orientation))
        problem = pose_problem(goal, 'goal_pose')
        if problem is not None:
            self.get_logger().warning(f'{problem}: not recorded', throttle_duration_sec=5.0)
            return
        self.runs.set_goal(goal)

    # ---- saving: when (the runs and the saves themselves are RunKeeper's) ---------------

    def _save_if_complete(self):
        if self._stopped_at is None:
            if self.sim_state != 'stopped' or not self.runs.over_before_its_samples():
                return
            self._stopped_at = self._steady_clock.now()
            self._schedule_save()
        if self.runs.missing_for_save():
            return
        self._stopped_at = None
        with self._timer_lock:
            if not self.runs.holding_run:
                self._cancel_save_timer()
        self.save_current_run(reason='stopped')

    def _schedule_save(self):
        with self._timer_lock:
            if self._save_timer is not None:
                return
            self._save_timer = self.create_timer(COMPLETE_CHECK_PERIOD_S, self._on_save_timer,
                                                 clock=self._steady_clock)

    def _cancel_save_timer(self):
        if self._save_timer is not None:
            self._save_timer.cancel()
            self.destroy_timer(self._save_timer)
            self._save_timer = None

    def _on_save_timer(self):
        held = self.runs.take_held(
            expired=lambda since: self._waited_s(since) >= COMPLETE_WAIT_LIMIT_S)
        with self._timer_lock:
            if self._stopped_at is None and not self.runs.holding_run:
                self._cancel_save_timer()
        if held is not None:
            self.get_logger().warning(
                f'run {held.run_index} was ended by a sim reset and its scenario gave no '
                f'final word within {COMPLETE_WAIT_LIMIT_S:g} s: saving it as it is')
            self.runs.save_if_worth(held, 'reset')
        if self._stopped_at is None:
            return
        if self._waited_s(self._stopped_at) < COMPLETE_WAIT_LIMIT_S:
            self._save_if_complete()
            return
        missing = self.runs.missing_for_save()
        with self._timer_lock:
            if not self.runs.holding_run:
                self._cancel_save_timer()
        self._stopped_at = None
        self.get_logger().warning(
            f'simulation stopped {COMPLETE_WAIT_LIMIT_S:g} s ago, still no '
            f'{" and no ".join(missing)}: saving the run as it is')
        self.save_current_run(reason='stopped')

    def _waited_s(self, since):
        """Return the wall-clock time [s] since ``since`` (a steady-clock Time)."""
        return (self._steady_clock.now() - since).nanoseconds * 1e-9

    def save_current_run(self, reason='request'):
        """
        Save the current run if it has unsaved data; return the RunSave or None.

        A run of a single sample is saved only when its scenario's final word says it is
        the whole run (``RunKeeper.save_if_worth``).
        """
        return self.runs.save_current(reason)

    def _write_figures(self, folder, recording):
        """Write the PNG figures of ``recording`` into ``folder``; return their paths."""
        # matplotlib is imported here, after the data: it takes about a second.
        from p3dx_kinematics.plots.run_figures import write_run_figures

        return write_run_figures(ResultsWriter(folder), recording,
                                 error_plot=self.scenario != 'teleop')

    def _write_video(self, folder):
        """Render ``folder/run.mp4`` from the files just written; return ``{'video': path}``."""
        from p3dx_kinematics.handin.video import render_run_folder, VideoAborted

        try:
            # A third signal ends the rendering between two frames (any thread), and raises
            # nothing in the middle of a frame.
            with abort_polled():
                result = render_run_folder(folder, should_abort=abort_requested)
        except VideoAborted:
            self.get_logger().warning(f'video of {folder} aborted by a signal; the data '
                                      'files and figures are saved')
            return {}
        if result.warning:
            self.get_logger().warning(result.warning)
        return {'video': result.path}

    def run_in_main_thread(self, executor, should_stop):
        """
        Spin until ``should_stop()``; with ``show``, the live window runs in this thread.

        Qt wants the main thread, so rclpy then spins in a background thread; the window
        closes when the spinning ends, and the spinning ends when the window is closed.
        """
        if not self.show:
            spin_in_slices(executor, should_stop)
            return
        # Both loops ask should_stop (run_node's latch): either one sees a signal.
        with SpinThread(executor, should_stop) as spinner:
            run_live_window(self, lambda: should_stop() or not spinner.running)

    def interrupt(self, signal_name):
        """Mark the current run, if unsaved, as ended by a signal (``RunKeeper``)."""
        self.runs.mark_interrupted(signal_name)

    def shutdown(self):
        """Save the current run if it has unsaved data (Ctrl-C, SIGTERM, window closed)."""
        if self._shut_down:
            return
        self._shut_down = True
        with self._timer_lock:
            self._cancel_save_timer()
        held = self.runs.take_held()
        if self.context.ok():
            self.lockstep.leave()
        if held is not None:
            self.runs.save_if_worth(held, 'reset')
        self.save_current_run(reason='shutdown')
        try:
            self.bag_recorder.close()
        except InputError as error:
            self.failed_saves.append(str(error))

    def destroy_node(self):
        """Destroy the node; its bag writer process ends too, even without ``shutdown``."""
        try:
            self.bag_recorder.close()
        except InputError as error:
            self.get_logger().error(str(error))
        super().destroy_node()


def _record_bag_only_topics(recorder):
    """
    Record the topics that a bag of the run holds and path_plotter does not read.

    The clock, the robot model and its TF (what Foxglove's 3D panel and rviz2 draw) and the
    unsynchronised wheel commands ``wheel_cmd`` (``cmd_vel`` follows once the simulator's
    config says its type; lockstep commands are in the answers). Not ``goal_markers``:
    go_to_pose builds them for every sample while anyone subscribes (about 160 us each, in
    the lockstep loop), and the goal and the ideal twin are in the bag anyway, as
    ``goal_pose`` and ``ideal_odom``. Without tf2_msgs (the pip route) there is no TF.
    """
    recorder.record_clock(ClockMsg, BAG_STREAM_QOS)
    recorder.record(String, 'robot_description', LATCHED_QOS, latched=True)
    recorder.record(Float64MultiArray, 'wheel_cmd', BAG_STREAM_QOS)
    try:
        from tf2_msgs.msg import TFMessage
    except ImportError:
        return
    recorder.record(TFMessage, '/tf', BAG_STREAM_QOS)
    recorder.record(TFMessage, '/tf_static', BAG_TF_STATIC_QOS, latched=True)


def run_live_window(node, should_quit, run_over=None):
    """
    Show the live window of a PathPlotterNode until it is closed or ``should_quit()``.

    ``run_over()`` (optional) says the scenario has ended: the window then holds (the
    node's ``hold``) or closes.

    Call it in the main thread while an executor spins ``node`` in another thread (that is
    what ``main`` does with ``show`` true; an in-process demo can do the same). Returns the
    LiveWindow, with its redraw counters.
    """
    from p3dx_kinematics.gui.live_window import LiveWindow

    window = LiveWindow(node.snapshot_if_changed, should_quit,
                        with_error=node.scenario != 'teleop',
                        with_goal=node.scenario == 'go_to_pose',
                        redraw_rate_hz=node.redraw_rate_hz,
                        title=f'path_plotter ({node.scenario})', run_over=run_over,
                        hold=node.hold, on_hold=lambda: node.get_logger().info(
                            'run over: the live window stays open until you close it'))
    window.run()
    return window


def main(args=None):
    """Run the path_plotter node on sim time (unless the arguments say); return the exit code."""
    return run_node(lambda _args: PathPlotterNode(), 'path_plotter',
                    with_sim_time_default(args))


if __name__ == '__main__':
    raise SystemExit(main())
