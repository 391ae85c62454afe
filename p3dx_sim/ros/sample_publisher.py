"""
What the ``p3dx_sim`` node publishes of the physics: ``/clock`` and the odom sample.

``/clock`` at every physics step; the sample (``odom``, ``joint_states``, ``/tf`` through
``p3dx_sim.ros.robot_state``, and with ``vrep_compat`` ``/pioneerPosition`` and
``/simulationTime``) when the node says. Every message is built once and refilled at each
publish (message construction is slow); stamps are the physics' step count times the step,
in integer nanoseconds of sim time, so that they are exact.
"""

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from p3dx_kinematics.kinematics.wheel_model import WHEEL_JOINTS
from p3dx_kinematics.ros.messages import make_odometry
from p3dx_kinematics.ros.qos import STREAM_QOS
from p3dx_sim.ros.quiet_publisher import create_quiet_publisher
from p3dx_sim.ros.robot_state import RobotStatePublisher
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32

ODOM_TWIST_AT_REST = 1e-9
"""odom twist components below this [m/s, rad/s] are published as exactly 0."""


class SamplePublisher:
    """
    The publishers of ``/clock`` and of the odom sample of ``physics`` on ``node``.

    ``odom_msg`` is the last odom sample published (its stamp is the awaited one of
    lockstep).
    """

    def __init__(self, node, physics, frames, model, step_size_s, vrep_compat):
        """Create the publishers and messages (frames: RobotFrames; model: a P3dxModel)."""
        self._physics = physics
        self._step_ns = int(round(step_size_s * 1e9))
        self.clock_pub = create_quiet_publisher(node, ClockMsg, '/clock', STREAM_QOS)
        self.odom_pub = create_quiet_publisher(node, Odometry, 'odom', STREAM_QOS)
        self._joint_pub = create_quiet_publisher(node, JointState, 'joint_states', STREAM_QOS)
        self.robot_state = RobotStatePublisher(node, frames, model)
        self._vrep_pose_pub = self._vrep_time_pub = None
        if vrep_compat:
            self._vrep_pose_pub = create_quiet_publisher(node, Twist, '/pioneerPosition',
                                                         STREAM_QOS)
            self._vrep_time_pub = create_quiet_publisher(node, Float32, '/simulationTime',
                                                         STREAM_QOS)
        self._clock_msg = ClockMsg()
        self.odom_msg = make_odometry(Time(), physics.pose, frame_id=frames.odom,
                                      child_frame_id=frames.base)
        self._joint_msg = JointState()
        self._joint_msg.name = list(WHEEL_JOINTS)
        self._vrep_pose_msg = Twist()
        self._vrep_time_msg = Float32()
        # The parts refilled at every publish, looked up once (each is a property).
        self._clock_stamp = self._clock_msg.clock
        self._odom_stamp = self.odom_msg.header.stamp
        self._joint_msg.header.stamp = self._odom_stamp  # joint_states: odom's stamp object
        self._odom_position = self.odom_msg.pose.pose.position
        self._odom_orientation = self.odom_msg.pose.pose.orientation
        self._odom_linear = self.odom_msg.twist.twist.linear
        self._odom_angular = self.odom_msg.twist.twist.angular

    def publish_clock(self):
        """Publish ``/clock``: the physics' time now."""
        stamp = self._clock_stamp
        stamp.sec, stamp.nanosec = divmod(self._physics.step_count * self._step_ns,
                                          1_000_000_000)
        self.clock_pub.publish(self._clock_msg)

    def publish_sample(self):
        """Publish the odom sample of the physics' state now (odom, joint_states, /tf...)."""
        physics = self._physics
        x, y, theta, forward, lateral, yaw_rate = physics.state()
        # A body coming to rest decays towards 0 without reaching it (1e-109 m/s): at rest.
        forward = 0.0 if abs(forward) < ODOM_TWIST_AT_REST else forward
        lateral = 0.0 if abs(lateral) < ODOM_TWIST_AT_REST else lateral
        yaw_rate = 0.0 if abs(yaw_rate) < ODOM_TWIST_AT_REST else yaw_rate
        stamp = self._odom_stamp
        stamp.sec, stamp.nanosec = divmod(physics.step_count * self._step_ns, 1_000_000_000)
        position, orientation = self._odom_position, self._odom_orientation
        position.x, position.y = x, y
        orientation.z, orientation.w = math.sin(theta / 2.0), math.cos(theta / 2.0)
        self._odom_linear.x, self._odom_linear.y = forward, lateral
        self._odom_angular.z = yaw_rate
        wheel_angles = physics.wheel_angles
        self.robot_state.publish(self.odom_msg, wheel_angles)
        self.odom_pub.publish(self.odom_msg)
        joints = self._joint_msg
        joints.position = wheel_angles  # stored as array('d'): a copy
        joints.velocity = physics.wheel_speeds
        self._joint_pub.publish(joints)
        if self._vrep_pose_pub is not None:
            position = self._vrep_pose_msg
            position.linear.x, position.linear.y, position.angular.z = x, y, theta
            self._vrep_pose_pub.publish(position)
            self._vrep_time_msg.data = float(physics.time_s)
            self._vrep_time_pub.publish(self._vrep_time_msg)

    def resend_sample(self):
        """
        Publish the last sample's odom and joint_states again (for lockstep clients).

        The whole awaited sample: a recorder keeps joint_states' wheel speeds with the odom
        of the same stamp (a repeat replaces, so sending it twice changes nothing).
        """
        self.odom_pub.publish(self.odom_msg)
        self._joint_pub.publish(self._joint_msg)
