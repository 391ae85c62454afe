"""
The teleop screen as a person sees it: teleop_keyboard and p3dx_demo in an 80x24 pty.

Real processes (the simulator, teleop_keyboard, p3dx_ctl, p3dx_demo); the screen is read
through ``terminal_model`` (80 columns, autowrap), the robot through its odom topic.
"""

import fcntl
import os
from pathlib import Path
import pty
import select
import signal
import struct
import subprocess
import sys
import termios
import time

from nav_msgs.msg import Odometry
from p3dx_kinematics.teleop.commands import key_map_lines
import pytest
from rclpy.node import Node
from ros_harness import make_executor, spin_until
from terminal_model import TerminalModel

BIN = Path(sys.executable).parent
NAMESPACE = 'teleop_screen'
ROS_NAMESPACE = ['-r', f'__ns:=/{NAMESPACE}']
pytestmark = pytest.mark.e2e


class PtyProcess:
    """A process whose stdin, stdout and stderr are one 80x24 pseudo-terminal."""

    def __init__(self, argv):
        """Start ``argv`` on a new pty (its own session, so signals go to its group)."""
        self.master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack('HHHH', 24, 80, 0, 0))
        self.screen = TerminalModel(80)
        self.process = subprocess.Popen(argv, stdin=slave, stdout=slave, stderr=slave,
                                        start_new_session=True)
        os.close(slave)

    def read_until(self, predicate, timeout_s=30.0):
        """Read output until ``predicate(screen)`` holds; return whether it did."""
        deadline = time.monotonic() + timeout_s  # a safety net against a hung test
        while not predicate(self.screen):
            if time.monotonic() > deadline:
                return False
            if select.select([self.master], [], [], 0.05)[0]:
                try:
                    data = os.read(self.master, 65536)
                except OSError:  # the child closed the terminal
                    return predicate(self.screen)
                self.screen.feed(data.decode(errors='replace'))
        return True

    def type_keys(self, keys):
        """Type ``keys`` (bytes) on the terminal."""
        os.write(self.master, keys)

    def finish(self):
        """Quit with Ctrl-C; return the exit code (reading the last output meanwhile)."""
        self.type_keys(b'\x03')
        self.read_until(lambda _screen: self.process.poll() is not None, 30.0)
        return self.process.wait(timeout=30)

    def close(self):
        """Kill the process group if a failed test left it running; close the pty."""
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()
        os.close(self.master)


def status(screen):
    """Return the status line (the cursor's row)."""
    return screen.cursor_line


def assert_teleop_lines_fit(screen):
    """Every key map line, note and status line fits 80 columns and starts its own row."""
    ours = tuple(key_map_lines(0.6, 0.2)) + (
        'key ', 'motor_model ', 'no sim ', 'running ', 'PAUSED ', 'STOPPED ')
    for index, line in enumerate(screen.lines()):
        if line.startswith(ours) or line.strip().startswith(('forward', 'arcs', 'speeds')):
            assert len(line) <= 79 and screen.line_fits(index), line
            assert index not in screen.wrapped_rows, line


@pytest.fixture
def paused_simulator():
    process = subprocess.Popen(
        [str(BIN / 'simulator'), '--ros-args', *ROS_NAMESPACE, '-p', 'autostart:=false',
         '-p', 'real_time_factor:=1.0'],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    yield process
    os.killpg(process.pid, signal.SIGINT)
    assert process.wait(timeout=20) == 0


class OdomWatch(Node):
    """Keeps the last odom sample: time [s] and x [m]."""

    def __init__(self, **kwargs):
        super().__init__('teleop_screen_watch', namespace=NAMESPACE, **kwargs)
        self.samples = []
        self.create_subscription(Odometry, 'odom', self._on_odom, 10)

    def _on_odom(self, msg):
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        self.samples.append((stamp, msg.pose.pose.position.x))


def ctl(*arguments):
    done = subprocess.run([str(BIN / 'p3dx_ctl'), *arguments, '--ros-args', *ROS_NAMESPACE],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_key_map_at_start_paused_keys_ignored_and_no_old_key_after_start(
        paused_simulator, ros_context):
    watch = OdomWatch(context=ros_context)
    executor = make_executor(ros_context, watch)
    # A misspelt parameter makes rclpy log a warning after the screen is up.
    teleop = PtyProcess([str(BIN / 'teleop_keyboard'), '--ros-args', *ROS_NAMESPACE,
                         '-p', 'sped:=0.8'])
    try:
        assert teleop.read_until(lambda screen: status(screen).startswith('PAUSED'))
        lines = teleop.screen.lines()
        assert lines[:4] == key_map_lines(0.6, 0.2)  # the key map, before anything else
        assert teleop.read_until(lambda screen: any('sped' in line for line in screen.lines()))
        assert 'sped' not in status(teleop.screen)

        teleop.type_keys(b'w')
        assert teleop.read_until(lambda screen: any(
            line.startswith('key w ignored: the simulation is paused')
            for line in screen.lines()))
        # The note is written above the status line, which is redrawn just after it.
        paused_status = ('PAUSED  | set 0.50 m/s  1.00 rad/s | keys ignored'
                         '      v +0.00 w +0.00 | h keys')
        assert teleop.read_until(lambda screen: status(screen) == paused_status), \
            status(teleop.screen)

        assert ctl('start').startswith('start:')
        assert teleop.read_until(lambda screen: status(screen).startswith('running'))
        # One simulated second later the robot has not moved: the paused key did nothing.
        assert spin_until(executor, lambda: watch.samples and watch.samples[-1][0] >= 1.5,
                          30.0)
        assert max(abs(x) for _, x in watch.samples) < 1e-6

        teleop.type_keys(b'w')  # while running, the key drives
        assert teleop.read_until(lambda screen: 'forward ' in status(screen))
        assert status(teleop.screen) == ('running | set 0.50 m/s  1.00 rad/s | forward'
                                         '           v +0.50 w +0.00 | h keys')
        assert spin_until(executor, lambda: watch.samples[-1][1] > 0.05, 30.0)

        assert ctl('pause').startswith('pause:')
        assert teleop.read_until(lambda screen: status(screen).startswith('PAUSED'))
        assert teleop.finish() == 0
        assert_teleop_lines_fit(teleop.screen)
        assert not any('[WARN]' in line and line.startswith(('running', 'PAUSED'))
                       for line in teleop.screen.lines())
    finally:
        teleop.close()
        executor.shutdown()
        watch.destroy_node()


def test_p3dx_demo_teleop_keeps_other_nodes_logs_above_the_status_line(tmp_path):
    demo = PtyProcess([str(BIN / 'p3dx_demo'), 'teleop', 'show:=false',
                       f'results_dir:={tmp_path}'])
    try:
        assert demo.read_until(lambda screen: status(screen).startswith('running'))
        # path_plotter's and the simulator's lines arrive after the screen is up.
        assert demo.read_until(lambda screen: any(
            'lockstep client(s) (/path_plotter): running' in line or
            line.startswith('running') for line in screen.lines()[5:]))
        assert demo.screen.lines()[:4] == key_map_lines(0.6, 0.2)
        demo.type_keys(b'd')
        assert demo.read_until(lambda screen: 'turn right ' in status(screen))
        # The turn ends key_timeout (0.6 s of sim time) later: the run has samples to save.
        assert demo.read_until(lambda screen: 'stopped ' in status(screen))
        assert demo.finish() == 0, '\n'.join(demo.screen.lines())
        lines = demo.screen.lines()
        recording = [line for line in lines if 'recording scenario' in line]
        assert len(recording) == 1 and recording[0].startswith('[INFO]')
        for line in lines:
            if line.startswith(('running', 'PAUSED', 'no sim')):
                assert '[INFO]' not in line and len(line) <= 79, line
        assert_teleop_lines_fit(demo.screen)
    finally:
        demo.close()


def test_p3dx_demo_teleop_saves_on_quit_and_ctrl_c_closes_the_held_window(tmp_path):
    """With the live window (offscreen): quitting saves at once; a Ctrl-C ends with 0."""
    demo = PtyProcess([str(BIN / 'p3dx_demo'), 'teleop', 'show:=true',
                       f'results_dir:={tmp_path}'])
    try:
        assert demo.read_until(lambda screen: status(screen).startswith('running'))
        demo.type_keys(b'd')
        assert demo.read_until(lambda screen: 'turn right ' in status(screen))
        assert demo.read_until(lambda screen: 'stopped ' in status(screen))
        demo.type_keys(b'\x03')  # the raw keyboard's Ctrl-C: the driver quits
        assert demo.read_until(lambda screen: any(
            'live window stays' in line for line in screen.lines()), 60.0)
        run = next((tmp_path / 'teleop').glob('2*'))
        assert {path.name for path in run.iterdir()} >= {
            'teleop_trajectory.csv', 'teleop_metrics.json', 'teleop_trajectory.png'}
        assert demo.process.poll() is None  # the window holds
        # The terminal is no longer raw, so its Ctrl-C is SIGINT to the process group (sent
        # here as the terminal would: this pty is not the process's controlling terminal).
        termios_attributes = termios.tcgetattr(demo.master)
        assert termios_attributes[3] & termios.ISIG, 'the terminal was left in raw mode'
        os.killpg(demo.process.pid, signal.SIGINT)
        demo.read_until(lambda _screen: demo.process.poll() is not None, 30.0)
        assert demo.process.wait(timeout=30) == 0, '\n'.join(demo.screen.lines())
    finally:
        demo.close()
