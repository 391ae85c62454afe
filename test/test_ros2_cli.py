"""The README's ros2 command-line checks, run with the real ros2 against the simulator."""

import contextlib
import os
import signal
import subprocess
import threading
import time

import pytest

NAMESPACE = '/cli_check'
HANG_LIMIT_S = 120.0
"""Wall-clock limit [s] of a ros2 command: a safety net against a hang, never a measurement."""
pytestmark = pytest.mark.e2e


@contextlib.contextmanager
def running_simulator(ros2_env, *parameters):
    """
    Run ``ros2 run p3dx_kinematics simulator`` in a namespace of its own; stop it after.

    In a session of its own, so that SIGINT goes to the process group as a terminal's
    Ctrl-C does: ``ros2 run`` leaves its child to the signal. ``parameters`` are
    ``name:=value`` pairs.
    """
    arguments = [argument for parameter in parameters for argument in ('-p', parameter)]
    process = subprocess.Popen(
        ['ros2', 'run', 'p3dx_kinematics', 'simulator', '--ros-args', '-r',
         f'__ns:={NAMESPACE}', *arguments], env=ros2_env, stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        yield process
    finally:
        os.killpg(process.pid, signal.SIGINT)
    try:
        assert process.wait(timeout=HANG_LIMIT_S) == 0
        assert 'Traceback' not in process.stderr.read()
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
        process.stderr.close()


@pytest.fixture
def simulator(ros2_env):
    """Yield a real-time simulator process (``running_simulator``)."""
    with running_simulator(ros2_env) as process:
        yield process


def ros2(ros2_env, *arguments, timeout_s=30.0):
    """Run ``ros2 ARGUMENTS``; return its standard output (it must succeed)."""
    done = subprocess.run(['ros2', *arguments], env=ros2_env, capture_output=True, text=True,
                          timeout=timeout_s)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def retry(function):
    """Call ``function`` until it stops failing: until the simulator has been discovered."""
    deadline = time.monotonic() + HANG_LIMIT_S  # a safety net against a simulator never seen
    while True:
        try:
            return function()
        except AssertionError:
            if time.monotonic() > deadline:
                raise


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


def test_topic_hz_of_the_clock_is_the_step_rate(ros2_env):
    """
    One /clock message per 20 ms step: 50 Hz of sim time, whatever the machine's load.

    On sim time (``--use-sim-time``) ``ros2 topic hz`` prints its first rate after one
    second of sim time has passed between messages: that line is the event waited for.
    Each message is timed by the clock as the tool's node last heard it, the message itself
    or the one before, so the first window's mean interval is within one step of 20 ms
    over its n >= 49 intervals: 50 n / (n + 1) to 50 n / (n - 1) Hz. A window that lost
    messages on the way (best effort) would read less: the simulator runs at a quarter of
    real time, 12.5 messages a second, so that a busy machine loses none.
    """
    with running_simulator(ros2_env, 'real_time_factor:=0.25'):
        hz = subprocess.Popen(['ros2', 'topic', 'hz', '--use-sim-time', '/clock'],
                              env=dict(ros2_env, PYTHONUNBUFFERED='1'), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, start_new_session=True)
        # A safety net against a hang: the process is killed, its output ends.
        watchdog = threading.Timer(HANG_LIMIT_S, os.killpg, (hz.pid, signal.SIGKILL))
        watchdog.start()
        try:
            lines = []
            for line in hz.stdout:  # until its first rate
                lines.append(line)
                if line.strip().startswith('average rate:'):
                    break
        finally:
            watchdog.cancel()
            if hz.poll() is None:
                os.killpg(hz.pid, signal.SIGINT)
            _, errors = hz.communicate(timeout=HANG_LIMIT_S)
    assert lines and lines[-1].strip().startswith('average rate:'), ''.join(lines) + errors
    rate_hz = float(lines[-1].split(':')[1])
    assert 49.0 <= rate_hz <= 51.1, ''.join(lines)


def test_param_set_takes_a_whole_number_for_a_double_parameter(ros2_env, simulator):
    node = f'{NAMESPACE}/p3dx_sim'
    out = retry(lambda: ros2(ros2_env, 'param', 'set', node, 'cmd_timeout', '1'))
    assert 'Set parameter successful' in out
    assert 'Double value is: 1.0' in ros2(ros2_env, 'param', 'get', node, 'cmd_timeout')
