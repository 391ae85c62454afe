"""
The go_to_pose goal and the ideal twin as rviz2 markers, on ``goal_markers``.

``goal_markers`` (visualization_msgs/MarkerArray, reliable, transient local, depth 1) holds
three markers in the odom frame, stamped with the odom sample they belong to:

- ``goal`` 0: a green arrow at the goal pose, pointing along theta_goal (0.5 m long);
- ``ideal_twin`` 0: a blue arrow at the ideal twin's pose (the ``ideal_odom`` pose);
- ``ideal_twin`` 1: the twin's 0.455 x 0.381 m footprint, a translucent blue box.

Published only while someone subscribes (rviz2): building a MarkerArray for every sample
would cost a lockstep run time for nobody.
"""

from p3dx_kinematics.kinematics.robot_geometry import P3DX_CHASSIS_LENGTH_M, P3DX_CHASSIS_WIDTH_M
from p3dx_kinematics.ros.messages import yaw_to_quaternion
from p3dx_kinematics.ros.qos import LATCHED_QOS
from visualization_msgs.msg import Marker, MarkerArray

FOOTPRINT_M = (P3DX_CHASSIS_LENGTH_M, P3DX_CHASSIS_WIDTH_M)
"""Length and width [m] of the drawn footprint: the simulator's chassis."""
FOOTPRINT_HEIGHT_M = 0.05
"""Height [m] of the drawn footprint box."""
ARROW_LENGTH_M = 0.5
ARROW_WIDTH_M = 0.08


def _marker(namespace, marker_id, marker_type, rgba):
    marker = Marker()
    marker.ns, marker.id, marker.type, marker.action = namespace, marker_id, marker_type, \
        Marker.ADD
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = rgba
    marker.pose.orientation.w = 1.0
    return marker


def _place(marker, pose, z=0.0):
    marker.pose.position.x, marker.pose.position.y = float(pose[0]), float(pose[1])
    marker.pose.position.z = z
    marker.pose.orientation = yaw_to_quaternion(float(pose[2]))


class GoalMarkers:
    """The ``goal_markers`` publisher of one node; ``publish`` refills three markers."""

    def __init__(self, node, topic='goal_markers'):
        """Create the publisher and the markers (built once: construction is slow)."""
        self._publisher = node.create_publisher(MarkerArray, topic, LATCHED_QOS)
        goal = _marker('goal', 0, Marker.ARROW, (0.1, 0.8, 0.1, 1.0))
        twin = _marker('ideal_twin', 0, Marker.ARROW, (0.1, 0.3, 0.9, 1.0))
        for arrow in (goal, twin):
            arrow.scale.x, arrow.scale.y, arrow.scale.z = (ARROW_LENGTH_M, ARROW_WIDTH_M,
                                                           ARROW_WIDTH_M)
        footprint = _marker('ideal_twin', 1, Marker.CUBE, (0.1, 0.3, 0.9, 0.35))
        footprint.scale.x, footprint.scale.y = FOOTPRINT_M
        footprint.scale.z = FOOTPRINT_HEIGHT_M
        self._array = MarkerArray(markers=[goal, twin, footprint])

    def publish(self, stamp, frame_id, goal, twin_pose, force=False):
        """
        Publish the goal and the twin pose [x, y, theta] (frame ``frame_id``) at ``stamp``.

        Does nothing while nobody subscribes, unless ``force`` (a changed goal: the latched
        array must not keep the old one for a viewer that comes later).
        """
        if not force and self._publisher.get_subscription_count() == 0:
            return
        goal_marker, twin, footprint = self._array.markers
        for marker in self._array.markers:
            marker.header.stamp = stamp
            marker.header.frame_id = frame_id
        _place(goal_marker, goal, ARROW_WIDTH_M / 2.0)
        _place(twin, twin_pose, FOOTPRINT_HEIGHT_M + ARROW_WIDTH_M / 2.0)
        _place(footprint, twin_pose, FOOTPRINT_HEIGHT_M / 2.0)
        self._publisher.publish(self._array)
