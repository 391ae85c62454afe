"""p3dx_ctl, the venv route's stand-in for ros2 service/topic/param, against real processes."""

import os
from pathlib import Path
import signal
import subprocess
import sys

from p3dx_kinematics.apps.p3dx_ctl import parse_command_line
from p3dx_kinematics.errors import InputError
import pytest
from rclpy.node import Node
from ros_harness import make_executor, spin_until

BIN = Path(sys.executable).parent
NAMESPACE = 'ctl_check'


def ctl(*arguments, timeout_s=30.0):
    """Run p3dx_ctl in the test's namespace; return (exit code, stdout, stderr)."""
    done = subprocess.run([str(BIN / 'p3dx_ctl'), *arguments, '--ros-args', '-r',
                           f'__ns:=/{NAMESPACE}'], capture_output=True, text=True,
                          timeout=timeout_s)
    return done.returncode, done.stdout.strip(), done.stderr.strip()


@pytest.fixture
def simulator():
    process = subprocess.Popen(
        [str(BIN / 'simulator'), '--ros-args', '-r', f'__ns:=/{NAMESPACE}', '-p',
         'autostart:=false', '-p', 'real_time_factor:=1.0'],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
    yield process
    os.killpg(process.pid, signal.SIGINT)
    assert process.wait(timeout=20) == 0
    process.stderr.close()


@pytest.mark.e2e
def test_state_services_and_odom_drive_the_simulator(simulator):
    assert ctl('state') == (0, 'paused', '')
    code, out, _ = ctl('start')
    assert code == 0 and out.startswith('start:')
    assert ctl('state')[1] == 'running'
    code, out, _ = ctl('odom', '--once')
    assert code == 0 and out.startswith('t ') and 'x   +0.000 m' in out and 'omega' in out
    assert ctl('pause')[0] == 0 and ctl('state')[1] == 'paused'
    assert ctl('stop')[0] == 0 and ctl('state')[1] == 'stopped'
    assert ctl('reset')[0] == 0


def test_speed_sets_the_teleop_speed_parameter(ros_context):
    teleop = Node('teleop_keyboard', namespace=NAMESPACE, context=ros_context)
    teleop.declare_parameter('speed', 0.5)
    executor = make_executor(ros_context, teleop)
    process = subprocess.Popen([str(BIN / 'p3dx_ctl'), 'speed', '0.8', '--ros-args', '-r',
                                f'__ns:=/{NAMESPACE}'], stdout=subprocess.PIPE, text=True)
    try:
        assert spin_until(executor, lambda: process.poll() is not None, 30.0)
        assert process.returncode == 0 and process.stdout.read().strip() == 'speed: 0.8 m/s'
        assert teleop.get_parameter('speed').value == 0.8
    finally:
        process.stdout.close()
        executor.shutdown()
        teleop.destroy_node()


def test_no_simulator_is_exit_1_with_one_line_naming_the_namespace():
    code, out, err = ctl('start')
    assert code == 1 and out == ''
    assert err.splitlines() == ['p3dx_ctl: no answer from the simulator within 5 s '
                                f"(namespace '/{NAMESPACE}', is it running?)"]


@pytest.mark.parametrize('argv, fragment', [
    (['bogus'], "invalid choice: 'bogus'"),
    (['speed'], 'give the new speed'),
    (['speed', 'fast'], 'speed fast'),
    (['state', '3'], 'takes no value'),
])
def test_a_wrong_command_line_is_one_error_line(argv, fragment):
    with pytest.raises(InputError, match=fragment):
        parse_command_line(['p3dx_ctl', *argv])


def test_speed_takes_number_expressions():
    assert parse_command_line(['p3dx_ctl', 'speed', '1.2/2']).value == pytest.approx(0.6)
