"""
The ``profile_follower`` node: drive a wheel-speed profile file on simulation time (point 3).

It reads the profile at start-up (a bad file ends the node with exit code 2 before anything
moves) and plays it from the sim time t0 of the first odom sample it is given. As a lockstep
client (parameter ``lockstep``, default true) it answers every odom sample with the wheel
speeds of the segment in force at that sample's time, and the simulator steps no further
until it has: segment ``i`` acts from exactly ``t0 + d_0 + ... + d_(i-1)`` (a publish
instant when the durations are multiples of the publish period), in every process layout.
Unsynchronised (``lockstep`` false) it waits until the simulator reports ``running`` and its
clock has advanced, and republishes ``wheel_cmd`` on a sim-time timer; the switch is then
checked on every odom message and timer tick, never against the wall clock.

Alongside, it publishes ``ideal_odom``: the exact pose of the kinematic model driven by the
same profile, in closed form at the stamp of every simulator odom message
(:class:`~p3dx_kinematics.kinematics.command_history.CommandHistory`; the whole profile is known in
advance, so each segment is fed in at its nominal switch time). It cannot drift, whatever
the callback rate: this is the seed's "posicion exacta".

After the last segment it commands zero, waits ``settle_time`` [s] of simulation time,
publishes the final ``scenario_info`` and calls ``p3dx_sim/stop`` (``stop_sim_when_done``) in
place of the answer to the last sample, which makes path_plotter save the results.

Usage: ``profile_follower [profile] [--ros-args -p command_rate:=50.0 ...]``; a positional
file name (as the seed passed it) overrides the ``profile`` parameter.
"""

import sys

from nav_msgs.msg import Odometry
from p3dx_kinematics.control.profiles import load_profile, segment_index_in
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.command_history import CommandHistory
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics, WheelSpeeds
from p3dx_kinematics.ros.messages import make_odometry, pose_from_odometry, stamp_to_seconds
from p3dx_kinematics.ros.parameters import declare_geometry_parameters, declare_parameter, \
    make_read_only
from p3dx_kinematics.ros.process import EXIT_FAILURE, EXIT_OK, run_node
from p3dx_kinematics.ros.qos import CONTROLLER_ODOM_QOS, IDEAL_ODOM_QOS, LATCHED_QOS, STREAM_QOS
from p3dx_kinematics.ros.scenario_node import ScenarioNode
from rclpy.parameter import Parameter
from rclpy.utilities import remove_ros_args
from std_msgs.msg import Float64MultiArray, String

NODE_NAME = 'profile_follower'
SCENARIO = 'profile'
# Simulation time has a resolution of 1 ns; a switch time less than that ahead of the clock
# (a rounding artefact of t0 + d_0 + ... in floating point) is due now, not one tick later.
CLOCK_RESOLUTION_S = 1e-9

WAITING, RUNNING, SETTLING, STOPPING, DONE = 'waiting', 'running', 'settling', 'stopping', 'done'
MAX_LOGGED_SEGMENTS = 20
"""Segment starts logged one per line; a longer profile's others are in the run's events."""
PROFILE_TABLE_LIMIT = 1000
"""Longest profile [segments] whose table the final metrics hold (``profile_segments``)."""


class ProfileFollowerNode(ScenarioNode):
    """
    Play a wheel-speed profile on the simulator and publish the exact model beside it.

    Public state for tests and the in-process demo: ``profile`` (the WheelSpeedProfile),
    ``phase`` (waiting, running, settling, stopping, done), ``start_time_s`` (t0, None
    until started), ``history`` (the exact model, None until started), ``segment_starts``
    (a list of ``(index, nominal_time_s, actual_time_s)``), ``finished`` (a Future) and
    ``exit_code``.
    """

    def __init__(self, profile_override=None, **kwargs):
        """
        Declare and validate the parameters, read the profile, set up the ROS interfaces.

        ``profile_override`` (a file name or path, e.g. from the command line) replaces
        the ``profile`` parameter.
        """
        if profile_override is not None:
            # Over -p profile:=... too: the node's own overrides win over the command line's.
            kwargs['parameter_overrides'] = [*kwargs.get('parameter_overrides', ()), Parameter(
                'profile', Parameter.Type.STRING, str(profile_override))]
        super().__init__(NODE_NAME, **kwargs)
        self._use_simulation_time()
        profile_name = declare_parameter(
            self, 'profile', 'taller2_profile.txt',
            'wheel-speed profile: a file name in the package resources/, or a path',
            read_only=True)
        self.command_rate_hz = declare_parameter(
            self, 'command_rate', 20.0,
            'rate [Hz, simulation time] at which wheel_cmd is republished; keep it above '
            '1/cmd_timeout of the simulator', value_range=(1.0, 1000.0), read_only=True)
        self.settle_time_s = declare_parameter(
            self, 'settle_time', 1.0,
            'simulation time [s] to wait at zero command after the last segment before '
            'stopping the simulation', value_range=(0.0, 3600.0), read_only=True)
        self.lockstep_enabled = declare_parameter(
            self, 'lockstep', True,
            'answer every odom sample with the wheel command (lockstep client of the '
            'simulator); false: republish wheel_cmd unsynchronised at command_rate',
            read_only=True)
        self.stop_sim_when_done = declare_parameter(
            self, 'stop_sim_when_done', True,
            'call p3dx_sim/stop when the profile is over (path_plotter then saves results)',
            read_only=True)
        self.geometry = declare_geometry_parameters(self)
        if not isinstance(profile_name, str) or not profile_name.strip():
            raise InputError(
                f'parameter profile must be a file name or path, got {profile_name!r}')
        self.kinematics = DifferentialDriveKinematics(self.geometry)
        self.profile = load_profile(profile_name.strip(), self.geometry.max_wheel_speed_rad_s)

        self.phase = WAITING
        self.sim_state = None
        self.start_time_s = None
        self.history = None
        self.segment_starts = []
        self._switch_times = []
        self._segment_index = None
        self._now_s = 0.0
        self._metrics = {'profile_file': self.profile.name, 'profile_path': self.profile.source,
                         'segments': len(self.profile),
                         'profile_duration_s': self.profile.total_duration_s}

        self._wheel_publisher = self.create_publisher(Float64MultiArray, 'wheel_cmd', STREAM_QOS)
        self._ideal_publisher = self.create_publisher(Odometry, 'ideal_odom', IDEAL_ODOM_QOS)
        self.start_scenario(SCENARIO)
        self.create_subscription(String, 'p3dx_sim/state', self._on_state, LATCHED_QOS)
        self.create_subscription(Odometry, 'odom', self._on_odom, CONTROLLER_ODOM_QOS)
        self.join_lockstep(self.lockstep_enabled)
        self._last_ideal_s = None
        if not self.lockstep.enabled:
            self.create_timer(1.0 / self.command_rate_hz, self._on_timer)
        self._last_odom_s = None
        self._period_checked = False
        # Every parameter is read once, at start (declared read-only), the clock too.
        make_read_only(self, 'use_sim_time')
        self._publish_scenario_info()
        self.get_logger().info(
            f'profile {self.profile.source}: {len(self.profile)} segment(s), '
            f'{self.profile.total_duration_s:g} s; waiting for the simulator to run')

    # ---- parameters -------------------------------------------------------------------

    def _use_simulation_time(self):
        # Everything here is timed on simulation time; on the wall clock it would be wrong.
        if not self.get_parameter('use_sim_time').value:
            self.set_parameters([Parameter('use_sim_time', Parameter.Type.BOOL, True)])
            self.get_logger().info('use_sim_time set to true: the profile runs on /clock')

    # ---- callbacks --------------------------------------------------------------------

    def _on_state(self, msg):
        self.sim_state = msg.data
        if msg.data == 'stopped' and self.phase == SETTLING:
            # The profile is over; only the settling time was left.
            self._finish_profile(stop_sim=False)
        elif msg.data == 'stopped' and self.phase == RUNNING:
            reason = (f'the simulation was stopped at t={self._now_s:.3f} s, before the '
                      'profile ended')
            self.get_logger().error(f'{reason}; wheels stopped')
            self._metrics['profile_completed'] = False
            self._metrics['aborted'] = reason
            self._publish_scenario_info(final=True)
            self._complete(EXIT_FAILURE)

    def _on_odom(self, msg):
        if not self.sim_identity.accepts_samples:
            return
        stamp_s = stamp_to_seconds(msg.header.stamp)
        went_back = self._last_odom_s is not None and stamp_s < self._last_odom_s
        if not self._period_checked and self._last_odom_s is not None \
                and stamp_s > self._last_odom_s:
            self._warn_short_segments(stamp_s - self._last_odom_s)
        self._last_odom_s = stamp_s
        if went_back and self.phase in (RUNNING, SETTLING):
            self._abort_on_reset(stamp_s)
        if self._metrics.get('aborted'):
            return
        if self.phase == WAITING:
            if not self.lockstep.enabled and (self.sim_state != 'running' or stamp_s <= 0.0):
                return
            self._start(stamp_s, pose_from_odometry(msg))
        # The exact pose at t does not depend on the command for t: publish it first, before
        # the end of the profile calls p3dx_sim/stop.
        pose = self.history.pose_at(stamp_s)
        vx, _, omega = self.history.body_velocity_at(stamp_s)
        self._ideal_publisher.publish(make_odometry(msg.header.stamp, pose, vx, omega))
        self._last_ideal_s = stamp_s
        self._tick(stamp_s)
        if self.phase in (RUNNING, SETTLING):
            self.lockstep.answer(msg.header.stamp, self._wheel_command())

    def _warn_short_segments(self, period_s):
        """Warn once if segments are shorter than the odom period ``period_s`` [s]."""
        self._period_checked = True
        short = self.profile.count_shorter_than(period_s - CLOCK_RESOLUTION_S)
        self._metrics['segments_shorter_than_odom_period'] = short
        if short:
            self.get_logger().warning(
                f'{short} of {len(self.profile)} segment(s) last less than the odom period '
                f'{period_s:g} s: the wheels get the segment in force at each odom sample, so '
                'such a segment is held for a whole period or, when no sample falls in it, '
                'skipped; ideal_odom follows the file exactly (the error shows the '
                "difference). Lengthen them or raise the simulator's publish_rate")

    def _abort_on_reset(self, stamp_s):
        # The exact model and the segment schedule belong to the old time line.
        reason = (f'the simulation was reset during the profile (sim time went back from '
                  f'{self._now_s:.3f} s to {stamp_s:.3f} s)')
        self.get_logger().error(f'{reason}; wheels stopped; start the profile again')
        self._metrics['profile_completed'] = False
        self._metrics['aborted'] = reason
        self._publish_scenario_info(final=True)
        self._complete(EXIT_FAILURE)

    def _on_timer(self):
        if self.phase == WAITING or self.phase == DONE:
            return
        self._tick(self.get_clock().now().nanoseconds * 1e-9)
        self._publish_command()

    # ---- the profile ------------------------------------------------------------------

    def _start(self, time_s, pose):
        self.start_time_s = time_s
        self._now_s = time_s
        self._switch_times = self.profile.switch_times(time_s)
        self.history = self.profile.schedule_on(
            CommandHistory(pose, time_s, self.kinematics), time_s)
        self._metrics['profile_start_time_s'] = time_s
        self._metrics['profile_end_time_s'] = self._switch_times[-1]
        self.phase = RUNNING
        self.get_logger().info(
            f'simulator running: profile starts at t0={time_s:.3f} s from pose '
            f'[{pose[0]:.3f}, {pose[1]:.3f}, {pose[2]:.3f}]')

    def _tick(self, time_s):
        """Advance the profile to simulation time ``time_s`` [s] (never backwards)."""
        if time_s < self._now_s:
            time_s = self._now_s
        self._now_s = time_s
        if self.phase == RUNNING:
            # On the switch times computed once: a constant cost per sample, however long
            # the profile.
            index = segment_index_in(self._switch_times, time_s + CLOCK_RESOLUTION_S)
            last = len(self.profile) - 1 if index is None else index
            if self._segment_index is None or last > self._segment_index:
                first = 0 if self._segment_index is None else self._segment_index + 1
                for skipped in range(first, last + 1):
                    self._log_segment_start(skipped, time_s)
                self._segment_index = last
                if index is not None:
                    self._publish_command()
            if index is None:
                self._end_profile(time_s)
        settled_s = self._switch_times[-1] + self.settle_time_s
        if self.phase == SETTLING and time_s + CLOCK_RESOLUTION_S >= settled_s:
            self._finish_profile()

    def _log_segment_start(self, index, time_s):
        segment = self.profile[index]
        nominal_s = self._switch_times[index]
        self.segment_starts.append((index, nominal_s, time_s))
        self.scenario_info.add_event(time_s, (
            f'line {segment.line_number}: R {segment.right_rad_s:g}, L {segment.left_rad_s:g} '
            f'rad/s for {segment.duration_s:g} s'))
        if index > MAX_LOGGED_SEGMENTS:
            return
        if index == MAX_LOGGED_SEGMENTS:
            self.get_logger().info(
                f'segments after the {MAX_LOGGED_SEGMENTS}th are not logged (the profile has '
                f'{len(self.profile)}); the events of the run list every one')
            return
        linear, angular = self.kinematics.twist_from_wheel_speeds(segment.wheels)
        self.get_logger().info(
            f'segment {index + 1}/{len(self.profile)} (line {segment.line_number}): '
            f'right {segment.right_rad_s:g} rad/s, left {segment.left_rad_s:g} rad/s -> '
            f'v {linear:.4f} m/s, omega {angular:.4f} rad/s for {segment.duration_s:g} s, '
            f'at t={time_s:.3f} s (nominal {nominal_s:.3f} s)')

    def _end_profile(self, time_s):
        self.phase = SETTLING
        self.scenario_info.add_event(time_s, 'profile over: wheels at 0')
        delays = [actual - nominal for _, nominal, actual in self.segment_starts]
        self._metrics['max_switch_delay_s'] = max(delays + [time_s - self._switch_times[-1]])
        self._publish_command()
        self.get_logger().info(
            f'profile over at t={time_s:.3f} s (nominal {self._switch_times[-1]:.3f} s); '
            f'zero command, settling for {self.settle_time_s:g} s')

    def _finish_profile(self, stop_sim=True):
        # STOPPING: the sim's own `stopped` report must not end the run a second time.
        self.phase = STOPPING
        end_s = self._switch_times[-1]
        self._metrics['profile_completed'] = True
        self._metrics['exact_final_pose'] = [float(v) for v in self.history.pose_at(end_s)]
        self._publish_scenario_info(final=True)
        if not (stop_sim and self.stop_sim_when_done):
            self._complete(EXIT_OK)
            return
        # The wheels are at zero since the profile's end: a simulation that goes on
        # (a refused stop) leaves the robot standing.
        self.stop_simulation(lambda _stopped: self._complete(EXIT_OK))

    def _complete(self, exit_code):
        if self.finished.done():
            return
        self.phase = DONE
        self.exit_code = exit_code
        self._publish_command()
        self.finish()

    def interrupt(self, signal_name):
        """Publish the final scenario_info of a run a signal ended: ``interrupted`` names it."""
        if self.phase in (STOPPING, DONE) or self._metrics.get('aborted'):
            return  # the run had ended already (its final scenario_info is out)
        self._metrics['profile_completed'] = False
        self._metrics['interrupted'] = signal_name
        self._publish_scenario_info(final=True)

    def shutdown(self):
        """Command zero wheel speeds and leave lockstep (run_node calls this at the end)."""
        if self.context.ok():
            self._wheel_publisher.publish(Float64MultiArray(data=[0.0, 0.0]))
            self.lockstep.leave()

    # ---- outputs ----------------------------------------------------------------------

    def _wheel_command(self):
        """Return the WheelSpeeds [rad/s] in force: the segment's, or zero."""
        if self.phase == RUNNING and self._segment_index is not None:
            segment = self.profile[self._segment_index]
            return WheelSpeeds(float(segment.left_rad_s), float(segment.right_rad_s))
        return WheelSpeeds(0.0, 0.0)

    def _publish_command(self):
        # In lockstep the command travels in the answer to each odom sample instead.
        if not self.lockstep.enabled:
            self._wheel_publisher.publish(Float64MultiArray(data=list(self._wheel_command())))

    def _publish_scenario_info(self, final=False):
        metrics = dict(self._metrics)
        if final and len(self.profile) <= PROFILE_TABLE_LIMIT:
            # The table itself, so that a saved run says what was driven: in the final word
            # only (the events name every segment as it starts, and a long profile's table
            # would make each message as long as the profile).
            metrics['profile_segments'] = [
                {'line': s.line_number, 'right_rad_s': s.right_rad_s,
                 'left_rad_s': s.left_rad_s, 'duration_s': s.duration_s} for s in self.profile]
        started = self.start_time_s is not None
        self.scenario_info.publish(f'profile {self.profile.name}', metrics, final=final,
                                   t_s=self._now_s if started else None,
                                   end_s=self._last_ideal_s if final else None)


def positional_profile(argv):
    """
    Return the profile named as a positional argument in ``argv`` (program name first).

    ROS arguments (``--ros-args ...``) are ignored; None when there is no positional
    argument; more than one raises InputError.
    """
    positional = remove_ros_args(args=list(argv))[1:]
    if not positional:
        return None
    if len(positional) != 1:
        raise InputError(
            'profile_follower takes at most one argument, the profile file (a name in '
            f'resources/ or a path), got {len(positional)}: {" ".join(positional)}')
    return positional[0]


def main(args=None):
    """Run the node; ``args`` is argv-like (program name first), default ``sys.argv``."""
    argv = sys.argv if args is None else list(args)
    return run_node(
        lambda _args: ProfileFollowerNode(profile_override=positional_profile(argv)),
        'profile_follower', argv)


if __name__ == '__main__':
    sys.exit(main())
