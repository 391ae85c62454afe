"""Test-wide set-up: DDS on loopback only, a private ROS domain per run, headless Qt/matplotlib."""

import contextlib
import os
import random
import tempfile

# Before anything imports rclpy, Qt or matplotlib.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(1, 101)))
os.environ['QT_QPA_PLATFORM'] = 'offscreen'
os.environ['MPLBACKEND'] = 'Agg'
os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='p3dx_test_ros_log_'))
os.environ.pop('DISPLAY', None)
os.environ.pop('WAYLAND_DISPLAY', None)

import pytest  # noqa: E402


@pytest.fixture
def ros_context(monkeypatch):
    """
    Initialise rclpy for one test; yields the Context.

    Every node the test creates is destroyed afterwards, before the context shuts down.
    Nodes left to the garbage collector would keep their DDS participants, and their
    transient-local messages (scenario_info, goal_pose, p3dx_sim/state), alive into the
    next test, which shares the ROS domain.
    """
    import rclpy
    from rclpy.node import Node
    created = []
    original_init = Node.__init__

    def tracking_init(self, *args, **kwargs):
        created.append(self)
        original_init(self, *args, **kwargs)

    monkeypatch.setattr(Node, '__init__', tracking_init)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        for node in reversed(created):
            # Already destroyed by the test, or never fully built: nothing to release.
            with contextlib.suppress(Exception):
                node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)
