"""Test-wide set-up: DDS on loopback only, a private ROS domain per run, headless Qt/matplotlib."""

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
def ros_context():
    """Initialise rclpy for one test and shut it down afterwards; yields the Context."""
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        if context.ok():
            rclpy.shutdown(context=context)
