"""
ROS 2 node ``path_plotter``: live path plot, error over sim time, results at the end.

Subscribes ``odom`` (the simulated robot), ``ideal_odom`` (the exact model, when the
scenario publishes it), ``p3dx_sim/state``, and the project topics ``scenario_info`` and
``goal_pose``. A sample's time is its header stamp (simulation time). When the sim reports
``stopped`` and the run has unsaved data, and on shutdown (Ctrl-C, SIGTERM), it writes
``<scenario>_trajectory.png``, ``<scenario>_error.png`` (not for teleop),
``<scenario>_trajectory.csv`` and ``<scenario>_metrics.json`` into ``results_dir``.

An odom stamp older than the run's last one (a sim reset) starts a new run; the old run,
if it has unsaved data, is saved first (the new run later overwrites the same files).
ideal_odom samples that go back in time before that first odom of the new run are held
and handed to the new run; stamps repeated within a stream are ignored.

With ``show`` true, the main thread runs the Qt event loop of the live windows and rclpy
spins in a background thread; data cross over under a lock, as a copied snapshot.
"""

from dataclasses import dataclass, field
import json
import math
import signal
import threading
import traceback

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.nodes.common import declare_parameter, pose_from_odometry, \
    quaternion_to_yaw, run_node, stamp_to_seconds, with_sim_time_default
from p3dx_kinematics.package_paths import default_results_directory
from p3dx_kinematics.qt_display import display_available, qt_window_problem
from p3dx_kinematics.results_writer import ResultsWriter
from p3dx_kinematics.run_recording import RunRecording
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

SCENARIOS = ('teleop', 'profile', 'go_to_pose')
# Wall-clock wait between ``stopped`` and the save: the last odom / ideal_odom /
# scenario_info messages travel on other topics and may be delivered just after it.
SAVE_DELAY_S = 0.2
# ideal_odom samples older than the run's last one, held for the run after a reset.
MAX_PENDING_EXACT = 10000

# Best effort is compatible with both reliable and best-effort publishers; the deep queue
# keeps every sample when the executor is briefly busy (e.g. while saving).
POSE_STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000,
                             reliability=ReliabilityPolicy.BEST_EFFORT,
                             durability=DurabilityPolicy.VOLATILE)
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


@dataclass
class SavedRun:
    """One save of a run: its index (0, 1, ... per reset), why, the files and the figures."""

    run_index: int
    reason: str
    paths: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)


class PathPlotterNode(Node):
    """
    Record the simulated and exact paths of a run, plot them, save the results.

    ``saved_runs`` (a list of SavedRun) and ``failed_saves`` (error messages) grow with
    every save, so an in-process caller can wait until a run was written.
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
        self.redraw_rate_hz = declare_parameter(
            self, 'redraw_rate', 10.0, 'Live window redraw rate [Hz] (wall clock)',
            value_range=(0.5, 60.0), read_only=True)
        if self.scenario not in SCENARIOS:
            raise InputError(f'parameter scenario: {self.scenario!r} is not a scenario; '
                             f'expected one of {", ".join(SCENARIOS)}')
        self.writer = ResultsWriter(self.results_dir)
        problem = self.writer.check_writable()
        if problem is not None:
            self.get_logger().error(f'{problem}: results will not be saved')

        self.saved_runs = []
        self.failed_saves = []
        self.sim_state = None
        self._lock = threading.Lock()
        self._recording = RunRecording(self.scenario)
        self._pending_exact = []
        self._run_index = 0
        self._version = 0
        self._saved_version = 0
        self._snapshot_key = None
        self._save_timer = None
        self._shut_down = False
        self._steady_clock = Clock(clock_type=ClockType.STEADY_TIME)

        self.create_subscription(Odometry, 'odom', self._on_odom, POSE_STREAM_QOS)
        self.create_subscription(Odometry, 'ideal_odom', self._on_ideal_odom, POSE_STREAM_QOS)
        self.create_subscription(String, 'p3dx_sim/state', self._on_state, LATCHED_QOS)
        self.create_subscription(String, 'scenario_info', self._on_scenario_info, LATCHED_QOS)
        self.create_subscription(PoseStamped, 'goal_pose', self._on_goal, LATCHED_QOS)
        self.get_logger().info(
            f'recording scenario {self.scenario!r} into {self.writer.results_dir} '
            f'({"live window" if self.show else "headless"})')

    # ---- state shared with the live window and callers ---------------------------------

    @property
    def run_index(self):
        """Return the index of the current run (0 for the first, +1 per reset)."""
        return self._run_index

    @property
    def has_unsaved_data(self):
        """Return whether the current run has samples or info not yet saved."""
        with self._lock:
            return self._dirty_locked()

    def recording_snapshot(self):
        """Return a copy of the current run (a RunRecording) that the caller may keep."""
        with self._lock:
            return self._recording.copy()

    def snapshot_if_changed(self):
        """Return a copy of the current run if it changed since the last call, else None."""
        with self._lock:
            key = (self._run_index, self._version)
            if key == self._snapshot_key:
                return None
            self._snapshot_key = key
            return self._recording.copy()

    def _dirty_locked(self):
        return self._recording.has_data and self._version != self._saved_version

    # ---- subscriptions ------------------------------------------------------------------

    def _on_odom(self, msg):
        time_s = stamp_to_seconds(msg.header.stamp)
        pose = pose_from_odometry(msg)
        if not all(math.isfinite(v) for v in pose):
            self.get_logger().warning(f'odom at {time_s:.3f} s: non-finite pose, ignored',
                                      throttle_duration_sec=5.0)
            return
        previous_run = None
        with self._lock:
            last = self._recording.sim.last_time_s
            if last is not None and time_s < last:
                if self._dirty_locked():
                    previous_run = (self._run_index, self._recording, self._version)
                self._recording = self._recording.new_run()
                self._run_index += 1
                self._version = self._saved_version = 0
                for pending_time_s, pending_pose in self._pending_exact:
                    self._recording.add_exact_pose(pending_time_s, pending_pose)
                self._pending_exact = []
                self._cancel_save_timer()
                self.get_logger().info(
                    f'odom time went back from {last:.3f} s to {time_s:.3f} s (sim reset): '
                    f'run {self._run_index} starts')
            if self._recording.add_sim_pose(time_s, pose):
                self._version += 1
        if previous_run is not None:
            self._save(*previous_run, reason='reset')

    def _on_ideal_odom(self, msg):
        time_s = stamp_to_seconds(msg.header.stamp)
        pose = pose_from_odometry(msg)
        if not all(math.isfinite(v) for v in pose):
            return
        with self._lock:
            last = self._recording.exact.last_time_s
            if last is not None and time_s < last:
                # Time went back on ideal_odom: the sim was reset and this message came in
                # before the first odom of the new run. Keep it for that run.
                if len(self._pending_exact) < MAX_PENDING_EXACT:
                    self._pending_exact.append((time_s, pose))
                return
            if self._recording.add_exact_pose(time_s, pose):
                self._version += 1

    def _on_state(self, msg):
        self.sim_state = msg.data
        if msg.data == 'stopped' and self.has_unsaved_data:
            self._schedule_save()

    def _on_scenario_info(self, msg):
        try:
            info = json.loads(msg.data)
            if not isinstance(info, dict):
                raise ValueError('not a JSON object')
            metrics = info.get('metrics', {})
            if not isinstance(metrics, dict):
                raise ValueError('"metrics" is not a JSON object')
        except ValueError as error:
            self.get_logger().warning(f'scenario_info ignored ({error}): {msg.data[:200]!r}')
            return
        scenario = info.get('scenario')
        if scenario is not None and scenario != self.scenario:
            self.get_logger().warning(
                f'scenario_info is about {scenario!r} but parameter scenario is '
                f'{self.scenario!r}; files keep the prefix {self.scenario!r}')
        with self._lock:
            self._recording.set_info(title=info.get('title'), metrics=metrics)
            self._version += 1

    def _on_goal(self, msg):
        position = msg.pose.position
        goal = (position.x, position.y, quaternion_to_yaw(msg.pose.orientation))
        if not all(math.isfinite(v) for v in goal):
            return
        with self._lock:
            self._recording.set_goal(goal)
            self._version += 1

    # ---- saving -------------------------------------------------------------------------

    def _schedule_save(self):
        with self._lock:
            if self._save_timer is not None:
                return
            self._save_timer = self.create_timer(SAVE_DELAY_S, self._on_save_timer,
                                                 clock=self._steady_clock)

    def _cancel_save_timer(self):
        if self._save_timer is not None:
            self._save_timer.cancel()
            self.destroy_timer(self._save_timer)
            self._save_timer = None

    def _on_save_timer(self):
        with self._lock:
            self._cancel_save_timer()
        self.save_current_run(reason='stopped')

    def save_current_run(self, reason='request'):
        """
        Save the current run if it has unsaved data; return the SavedRun or None.

        A run after a reset that holds a single sample is not saved: it would replace the
        files of the run before it with an empty plot.
        """
        with self._lock:
            if not self._dirty_locked():
                return None
            if self._run_index > 0 and len(self._recording.sim) < 2:
                self.get_logger().info(
                    f'run {self._run_index} has a single sample: not saved (the files keep '
                    f'run {self._run_index - 1})')
                return None
            run = (self._run_index, self._recording.copy(), self._version)
        return self._save(*run, reason=reason)

    def _save(self, run_index, recording, version, reason):
        try:
            metrics = recording.metrics()
            paths = self.writer.write_run(recording, error_plot=self.scenario != 'teleop',
                                          metrics=metrics)
        except Exception as error:  # noqa: B902 - a failed save must not end the recording
            detail = str(error) if isinstance(error, InputError) else repr(error)
            message = f'results of run {run_index} not (all) saved: {detail}'
            self.get_logger().error(message)
            self.failed_saves.append(message)
            return None
        with self._lock:
            if run_index == self._run_index:
                self._saved_version = max(self._saved_version, version)
        saved = SavedRun(run_index=run_index, reason=reason, paths=paths, metrics=metrics)
        self.saved_runs.append(saved)
        error_m = metrics.get('final_position_error_m')
        self.get_logger().info(
            f'run {run_index} saved ({reason}): {metrics["samples"]} samples, '
            f'{metrics["sim_duration_s"]:.2f} s'
            + ('' if error_m is None else f', final position error {error_m:.4f} m')
            + f', into {self.writer.results_dir}')
        return saved

    def shutdown(self):
        """Save the current run if it has unsaved data (Ctrl-C, SIGTERM, window closed)."""
        if self._shut_down:
            return
        self._shut_down = True
        with self._lock:
            self._cancel_save_timer()
        self.save_current_run(reason='shutdown')


def run_live_window(node, should_quit):
    """
    Show the live windows of a PathPlotterNode until they are closed or ``should_quit()``.

    Call it in the main thread while an executor spins ``node`` in another thread (that is
    what ``main`` does with ``show`` true; an in-process demo can do the same). Returns the
    LiveWindow, with its redraw counters.
    """
    from p3dx_kinematics.plotting import LiveWindow

    window = LiveWindow(node.snapshot_if_changed, should_quit,
                        with_error=node.scenario != 'teleop',
                        with_goal=node.scenario == 'go_to_pose',
                        redraw_rate_hz=node.redraw_rate_hz,
                        title=f'path_plotter ({node.scenario})')
    window.run()
    return window


class _LiveWindowExecutor(SingleThreadedExecutor):
    """
    An executor whose ``spin`` runs the Qt live window in this thread, rclpy in another.

    Used by ``main`` through ``run_node``; a node with ``show`` false spins as usual.
    """

    def spin(self):
        nodes = self.get_nodes()
        node = nodes[0] if nodes else None
        if node is None or not getattr(node, 'show', False):
            super().spin()
            return
        quit_requested = threading.Event()
        previous = {sig: signal.signal(sig, lambda *_: quit_requested.set())
                    for sig in (signal.SIGINT, signal.SIGTERM)}
        spinner = threading.Thread(target=self._spin_quietly, name='rclpy_spin', daemon=True)
        spinner.start()
        try:
            run_live_window(node, lambda: (quit_requested.is_set() or not spinner.is_alive()
                                           or not self.context.ok()))
        finally:
            self.shutdown(timeout_sec=2.0)
            spinner.join(timeout=2.0)
            for sig, handler in previous.items():
                signal.signal(sig, handler)

    def _spin_quietly(self):
        # The window polls this thread: when it ends (shut down, or an error), it closes.
        try:
            super().spin()
        except ExternalShutdownException:
            pass
        except Exception:  # noqa: B902 - reported here, the main thread only sees the end
            traceback.print_exc()


def main(args=None):
    """Run the path_plotter node on sim time (unless the arguments say); return the exit code."""
    # rclpy's signal handlers may shut the context down: saving needs no ROS.
    return run_node(lambda _args: PathPlotterNode(), with_sim_time_default(args),
                    executor_factory=_LiveWindowExecutor, rclpy_signal_handlers=True)


if __name__ == '__main__':
    raise SystemExit(main())
