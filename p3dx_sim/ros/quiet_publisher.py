"""
The simulator's publishers, made without middleware event handlers (a per-step cost saved).

By default rclpy gives every publisher two event handlers (incompatible QoS, incompatible
type), and each is a waitable that every round of a wait-set executor adds, checks and
clears. The simulator at real_time_factor 0 runs one executor round per physics step: with
its nine publishers' handlers, a third of the entries of that round. Nothing is lost: when
a reader and a writer cannot match, rclpy and rclcpp warn on the reader's side too ("New
publisher discovered on topic ..., offering incompatible QoS"), and the simulator's readers
of commands (``cmd_vel``, ``wheel_cmd``) keep their handlers, so its log still names a
commanding node that cannot be heard.
"""

from rclpy.event_handler import PublisherEventCallbacks


def create_quiet_publisher(node, msg_type, topic, qos):
    """Return ``node``'s publisher of ``topic`` with ``qos`` and no event handlers."""
    return node.create_publisher(msg_type, topic, qos, event_callbacks=PublisherEventCallbacks(
        use_default_callbacks=False))
