"""
Publishers of latched state without middleware event handlers (a per-step cost saved).

By default rclpy gives every publisher two event handlers (incompatible QoS, incompatible
type), and each is a waitable that every round of a wait-set executor adds, checks and
clears. The simulator at real_time_factor 0 runs one executor round per physics step, and
its latched publishers (``p3dx_sim/state``, ``p3dx_sim/config``, ``robot_description``,
``/tf_static``) publish a few times a run: their handlers would cost every step.
"""

from p3dx_kinematics.ros.messages import LATCHED_QOS
from rclpy.event_handler import PublisherEventCallbacks


def create_latched_publisher(node, msg_type, topic):
    """
    Return a publisher of ``topic`` with ``LATCHED_QOS`` and no middleware event handlers.

    It loses nothing: a reliable, transient-local writer offers the most any reader can ask
    for (no incompatible QoS), and a reader of another type is warned on its side.
    """
    return node.create_publisher(msg_type, topic, LATCHED_QOS,
                                 event_callbacks=PublisherEventCallbacks(
                                     use_default_callbacks=False))
