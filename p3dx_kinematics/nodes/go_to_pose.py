"""
The ``go_to_pose`` node: drives the robot to a goal pose with Siegwart's polar control law.

Assignment point 4. The start is the first ``odom`` pose; on every ``odom`` message (sim
time, at most ``control_rate`` times per second) the control law of
``p3dx_kinematics.control.polar_control`` gives the twist. As a lockstep client (parameter
``lockstep``, default true) the node answers each odom sample with that twist as wheel
speeds, so the command acts from the sample's own sim time on; unsynchronised, it publishes
the twist on ``cmd_vel``. ``ideal_odom`` (with the odom stamp) is the exact kinematic robot:
by default (``ideal_model`` ``twin``) the closed-loop twin of
``p3dx_kinematics.control.ideal_twin``, the same controller driving the exact model on the
same control instants; with ``replay`` the robot's own commands replayed open loop on the
exact model. When the goal is reached (or
``timeout`` runs out) the robot is stopped, the final figures go out on ``scenario_info``
and ``p3dx_sim/stop`` is called instead of an answer, so that the run ends on that very
sample and path_plotter saves the ``go_to_pose_*`` results.

A new goal on ``goal_pose`` (what rviz2's "2D Goal Pose" tool publishes; parameter
``accept_goal_pose``, default true) replaces the goal while the run goes on: it acts from
the next odom sample on, the run continues to it, the latched ``goal_pose`` and
``scenario_info`` are published again, and the final metrics record the last goal and
every change. The goal and the ideal twin are drawn on ``goal_markers`` (rviz2).

Usage: ``go_to_pose [x y theta] [--ros-args -p k_rho:=1.0 ...]``; three positional numbers
override the ``goal`` parameter.

Over 500 lines, for a reason: about 80 of them declare its 20 parameters, each with its
description and range, and the node's own part is what remains: the control instants,
the goal changes and the final metrics (the law, the twin, the markers and the end of the
run are in modules of their own).
"""

import math
import sys

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from p3dx_kinematics.control.ideal_twin import ClosedLoopTwin
from p3dx_kinematics.control.polar_control import (
    DEFAULT_HEADING_TOLERANCE_RAD, DEFAULT_K_ALPHA, DEFAULT_K_BETA, DEFAULT_K_RHO,
    DEFAULT_MAX_ANGULAR_SPEED_RAD_S, DEFAULT_MAX_LINEAR_SPEED_M_S,
    DEFAULT_POSITION_TOLERANCE_M, DEFAULT_TURN_GAIN, MODE_APPROACH, parse_goal, PolarController,
    PolarGains, TwistLimits)
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.angles import wrap_angle
from p3dx_kinematics.kinematics.command_history import CommandHistory
from p3dx_kinematics.kinematics.limits import pose_problem
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics, WheelSpeeds
from p3dx_kinematics.nodes.goal_markers import GoalMarkers
from p3dx_kinematics.ros.messages import make_odometry, pose_from_odometry, quaternion_to_yaw, \
    stamp_to_seconds, yaw_to_quaternion
from p3dx_kinematics.ros.parameters import declare_geometry_parameters, declare_parameter, \
    make_read_only
from p3dx_kinematics.ros.process import EXIT_FAILURE, EXIT_OK, run_node, with_sim_time_default
from p3dx_kinematics.ros.qos import CONTROLLER_ODOM_QOS, GOAL_QOS, IDEAL_ODOM_QOS, LATCHED_QOS, \
    STREAM_QOS
from p3dx_kinematics.ros.scenario_node import ScenarioNode
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.utilities import remove_ros_args
from std_msgs.msg import String

DEFAULT_GOAL = [40.0, 40.0, math.pi / 2.0]
SCENARIO = 'go_to_pose'
# What ideal_odom is, by the ideal_model parameter; the plots name the curve with it.
IDEAL_MODEL_LABELS = {
    'twin': 'ideal twin: the same controller on the exact model',
    'replay': 'open-loop replay of the commands, ideal kinematics',
}


def positional_goal(argv):
    """
    Return the goal given as positional numbers in ``argv`` (program name first), or None.

    ROS arguments (``--ros-args ...``) are ignored. Anything but exactly three finite numbers
    raises InputError.
    """
    positional = remove_ros_args(args=list(argv))[1:]
    if not positional:
        return None
    if len(positional) != 3:
        raise InputError(
            'go_to_pose takes the goal as three numbers x [m] y [m] theta [rad], '
            f'got {len(positional)} argument(s): {" ".join(positional)}')
    return parse_goal(positional, source='the goal on the command line')


class GoToPoseNode(ScenarioNode):
    """
    Polar-coordinate go-to-pose controller on sim time (node ``go_to_pose``).

    ``finished`` (an rclpy Future) completes when the run is over; ``exit_code`` is then 0
    if the goal was reached and 1 on timeout.
    """

    def __init__(self, goal_override=None, **kwargs):
        """Declare and check the parameters, create the topics; raise InputError if bad."""
        super().__init__('go_to_pose', **kwargs)
        self._declare_parameters(goal_override)
        self.kinematics = DifferentialDriveKinematics(self.geometry)
        self.gains = PolarGains(self._k_rho, self._k_alpha, self._k_beta)
        self.controller = self._make_controller()
        if self.controller.warning:
            self.get_logger().warning(self.controller.warning)

        self._cmd_pub = self.create_publisher(Twist, 'cmd_vel', STREAM_QOS)
        self._ideal_pub = self.create_publisher(Odometry, 'ideal_odom', IDEAL_ODOM_QOS)
        self._goal_pub = self.create_publisher(PoseStamped, 'goal_pose', LATCHED_QOS)
        self.start_scenario(SCENARIO, exact_label=IDEAL_MODEL_LABELS[self._ideal_model])
        self._odom_sub = self.create_subscription(
            Odometry, 'odom', self._on_odom, CONTROLLER_ODOM_QOS)
        self.create_subscription(String, 'p3dx_sim/state', self._on_sim_state, LATCHED_QOS)
        if self._accept_goal_pose:
            # The node's own latched goal_pose comes back as no change.
            self.create_subscription(PoseStamped, 'goal_pose', self._on_goal_pose, GOAL_QOS)
        self._markers = GoalMarkers(self)
        # Every parameter is read once, at start (declared read-only), the clock too.
        make_read_only(self, 'use_sim_time')
        self.join_lockstep(self._lockstep)

        self.history = None
        self.twin = None
        self.start_time_s = None
        self.start_pose = None
        self.last_command = None
        self.result = None
        self._last_stamp_s = None
        self._next_control_s = None
        self._last_wheels = WheelSpeeds(0.0, 0.0)
        self._odom_frame = 'odom'
        self._pending_goal = None
        self.goal_changes = []
        self._publish_goal_pose()
        self._publish_scenario_info({})
        x, y, theta = self.goal
        self.get_logger().info(
            f'goal [{x:.3f}, {y:.3f}, {theta:.3f} rad]; {self._gains_text()}; waiting for odom')

    def _make_controller(self):
        """Return a new PolarController with this node's goal, gains, limits, tolerances."""
        return PolarController(
            self.goal, self.gains,
            TwistLimits(self._max_linear_speed, self._max_angular_speed, self.kinematics),
            position_tolerance_m=self._position_tolerance,
            heading_tolerance_rad=self._heading_tolerance,
            allow_reverse=self._allow_reverse, turn_gain=self._turn_gain)

    # -- parameters ---------------------------------------------------------------------

    def _declare_parameters(self, goal_override):
        try:
            self._declare_parameters_unchecked()
        except ParameterException as error:
            raise InputError(f'go_to_pose parameter: {error}') from None
        if goal_override is not None:
            self.goal = parse_goal(goal_override, source='the goal on the command line')
        else:
            self.goal = parse_goal(self._goal_parameter, source='parameter goal')

    def _declare_parameters_unchecked(self):
        self._goal_parameter = self.declare_parameter(
            'goal', DEFAULT_GOAL, ParameterDescriptor(
                description='goal pose [x m, y m, theta rad] in the odom frame; three '
                            'positional numbers on the command line override it',
                # So that goal:=[10, 5, 0] (integers) works too; parse_goal checks it.
                dynamic_typing=True, read_only=True)).value
        gain_range = (-1000.0, 1000.0)
        self._k_rho = declare_parameter(
            self, 'k_rho', DEFAULT_K_RHO, 'v = k_rho rho [1/s]; must be > 0',
            value_range=gain_range, read_only=True)
        self._k_alpha = declare_parameter(
            self, 'k_alpha', DEFAULT_K_ALPHA,
            'omega = k_alpha alpha + k_beta beta [1/s]; k_alpha - k_rho must be > 0',
            value_range=gain_range, read_only=True)
        self._k_beta = declare_parameter(
            self, 'k_beta', DEFAULT_K_BETA,
            'omega = k_alpha alpha + k_beta beta [1/s], Siegwart sign; must be < 0',
            value_range=gain_range, read_only=True)
        self._max_linear_speed = declare_parameter(
            self, 'max_linear_speed', DEFAULT_MAX_LINEAR_SPEED_M_S,
            'limit of |v| [m/s]; v and omega are scaled together', value_range=(0.001, 10.0),
            read_only=True)
        self._max_angular_speed = declare_parameter(
            self, 'max_angular_speed', DEFAULT_MAX_ANGULAR_SPEED_RAD_S,
            'limit of |omega| [rad/s]; v and omega are scaled together',
            value_range=(0.001, 50.0), read_only=True)
        self._position_tolerance = declare_parameter(
            self, 'position_tolerance', DEFAULT_POSITION_TOLERANCE_M,
            'distance to the goal [m] below which the robot turns in place to theta_goal',
            value_range=(0.001, 10.0), read_only=True)
        self._heading_tolerance = declare_parameter(
            self, 'heading_tolerance', DEFAULT_HEADING_TOLERANCE_RAD,
            'heading error [rad] at which the goal is reached (default 2 deg)',
            value_range=(0.0001, math.pi), read_only=True)
        self._turn_gain = declare_parameter(
            self, 'turn_gain', DEFAULT_TURN_GAIN,
            'omega = turn_gain * heading error [1/s] when turning in place at the goal',
            value_range=(0.01, 100.0), read_only=True)
        self._allow_reverse = declare_parameter(
            self, 'allow_reverse', True,
            'drive backwards when the goal is behind the robot (|alpha| > pi/2)', read_only=True)
        self._control_rate = declare_parameter(
            self, 'control_rate', 50.0,
            'control rate [Hz, sim time]; the law runs on odom messages, at most this often',
            value_range=(0.1, 1000.0), read_only=True)
        self._timeout = declare_parameter(
            self, 'timeout', 600.0,
            'give up after this much sim time [s] from the first odom', value_range=(0.1, 1e6),
            read_only=True)
        self._ideal_model = declare_parameter(
            self, 'ideal_model', 'twin',
            'what ideal_odom is: twin (the same controller driving the exact kinematic '
            'model) or replay (these commands replayed open loop on the exact model)',
            read_only=True)
        if self._ideal_model not in IDEAL_MODEL_LABELS:
            raise InputError(f'parameter ideal_model must be one of '
                             f'{", ".join(IDEAL_MODEL_LABELS)}, got {self._ideal_model!r}')
        self._lockstep = declare_parameter(
            self, 'lockstep', True,
            'answer every odom sample with the command (lockstep client of the simulator); '
            'false: publish cmd_vel unsynchronised', read_only=True)
        self._accept_goal_pose = declare_parameter(
            self, 'accept_goal_pose', True,
            'take a new goal from the goal_pose topic (rviz2 "2D Goal Pose") while running; '
            'the run continues to it and the metrics record every change', read_only=True)
        self._stop_sim_when_done = declare_parameter(
            self, 'stop_sim_when_done', True,
            'call p3dx_sim/stop when the goal is reached or the timeout runs out', read_only=True)
        self.geometry = declare_geometry_parameters(self)

    # -- messages -----------------------------------------------------------------------

    def _gains_metrics(self):
        """Return the gains and the limits and tolerances they act within (for the report)."""
        return {'k_rho': self._k_rho, 'k_alpha': self._k_alpha, 'k_beta': self._k_beta,
                'limits': {
                    'max_linear_speed_m_s': self._max_linear_speed,
                    'max_angular_speed_rad_s': self._max_angular_speed,
                    'max_wheel_speed_rad_s': self.geometry.max_wheel_speed_rad_s,
                    'wheel_radius_m': self.geometry.wheel_radius_m,
                    'wheel_separation_m': self.geometry.wheel_separation_m,
                    'position_tolerance_m': self._position_tolerance,
                    'heading_tolerance_rad': self._heading_tolerance,
                    'turn_gain_1_s': self._turn_gain,
                    'allow_reverse': self._allow_reverse,
                    'control_rate_hz': self._control_rate,
                    'timeout_s': self._timeout}}

    def _goal_metrics(self):
        return {'goal': list(self.goal), 'goal_changes': list(self.goal_changes)}

    def _twin_metrics(self, stamp_s):
        """Return the twin's figures at ``stamp_s`` (none without a twin)."""
        if self.twin is None:
            return {}
        x, y, theta = self.twin.pose_at(stamp_s)
        done = self.twin.done_time_s
        return {
            'twin_goal_reached': self.twin.done,
            'twin_time_to_goal_s': None if done is None else round(done - self.start_time_s, 6),
            'twin_final_distance_to_goal_m': math.hypot(self.goal[0] - x, self.goal[1] - y),
            'twin_final_heading_error_to_goal_deg': math.degrees(
                wrap_angle(theta - self.goal[2])),
        }

    def _gains_text(self):
        return f'k_rho={self._k_rho:g}, k_alpha={self._k_alpha:g}, k_beta={self._k_beta:g}'

    def _title(self):
        x, y, theta = self.goal
        return (f'goal [{x:.1f}, {y:.1f}, {math.degrees(theta):.0f} deg], {self._gains_text()}, '
                f'max speed {self._max_linear_speed:g} m/s')

    def _publish_scenario_info(self, metrics, final=False):
        # It speaks at the last sample handled: a word that crosses a sim reset still goes
        # to the run it is about.
        # The final word names the last ideal_odom sample: the recorder acknowledges it
        # once that is in (ros.final_record).
        self.scenario_info.publish(self._title(), metrics, final=final,
                                   t_s=self._last_stamp_s,
                                   end_s=self._last_stamp_s if final else None)

    def _publish_goal_pose(self):
        msg = PoseStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self._odom_frame
        msg.pose.position.x = float(self.goal[0])
        msg.pose.position.y = float(self.goal[1])
        msg.pose.orientation = yaw_to_quaternion(self.goal[2])
        self._goal_pub.publish(msg)

    def _command(self, stamp, linear_m_s, angular_rad_s):
        """Send the twist that acts from the odom sample ``stamp`` on."""
        if not self.lockstep.enabled:
            self._publish_twist(linear_m_s, angular_rad_s)
            return
        self._last_wheels = self.kinematics.wheel_speeds_from_twist(linear_m_s, angular_rad_s)
        self.lockstep.answer(stamp, self._last_wheels)

    def _publish_twist(self, linear_m_s, angular_rad_s):
        msg = Twist()
        msg.linear.x = float(linear_m_s)
        msg.angular.z = float(angular_rad_s)
        self._cmd_pub.publish(msg)

    # -- control ------------------------------------------------------------------------

    def _on_odom(self, msg):
        if not self.sim_identity.accepts_samples:
            return
        stamp_s = stamp_to_seconds(msg.header.stamp)
        pose = pose_from_odometry(msg)
        if self.history is None:
            if msg.header.frame_id and msg.header.frame_id != self._odom_frame:
                # A robot with a frame_prefix: the goal is in its odom frame.
                self._odom_frame = msg.header.frame_id
                self._publish_goal_pose()
            self._start(stamp_s, pose)
        elif stamp_s < self._last_stamp_s:
            if self.result is None:
                self._abort(f'the simulation was reset (sim time went back from '
                            f'{self._last_stamp_s:.3f} s to {stamp_s:.3f} s)',
                            self._last_stamp_s)
            return
        repeated = stamp_s == self._last_stamp_s
        self._last_stamp_s = stamp_s
        # The exact pose at t does not depend on the command for t: publish it first, before
        # a finishing run calls p3dx_sim/stop.
        ideal = self.twin if self.twin is not None else self.history
        velocity = ideal.body_velocity_at(stamp_s)
        ideal_pose = ideal.pose_at(stamp_s)
        self._ideal_pub.publish(make_odometry(
            msg.header.stamp, ideal_pose, velocity[0], velocity[2],
            frame_id=self._odom_frame, child_frame_id=msg.child_frame_id or 'base_link'))
        self._markers.publish(msg.header.stamp, self._odom_frame, self.goal, ideal_pose)
        if self.result is not None:
            return
        if self._pending_goal is not None and not repeated:
            self._apply_goal_change(msg.header.stamp, stamp_s)
        if not repeated and stamp_s + 1e-9 >= self._next_control_s:
            self._control(msg.header.stamp, stamp_s, pose, msg.twist.twist.linear.x,
                          msg.twist.twist.angular.z)
        elif self.lockstep.enabled:
            # Between control instants (or a sample sent again) the last command holds.
            self.lockstep.answer(msg.header.stamp, self._last_wheels)

    def _on_goal_pose(self, msg):
        """Take a goal_pose in the odom frame as the goal from the next odom sample on."""
        position = msg.pose.position
        goal = (position.x, position.y, quaternion_to_yaw(msg.pose.orientation))
        if msg.header.frame_id not in ('', self._odom_frame):
            self.get_logger().warning(
                f'goal_pose ignored: it is in frame {msg.header.frame_id!r}; go_to_pose takes '
                f'goals in the odom frame {self._odom_frame!r} (rviz2: set Fixed Frame to it)')
            return
        problem = pose_problem(goal, 'goal_pose')
        if problem is not None:
            # Not finite, or beyond what the numbers carry (a 1e308 would make the distance
            # to it inf, and the command NaN): one line, and the run goes on.
            self.get_logger().warning(f'{problem}: ignored')
            return
        current = self._pending_goal or self.goal
        if abs(goal[0] - current[0]) <= 1e-9 and abs(goal[1] - current[1]) <= 1e-9 \
                and abs(wrap_angle(goal[2] - current[2])) <= 1e-9:
            return  # the node's own goal_pose, or a goal that changes nothing
        if self.result is not None:
            self.get_logger().info('goal_pose ignored: the run is over')
            return
        self._pending_goal = (float(goal[0]), float(goal[1]), wrap_angle(goal[2]))

    def _apply_goal_change(self, stamp, stamp_s):
        goal, self._pending_goal = self._pending_goal, None
        self.goal = goal
        self.controller = self._make_controller()
        if self.twin is not None:
            self.twin.drive_to_new_goal(self._make_controller())
        self.goal_changes.append({'time_s': round(stamp_s - self.start_time_s, 6),
                                  'goal': list(goal)})
        self.get_logger().info(
            f'new goal [{goal[0]:.3f}, {goal[1]:.3f}, {goal[2]:.3f} rad] from goal_pose at '
            f't={stamp_s:.3f} s; the run continues to it')
        self._publish_goal_pose()
        self._publish_scenario_info({})
        ideal = self.twin if self.twin is not None else self.history
        self._markers.publish(stamp, self._odom_frame, self.goal, ideal.pose_at(stamp_s),
                              force=True)

    def _on_sim_state(self, msg):
        # The sim clock stands still once stopped: the sim-time timeout would never come.
        if msg.data == 'stopped' and self.history is not None and self.result is None:
            self._abort('the simulation was stopped before the goal was reached',
                        self._last_stamp_s)

    def _abort(self, reason, stamp_s):
        """End the run without the goal: zero twist, exit code 1, no p3dx_sim/stop call."""
        self._publish_twist(0.0, 0.0)
        self.lockstep.leave()
        self.result = {
            'time_to_goal_s': None, 'goal_reached': False, 'timed_out': False,
            'aborted': reason, **self._goal_metrics(), **self._gains_metrics(),
        }
        self.exit_code = EXIT_FAILURE
        self.get_logger().error(
            f'{reason} after {stamp_s - self.start_time_s:.2f} s of sim time; robot stopped')
        self._publish_scenario_info(self.result, final=True)
        self.finish()

    def _start(self, stamp_s, pose):
        self.start_time_s = stamp_s
        self.start_pose = pose
        self._next_control_s = stamp_s
        self.history = CommandHistory(pose, stamp_s, self.kinematics)
        if self._ideal_model == 'twin':
            self.twin = ClosedLoopTwin(self._make_controller(), pose, stamp_s, self.kinematics)
        self.get_logger().info(
            f'start [{pose[0]:.3f}, {pose[1]:.3f}, {pose[2]:.3f} rad] at t={stamp_s:.3f} s')
        distance = math.hypot(self.goal[0] - pose[0], self.goal[1] - pose[1])
        if distance < self._position_tolerance:
            self.get_logger().warning(
                f'the goal is {distance:.3f} m from the start, within position_tolerance '
                f'({self._position_tolerance:g} m): the robot only turns in place to the goal '
                'heading')

    def _control(self, stamp, stamp_s, pose, measured_linear, measured_angular):
        period = 1.0 / self._control_rate
        # A fixed schedule: late messages do not shift the following control instants.
        while self._next_control_s <= stamp_s + 1e-9:
            self._next_control_s += period
        if self.twin is not None:
            self.twin.control(stamp_s)
        command = self.controller.update(pose, measured_linear, measured_angular)
        self._note_phase(stamp_s, command)
        self.last_command = command
        elapsed = stamp_s - self.start_time_s
        if command.done:
            self._end_run(stamp, stamp_s, pose, reached=True)
            return
        if elapsed >= self._timeout:
            self._end_run(stamp, stamp_s, pose, reached=False)
            return
        self.history.set_twist(stamp_s, command.linear_m_s, command.angular_rad_s)
        self._command(stamp, command.linear_m_s, command.angular_rad_s)

    def _note_phase(self, stamp_s, command):
        """Record an event when the controller's mode or driving direction changes."""
        previous = self.last_command
        if command.done:
            return  # the end of the run: the figures mark it anyway
        if previous is None or command.mode != previous.mode or (
                command.mode == MODE_APPROACH and command.reverse != previous.reverse):
            if command.mode == MODE_APPROACH:
                label = 'approach, driving ' + ('backwards' if command.reverse else 'forwards')
            else:
                label = 'at the goal position: turn in place to the goal heading'
            self.scenario_info.add_event(stamp_s, label)

    def _end_run(self, stamp, stamp_s, pose, reached):
        """
        Zero the command at ``stamp``, publish the final figures, stop the simulation.

        In lockstep the p3dx_sim/stop call takes the place of the answer to ``stamp``: the
        simulator takes no step past it, so the run ends on the sample that decided it.
        """
        self.history.set_twist(stamp_s, 0.0, 0.0)
        elapsed = stamp_s - self.start_time_s
        distance = math.hypot(self.goal[0] - pose[0], self.goal[1] - pose[1])
        # Same sign and name as path_plotter's metric: theta - theta_goal. (Its
        # final_heading_error_deg is the sim against the exact model, a different figure.)
        heading_error = math.degrees(wrap_angle(pose[2] - self.goal[2]))
        start_distance = math.hypot(self.goal[0] - self.start_pose[0],
                                    self.goal[1] - self.start_pose[1])
        # The straight-line bound assumes one goal from the start: none after a change.
        bound = None if self.goal_changes else start_distance / self._max_linear_speed
        self.result = {
            'time_to_goal_s': round(elapsed, 6) if reached else None,
            'goal_reached': reached,
            'timed_out': not reached,
            'final_distance_to_goal_m': distance,
            'final_heading_error_to_goal_deg': heading_error,
            'straight_line_bound_s': bound,
            'time_to_goal_ratio': elapsed / bound if reached and bound else None,
            'ideal_model': self._ideal_model,
            **self._twin_metrics(stamp_s),
            **self._goal_metrics(), **self._gains_metrics(),
        }
        self.exit_code = EXIT_OK if reached else EXIT_FAILURE
        if reached:
            self.get_logger().info(
                f'goal reached in {elapsed:.2f} s of sim time: distance {distance:.4f} m, '
                f'heading error {heading_error:.2f} deg')
        else:
            self.get_logger().error(
                f'timeout: goal not reached after {elapsed:.2f} s of sim time (timeout '
                f'{self._timeout:g} s); distance {distance:.4f} m, heading error '
                f'{heading_error:.2f} deg; robot stopped')
        self._publish_scenario_info(self.result, final=True)
        if not self._stop_sim_when_done:
            self._command(stamp, 0.0, 0.0)
            self.finish()
            return
        if not self.lockstep.enabled:
            self._publish_twist(0.0, 0.0)
        self.stop_simulation(lambda stopped: self._end_after_stop(stamp, stopped))

    def _end_after_stop(self, stamp, stopped):
        if not stopped:
            self._command(stamp, 0.0, 0.0)  # the simulation goes on: with the robot still
        self.finish()

    def interrupt(self, signal_name):
        """Publish the final scenario_info of a run a signal ended: ``interrupted`` names it."""
        if self.result is not None:
            return  # the run had ended already (its final scenario_info is out)
        self.result = {'time_to_goal_s': None, 'goal_reached': False, 'timed_out': False,
                       'interrupted': signal_name, **self._gains_metrics()}
        self._publish_scenario_info(self.result, final=True)

    def shutdown(self):
        """Send a zero twist (the robot must not keep the last command) and leave lockstep."""
        if self.context.ok():
            self._publish_twist(0.0, 0.0)
            self.lockstep.leave()


def main(args=None):
    """
    Run the node on sim time (unless the arguments set use_sim_time); return the exit code.

    ``args`` is argv-like (program name first), default ``sys.argv``.
    """
    argv = with_sim_time_default(args)
    return run_node(lambda _args: GoToPoseNode(goal_override=positional_goal(argv)),
                    'go_to_pose', argv)


if __name__ == '__main__':
    sys.exit(main())
