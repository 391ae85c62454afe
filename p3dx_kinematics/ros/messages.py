"""Message helpers: odometry, quaternions, stamps (the QoS profiles are in ros/qos)."""

import math

from geometry_msgs.msg import Quaternion
from nav_msgs.msg import Odometry


def yaw_to_quaternion(yaw_rad):
    """Return the geometry_msgs Quaternion of a rotation by ``yaw_rad`` about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw_rad / 2.0), w=math.cos(yaw_rad / 2.0))


def quaternion_to_yaw(quaternion):
    """Return the yaw [rad] in (-pi, pi] of a geometry_msgs Quaternion (planar motion)."""
    q = quaternion
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose_from_odometry(msg):
    """Return ``(x [m], y [m], theta [rad])`` of a nav_msgs Odometry message."""
    position = msg.pose.pose.position
    return position.x, position.y, quaternion_to_yaw(msg.pose.pose.orientation)


def stamp_to_seconds(stamp):
    """Return a builtin_interfaces Time as float seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def make_odometry(stamp, pose, linear_m_s=0.0, angular_rad_s=0.0, *, frame_id='odom',
                  child_frame_id='base_link'):
    """
    Build an Odometry message for ``pose`` [x, y, theta] in ``frame_id``.

    The twist is in the child (robot) frame, as REP-105 says for nav_msgs/Odometry.
    """
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    msg.pose.pose.position.x = float(pose[0])
    msg.pose.pose.position.y = float(pose[1])
    msg.pose.pose.orientation = yaw_to_quaternion(float(pose[2]))
    msg.twist.twist.linear.x = float(linear_m_s)
    msg.twist.twist.angular.z = float(angular_rad_s)
    return msg
