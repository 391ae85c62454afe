"""
The simulator's TF and robot description: ``/tf``, ``/tf_static``, ``robot_description``.

What robot_state_publisher would do for a real robot, done by the simulator itself, from
the model of ``p3dx_sim.physics.robot_description`` (the same parameters the physics steps):

``robot_description`` (std_msgs/String, reliable, transient local, depth 1)
    The URDF text, latched: a subscriber that comes late (rviz2's RobotModel) still gets it.
``/tf_static`` (tf2_msgs/TFMessage, reliable, transient local, depth 1)
    The fixed joints (``base_link`` -> ``chassis``, ``caster``), sent once at start.
``/tf`` (tf2_msgs/TFMessage, reliable, depth 100)
    With every ``odom`` sample, stamped with that sample's sim time: ``odom`` ->
    ``base_link`` (the pose of odom itself, REP-105) and ``base_link`` -> ``left_wheel``,
    ``right_wheel`` (the wheel angles of ``joint_states``), while anyone subscribes. The
    simulator publishes the wheels itself rather than leaving them to
    robot_state_publisher: the pip route has no robot_state_publisher, the angles are the
    physics' own at exactly the odom stamp, and a robot_state_publisher would need a second
    copy of the URDF as a launch parameter that could disagree with the simulator's
    ``wheel_radius``.

Frame names come from ``declare_frame_parameters``: ``odom_frame``, ``base_frame``,
``frame_prefix``. ``tf2_msgs`` has no wheel on PyPI: without it (a venv without the ros2 CLI
kit's interfaces) TF is off and everything else runs as before. That is the normal venv run,
so it is said at debug level only, until someone asks for TF: the first subscriber of
``/tf`` or ``/tf_static`` (rviz2, tf2_echo) gets one warning saying why there is none.
"""

import math

from p3dx_kinematics.kinematics.wheel_model import WHEEL_JOINTS
from p3dx_kinematics.ros.parameters import declare_parameter
from p3dx_kinematics.ros.qos import LATCHED_QOS, TF_QOS
from p3dx_sim.physics.robot_description import p3dx_urdf, RobotFrames
from p3dx_sim.ros.quiet_publisher import create_quiet_publisher
from p3dx_sim.ros.tf_wire import TfWire
from rclpy.clock import Clock, ClockType
from std_msgs.msg import String

NO_TF_MESSAGE = ('no /tf here: tf2_msgs is not installed (rviz2 needs it; see '
                 'docs/simulator.md, "Without tf2_msgs")')
TF_WATCH_PERIOD_S = 1.0
"""Wall-clock period [s] of the look for a /tf subscriber when there is no /tf."""


def declare_frame_parameters(node):
    """Declare ``odom_frame``, ``base_frame`` and ``frame_prefix``; return RobotFrames."""
    defaults = RobotFrames()
    return RobotFrames(
        odom_frame=declare_parameter(node, 'odom_frame', defaults.odom_frame,
                                     'Odometry frame (odom.header.frame_id, TF parent), '
                                     'before frame_prefix', read_only=True),
        base_frame=declare_parameter(node, 'base_frame', defaults.base_frame,
                                     'Robot base frame (odom.child_frame_id, the URDF root '
                                     'link), before frame_prefix', read_only=True),
        frame_prefix=declare_parameter(node, 'frame_prefix', defaults.frame_prefix,
                                       'Prepended to every TF frame id, e.g. robot1/ for a '
                                       'namespaced robot; empty for none', read_only=True))


def axis_angle_quaternion(axis, angle_rad):
    """Return the unit quaternion ``(x, y, z, w)`` of a turn of ``angle_rad`` about ``axis``."""
    half = angle_rad / 2.0
    sine = math.sin(half)
    return axis[0] * sine, axis[1] * sine, axis[2] * sine, math.cos(half)


class RobotStatePublisher:
    """
    Publish the robot description at once and the TF of each odom sample on ``publish``.

    ``enabled`` says whether TF is on (tf2_msgs importable); the description is published
    either way.
    """

    def __init__(self, node, frames, model):
        """Latch the URDF of ``model`` (a P3dxModel) and the fixed joints on ``node``."""
        self.frames = frames
        self._description_pub = create_quiet_publisher(node, String, 'robot_description',
                                                       LATCHED_QOS)
        self._description_pub.publish(String(data=p3dx_urdf(
            model.geometry, model.parameters, model.base_link)))
        try:
            from tf2_msgs.msg import TFMessage
            from geometry_msgs.msg import TransformStamped
        except ImportError:
            self.enabled = False
            # On the pip route this is normal, not a fault (tf2_msgs has no wheel; a ROS 2
            # install has it, ros2-cli-kit/install-interfaces.sh builds it): not a line of
            # every run, but a warning for the one who asks for TF and gets none.
            node.get_logger().debug(NO_TF_MESSAGE)
            self._watch = node.create_timer(TF_WATCH_PERIOD_S, lambda: self._watch_tf(node),
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
            return
        self.enabled = True
        self._tf_pub = create_quiet_publisher(node, TFMessage, '/tf', TF_QOS)
        static = [joint for joint in model.joints if joint.kind == 'fixed']
        # The wheels, in the order of joint_states and of the physics' wheel_angles.
        self._wheels = [next(joint for joint in model.joints if joint.name == name)
                        for name in WHEEL_JOINTS]

        def transform(parent, child, xyz=(0.0, 0.0, 0.0)):
            message = TransformStamped()
            message.header.frame_id = frames.frame(parent)
            message.child_frame_id = frames.frame(child)
            translation = message.transform.translation
            translation.x, translation.y, translation.z = (float(value) for value in xyz)
            message.transform.rotation.w = 1.0
            return message

        # Stamped at sim time 0, when the simulator starts: a fixed joint holds at any time.
        static_pub = create_quiet_publisher(node, TFMessage, '/tf_static', LATCHED_QOS)
        static_pub.publish(TFMessage(transforms=[
            transform(joint.parent, joint.child, joint.xyz) for joint in static]))
        # The wheels' translations are fixed: only the rotations change from sample to sample.
        self._wheel_offsets = [tuple(float(value) for value in joint.xyz)
                               for joint in self._wheels]
        self._tf_wire = TfWire(TFMessage(
            transforms=[transform(frames.odom_frame, frames.base_frame)]
            + [transform(joint.parent, joint.child, joint.xyz) for joint in self._wheels]))

    def _watch_tf(self, node):
        """Warn once, and stop looking, when someone subscribes to the TF that is not there."""
        if node.count_subscribers('/tf') + node.count_subscribers('/tf_static') == 0:
            return
        self._watch.cancel()
        node.get_logger().warning(f'a node subscribes to /tf, but {NO_TF_MESSAGE}')

    def publish(self, odom, wheel_angles_rad):
        """
        Publish ``/tf`` for the odom sample ``odom`` (a filled nav_msgs/Odometry).

        ``wheel_angles_rad`` is (left, right) [rad], the joint_states positions. Every
        transform carries the odom's stamp; odom -> base is the odom pose itself. Nothing
        is sent while nobody subscribes (/tf is volatile: nobody misses anything), which
        keeps a lockstep run without a TF listener as fast as without TF (a subscriber count
        costs about 1 us). The message goes as CDR bytes patched in place (``tf_wire``).
        """
        if not self.enabled or self._tf_pub.get_subscription_count() == 0:
            return
        pose, stamp = odom.pose.pose, odom.header.stamp
        position, orientation = pose.position, pose.orientation
        transforms = [(position.x, position.y, position.z,
                       orientation.x, orientation.y, orientation.z, orientation.w)]
        for joint, offset, angle in zip(self._wheels, self._wheel_offsets, wheel_angles_rad):
            transforms.append(offset + axis_angle_quaternion(joint.axis, angle))
        self._tf_pub.publish(self._tf_wire.encode(stamp.sec, stamp.nanosec, transforms))
