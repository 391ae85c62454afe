"""The README's ros2 command-line checks, run with the real ros2 against the simulator."""

import os
import signal
import subprocess
import time

import pytest

NAMESPACE = '/cli_check'
pytestmark = pytest.mark.e2e


@pytest.fixture
def simulator(ros2_env):
    """
    Yield a real-time simulator process in a namespace of its own; stop it after.

    In a session of its own, so that SIGINT goes to the process group as a terminal's
    Ctrl-C does: ``ros2 run`` leaves its child to the signal.
    """
    process = subprocess.Popen(
        ['ros2', 'run', 'p3dx_kinematics', 'simulator', '--ros-args', '-r',
         f'__ns:={NAMESPACE}'], env=ros2_env, stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    yield process
    os.killpg(process.pid, signal.SIGINT)
    try:
        assert process.wait(timeout=10) == 0
        assert 'Traceback' not in process.stderr.read()
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
        process.stderr.close()


def ros2(ros2_env, *arguments, timeout_s=30.0):
    """Run ``ros2 ARGUMENTS``; return its standard output (it must succeed)."""
    done = subprocess.run(['ros2', *arguments], env=ros2_env, capture_output=True, text=True,
                          timeout=timeout_s)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def retry(function, attempts=10):
    """Call ``function`` until it stops failing (discovery takes a moment)."""
    for attempt in range(attempts):
        try:
            return function()
        except AssertionError:
            if attempt == attempts - 1:
                raise
            time.sleep(0.5)


def test_topic_echo_shows_the_robot_in_the_odom_frame(ros2_env, simulator):
    out = retry(lambda: ros2(ros2_env, 'topic', 'echo', '--once', f'{NAMESPACE}/odom'))
    assert 'frame_id: odom' in out and 'child_frame_id: base_link' in out


def test_service_call_pauses_and_the_state_topic_says_so(ros2_env, simulator):
    out = retry(lambda: ros2(ros2_env, 'service', 'call', f'{NAMESPACE}/p3dx_sim/pause',
                             'std_srvs/srv/Trigger'))
    assert 'success=True' in out
    state = ros2(ros2_env, 'topic', 'echo', '--once', '--qos-durability', 'transient_local',
                 '--qos-reliability', 'reliable', f'{NAMESPACE}/p3dx_sim/state',
                 'std_msgs/msg/String')
    assert 'data: paused' in state


def test_param_set_changes_a_live_parameter_and_param_get_shows_it(ros2_env, simulator):
    node = f'{NAMESPACE}/p3dx_sim'
    out = retry(lambda: ros2(ros2_env, 'param', 'set', node, 'real_time_factor', '2.0'))
    assert 'Set parameter successful' in out
    assert '2.0' in ros2(ros2_env, 'param', 'get', node, 'real_time_factor')


def test_topic_hz_of_the_clock_is_the_step_rate(ros2_env, simulator):
    # 20 ms steps at real time: 50 Hz of wall time.
    done = subprocess.run(['timeout', '-s', 'INT', '6', 'ros2', 'topic', 'hz', '/clock'],
                          env=ros2_env, capture_output=True, text=True, timeout=30)
    rates = [float(line.split(':')[1]) for line in done.stdout.splitlines()
             if line.strip().startswith('average rate:')]
    assert rates and 40.0 < rates[-1] < 60.0, done.stdout + done.stderr


def test_param_set_takes_a_whole_number_for_a_double_parameter(ros2_env, simulator):
    node = f'{NAMESPACE}/p3dx_sim'
    out = retry(lambda: ros2(ros2_env, 'param', 'set', node, 'cmd_timeout', '1'))
    assert 'Set parameter successful' in out
    assert 'Double value is: 1.0' in ros2(ros2_env, 'param', 'get', node, 'cmd_timeout')
