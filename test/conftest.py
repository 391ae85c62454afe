"""Test-wide set-up: DDS on loopback only, a private ROS domain per run, headless Qt/matplotlib."""

import contextlib
import os
import signal
import tempfile

import pytest
from ros_domain import bound_udp_ports, choose_domain, SUITE_DOMAINS

# Before anything imports rclpy, Qt or matplotlib.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
# A domain of the suite's own, whatever the terminal exports (the README has every terminal
# export ROS_DOMAIN_ID=42): a simulator left running there must not join the tests.
INHERITED_DOMAIN = os.environ.get('ROS_DOMAIN_ID', '')
SUITE_DOMAIN = choose_domain(
    bound_udp_ports(), avoid=[int(INHERITED_DOMAIN)] if INHERITED_DOMAIN.isdigit() else [])
if SUITE_DOMAIN is not None:
    os.environ['ROS_DOMAIN_ID'] = str(SUITE_DOMAIN)
os.environ['QT_QPA_PLATFORM'] = 'offscreen'
os.environ['MPLBACKEND'] = 'Agg'
os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='p3dx_test_ros_log_'))
os.environ.pop('DISPLAY', None)
os.environ.pop('WAYLAND_DISPLAY', None)
# A suite started in the background (`make test &`, nohup) inherits SIGINT ignored, and so
# would every process it starts: the Ctrl-C tests would then test nothing of ros2 launch's.
# A Python handler here is reset to the default in each child, as from a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_sessionstart(session):
    """Stop at once, with one line, when every domain the suite may use is busy."""
    if SUITE_DOMAIN is None:
        pytest.exit(f'conftest: every ROS domain {SUITE_DOMAINS.start}-{SUITE_DOMAINS.stop - 1} '
                    'has DDS participants on this machine; end some ROS processes or run the '
                    'suite as root (test/isolated.sh gives it a network of its own)',
                    returncode=pytest.ExitCode.USAGE_ERROR)


def pytest_report_header(config):
    """Say which ROS domain the suite runs in, and that the terminal's is left alone."""
    inherited = f" (the environment's {INHERITED_DOMAIN} left alone)" if INHERITED_DOMAIN else ''
    return f'ROS_DOMAIN_ID {SUITE_DOMAIN}, free on this machine{inherited}'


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


KIT_HINT = ('the real ros2 command line and launch are not installed in this venv: run '
            '../shared/ros2-cli-kit/install.sh .venv (make test does it when the kit is '
            'there), or use a ROS 2 Jazzy install')


@pytest.fixture(scope='session')
def qt_app():
    """Return the QApplication of the test session: one per process, alive to its end."""
    from PyQt5.QtWidgets import QApplication
    return QApplication.instance() or QApplication(['pytest'])


@pytest.fixture(scope='session')
def ros2_env(tmp_path_factory):
    """
    Yield the environment of a colcon-built workspace with the real ``ros2``, or skip.

    The package is built from this checkout into a temporary workspace, as a Jazzy user
    does, and ``install/local_setup.bash`` is sourced for the environment.
    """
    import importlib.util
    from pathlib import Path
    import subprocess
    import sys

    bin_dir = Path(sys.executable).parent
    if not (bin_dir / 'ros2').exists() or importlib.util.find_spec('launch_ros') is None \
            or not (bin_dir / 'colcon').exists():
        pytest.skip(KIT_HINT)
    root = Path(__file__).resolve().parent.parent
    workspace = tmp_path_factory.mktemp('colcon_ws')
    env = dict(os.environ, AMENT_PREFIX_PATH=sys.prefix,
               PATH=f'{bin_dir}{os.pathsep}{os.environ["PATH"]}')
    subprocess.run([str(bin_dir / 'colcon'), 'build', '--base-paths', str(root),
                    '--build-base', str(workspace / 'build'),
                    '--install-base', str(workspace / 'install')],
                   cwd=workspace, env=env, check=True, capture_output=True, timeout=300)
    sourced = subprocess.run(
        ['bash', '-c', f'source {workspace}/install/local_setup.bash && env -0'],
        env=env, check=True, capture_output=True, timeout=60).stdout.decode()
    ros2_environment = dict(entry.split('=', 1) for entry in sourced.split('\0') if '=' in entry)
    yield ros2_environment
    # The ros2 commands start a daemon on first use; it must not outlive the suite.
    subprocess.run([str(bin_dir / 'ros2'), 'daemon', 'stop'], env=ros2_environment,
                   capture_output=True, timeout=60)
