"""The simulator as the scenario nodes and the speed GUI see it, stepped by the test."""

import json

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from p3dx_kinematics.ros.lockstep import ANSWER_TOPIC
from p3dx_kinematics.ros.messages import make_odometry, pose_from_odometry, stamp_to_seconds
from p3dx_kinematics.ros.qos import LATCHED_QOS, reliable_qos, STREAM_QOS
from rclpy.node import Node
from reference_kinematics import arc_end_pose, HALF_AXLE_M, WHEEL_RADIUS_M
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import Trigger

RECORD_QOS = reliable_qos(1000)
"""What the fake reads from the node under test: deep, so that it records every message."""
STEP_S = 0.02
"""Sim time [s] of one ``step()`` when the test gives no time (the simulator's odom period)."""


def to_stamp(time_s):
    """Return ``time_s`` [s] as a builtin_interfaces Time, to the nearest nanosecond."""
    nanoseconds = int(round(time_s * 1e9))
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


class FakeSimulator(Node):
    """
    Publishes ``/clock`` and ``odom`` when stepped, ``p3dx_sim/state`` when told; no physics.

    The robot follows its commands exactly (the arcs of reference_kinematics, its P3-DX
    figures written out independently of the package): wheel speeds [left, right] from
    ``wheel_cmd`` and the lockstep answers, twists from ``cmd_vel``. It serves
    the ``p3dx_sim/<name>`` services of ``services`` (each call recorded in ``calls``;
    ``stop`` zeroes the wheels and says ``stopped``; those of ``refused`` answer
    ``success`` false and do nothing) and records what a scenario node sends:
    ``twists``, ``wheel_commands`` ``(t, left, right)``, ``answers`` (a count), ``ideal``
    (the ideal_odom messages) and ``ideal_samples`` ``(t, pose, v, omega)``, ``infos``
    (scenario_info, decoded) and ``goal_poses``.
    """

    def __init__(self, context, namespace='', initial_pose=(0.0, 0.0, 0.0),
                 services=('stop',), state=None, name='fake_sim', refused=()):
        """Rest at ``initial_pose`` at sim time 0; publish ``state`` at once if given."""
        super().__init__(name, context=context, namespace=namespace)
        self.initial_pose = tuple(initial_pose)
        self.time_s = 0.0
        # The pose at the last change of command, its time and the command (R, L) [rad/s].
        self._held = (self.initial_pose, 0.0, 0.0, 0.0)
        self.twist = (0.0, 0.0)
        self.calls, self.twists, self.wheel_commands = [], [], []
        self.ideal, self.ideal_samples, self.infos, self.goal_poses = [], [], [], []
        self.answers = 0
        self.clock_publisher = self.create_publisher(Clock, '/clock', STREAM_QOS)
        self.odom_publisher = self.create_publisher(Odometry, 'odom', STREAM_QOS)
        self.state_publisher = self.create_publisher(String, 'p3dx_sim/state', LATCHED_QOS)
        self.create_subscription(Twist, 'cmd_vel', self._on_cmd_vel, RECORD_QOS)
        self.create_subscription(Float64MultiArray, 'wheel_cmd', self._on_wheel_cmd, RECORD_QOS)
        self.create_subscription(JointState, ANSWER_TOPIC, self._on_answer, RECORD_QOS)
        self.create_subscription(Odometry, 'ideal_odom', self._on_ideal, RECORD_QOS)
        self.create_subscription(String, 'scenario_info',
                                 lambda msg: self.infos.append(json.loads(msg.data)), LATCHED_QOS)
        self.create_subscription(PoseStamped, 'goal_pose', self.goal_poses.append, LATCHED_QOS)
        self.refused = tuple(refused)
        for service in services:
            self.create_service(Trigger, f'p3dx_sim/{service}',
                                lambda request, response, s=service: self._serve(s, response))
        if state is not None:
            self.set_state(state)

    @property
    def pose(self):
        """Return the robot's pose [x m, y m, theta rad] at the current sim time."""
        pose, since_s, right, left = self._held
        end = arc_end_pose(pose, right, left, self.time_s - since_s)
        return [float(value) for value in end]

    @property
    def stop_calls(self):
        """Return how many times ``p3dx_sim/stop`` was called."""
        return self.calls.count('stop')

    def _hold(self, left_rad_s, right_rad_s, twist=None):
        self._held = (self.pose, self.time_s, float(right_rad_s), float(left_rad_s))
        self.twist = twist or (
            WHEEL_RADIUS_M * (right_rad_s + left_rad_s) / 2.0,
            WHEEL_RADIUS_M * (right_rad_s - left_rad_s) / (2.0 * HALF_AXLE_M))

    def _on_cmd_vel(self, msg):
        self.twists.append(msg)
        linear, angular = msg.linear.x, msg.angular.z
        self._hold((linear - HALF_AXLE_M * angular) / WHEEL_RADIUS_M,
                   (linear + HALF_AXLE_M * angular) / WHEEL_RADIUS_M, (linear, angular))

    def _on_wheel_cmd(self, msg):
        left, right = msg.data
        self.wheel_commands.append((self.time_s, left, right))
        self._hold(left, right)

    def _on_answer(self, msg):
        self.answers += 1
        if len(msg.velocity) == 2:
            self._hold(*msg.velocity)

    def _on_ideal(self, msg):
        self.ideal.append(msg)
        self.ideal_samples.append((stamp_to_seconds(msg.header.stamp), pose_from_odometry(msg),
                                   msg.twist.twist.linear.x, msg.twist.twist.angular.z))

    def _serve(self, service, response):
        self.calls.append(service)
        if service in self.refused:
            response.success, response.message = False, 'not now'
            return response
        if service == 'stop':
            # As p3dx_sim/stop does: the wheels' set points are zeroed, the state says so.
            self._hold(0.0, 0.0)
            self.set_state('stopped')
        response.success = True
        response.message = f'{service} done'
        return response

    def set_state(self, state):
        """Publish ``state`` on p3dx_sim/state (latched)."""
        self.state_publisher.publish(String(data=state))

    def reset(self, initial_pose=None):
        """
        Do what p3dx_sim/reset does to the robot: back at its start, sim time 0.

        The wheels keep turning at their last command, so that a test sees the node stop
        them after it noticed the reset.
        """
        if initial_pose is not None:
            self.initial_pose = tuple(initial_pose)
        self.time_s = 0.0
        _, _, right, left = self._held
        self._held = (self.initial_pose, 0.0, right, left)

    def step(self, time_s=None, odom=True):
        """Advance to ``time_s`` [s] (default: one STEP_S on); publish /clock, then odom."""
        self.time_s = self.time_s + STEP_S if time_s is None else time_s
        stamp = to_stamp(self.time_s)
        self.clock_publisher.publish(Clock(clock=stamp))
        if odom:
            self.odom_publisher.publish(make_odometry(stamp, self.pose, *self.twist))
