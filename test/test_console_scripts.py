"""
The console scripts as a user starts them, one terminal each: real processes, real signals.

Each process runs the venv's script in a session of its own and is ended by SIGINT to its
process group, as Ctrl-C in its terminal does. The test talks to them over ROS from this
process, in a namespace per test (the /clock topic is global: one simulator at a time).
The several-terminal layout of the README is in test_run_layouts.py.
"""

import contextlib
import json
import os
from pathlib import Path
import signal
import subprocess
import sys

from nav_msgs.msg import Odometry
import numpy as np
from p3dx_kinematics.ros.qos import LATCHED_QOS
from p3dx_kinematics.runs.folders import latest_run_folder
import pytest
from ros_harness import latest_run, make_executor, spin_until
from std_msgs.msg import String
from std_srvs.srv import Trigger

BIN = Path(sys.executable).parent
SHORT_PROFILE = '3\n4 2 0.5\n-1 1 0.3   # a pivot\n6 6 0.2\n'
pytestmark = pytest.mark.e2e


def start(script, namespace, *ros_arguments, positional=()):
    """Start a console script in a session of its own, in ``namespace``."""
    return subprocess.Popen(
        [str(BIN / script), *positional, '--ros-args', '-r', f'__ns:=/{namespace}',
         *ros_arguments],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)


def interrupt(process, timeout_s=20.0):
    """Send SIGINT to the process group (Ctrl-C); return (exit code, stderr)."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGINT)
    return finish(process, timeout_s)


def finish(process, timeout_s=60.0):
    """Wait for the process to end; return (exit code, stderr). Killed if it hangs."""
    try:
        code = process.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        raise
    finally:
        errors = process.stderr.read()
        process.stderr.close()
    return code, errors


@pytest.fixture
def processes():
    """Collect the processes a test starts; whatever is still running at the end is killed."""
    started = []
    yield started
    for process in started:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
        if not process.stderr.closed:
            process.stderr.close()


class Observer:
    """A node in this process that watches the simulator's state and calls its services."""

    def __init__(self, context, namespace):
        from rclpy.node import Node
        self.node = Node('observer', namespace=f'/{namespace}', context=context)
        self.states = []
        self.odom_count = 0
        self.node.create_subscription(String, 'p3dx_sim/state',
                                      lambda msg: self.states.append(msg.data), LATCHED_QOS)
        self.node.create_subscription(Odometry, 'odom', self._on_odom, 50)
        self.executor = make_executor(context, self.node)

    def _on_odom(self, _msg):
        self.odom_count += 1

    def wait_for_node(self, name, timeout_s=30.0):
        """Spin until node ``name`` of this namespace is in the ROS graph (it is up)."""
        return spin_until(self.executor, lambda: (name, self.node.get_namespace()) in
                          self.node.get_node_names_and_namespaces(), timeout_s)

    def wait_for_state(self, state, timeout_s=30.0):
        """Spin until the simulator's latched state is ``state``."""
        return spin_until(self.executor, lambda: self.states[-1:] == [state], timeout_s)

    def call(self, service):
        """Call ``p3dx_sim/<service>`` and return the response."""
        client = self.node.create_client(Trigger, f'p3dx_sim/{service}')
        assert client.wait_for_service(timeout_sec=10.0), service
        future = client.call_async(Trigger.Request())
        assert spin_until(self.executor, future.done, 10.0), service
        return future.result()


def test_the_simulator_runs_stops_on_its_service_restarts_and_ends_on_sigint(
        ros_context, processes):
    namespace = 'script_simulator'
    observer = Observer(ros_context, namespace)
    processes.append(start('simulator', namespace, '-p', 'real_time_factor:=0'))
    assert observer.wait_for_state('running')
    stopped = observer.call('stop')
    assert stopped.success
    assert observer.wait_for_state('stopped')
    started = observer.call('start')  # after stop: a new run from initial_pose
    assert started.success
    assert observer.wait_for_state('running')
    code, errors = interrupt(processes[0])
    assert code == 0, errors
    assert 'Traceback' not in errors


def test_path_plotter_alone_waits_and_ends_on_sigint_without_writing(
        ros_context, tmp_path, processes):
    namespace = 'script_plotter_alone'
    results = tmp_path / 'results'
    observer = Observer(ros_context, namespace)
    processes.append(start('path_plotter', namespace, '-p', 'show:=false',
                           '-p', f'results_dir:={results}'))
    assert observer.wait_for_node('path_plotter')
    # The simulator never comes: nothing to record, so nothing is written.
    code, errors = interrupt(processes[0])
    assert code == 0, errors
    assert 'Traceback' not in errors
    assert not results.exists() or not any(results.iterdir())


def test_path_plotter_saves_the_run_when_the_simulator_is_stopped(
        ros_context, tmp_path, processes):
    namespace = 'script_plotter'
    results = tmp_path / 'results'
    observer = Observer(ros_context, namespace)
    processes.append(start('simulator', namespace, '-p', 'real_time_factor:=0',
                           '-p', 'wait_for_clients:=1'))
    processes.append(start('path_plotter', namespace, '-p', 'show:=false',
                           '-p', f'results_dir:={results}'))
    assert observer.wait_for_state('running')
    assert spin_until(observer.executor, lambda: observer.odom_count >= 20, 30.0)
    assert observer.call('stop').success
    # path_plotter saves when the simulator reports stopped (teleop: after waiting for a
    # final scenario_info that no teleop node sends, at most 5 s).
    saved = spin_until(observer.executor, lambda: latest_run_folder(results, 'teleop')
                       and (latest_run_folder(results, 'teleop')
                            / 'teleop_metrics.json').exists(), 30.0)
    ended = [interrupt(process) for process in processes]
    assert saved, f'nothing saved: {ended}'
    for code, errors in ended:
        assert code == 0, errors
        assert 'Traceback' not in errors
    run = latest_run(results, 'teleop')
    assert {path.name for path in run.iterdir()} == {
        'teleop_trajectory.png', 'teleop_trajectory.csv', 'teleop_metrics.json', 'bag'}
    metrics = json.loads((run / 'teleop_metrics.json').read_text())
    samples = np.genfromtxt(run / 'teleop_trajectory.csv', delimiter=',', skip_header=1)
    # Lockstep from time 0, 50 Hz odom, up to the stop.
    assert samples[0, 0] == 0.0 and len(samples) == metrics['samples'] >= 2
    np.testing.assert_allclose(np.diff(samples[:, 0]), 0.02, atol=1e-9)
    assert metrics['sim_end_time_s'] == pytest.approx(samples[-1, 0], abs=1e-9)


def test_profile_follower_with_a_positional_file_ends_by_itself_and_stops_the_simulator(
        ros_context, tmp_path, processes):
    namespace = 'script_follower'
    profile = tmp_path / 'short.txt'
    profile.write_text(SHORT_PROFILE)
    observer = Observer(ros_context, namespace)
    processes.append(start('simulator', namespace, '-p', 'real_time_factor:=0',
                           '-p', 'wait_for_clients:=1'))
    follower = start('profile_follower', namespace, positional=[str(profile)])
    processes.append(follower)
    code, errors = finish(follower)
    assert code == 0, errors
    assert 'Traceback' not in errors
    assert observer.wait_for_state('stopped')  # the follower stopped the simulation
    # Its log: each segment on its nominal switch time from t0 = 0 (lockstep), the end.
    for line in ('segment 1/3 (line 2): right 4 rad/s, left 2 rad/s -> v 0.2925 m/s, '
                 'omega 0.5909 rad/s for 0.5 s, at t=0.000 s (nominal 0.000 s)',
                 'segment 2/3 (line 3): right -1 rad/s, left 1 rad/s -> v 0.0000 m/s, '
                 'omega -0.5909 rad/s for 0.3 s, at t=0.500 s (nominal 0.500 s)',
                 'segment 3/3 (line 4): right 6 rad/s, left 6 rad/s -> v 0.5850 m/s, '
                 'omega 0.0000 rad/s for 0.2 s, at t=0.800 s (nominal 0.800 s)',
                 'profile over at t=1.000 s (nominal 1.000 s)'):
        assert line in errors, errors
    code, errors = interrupt(processes[0])
    assert code == 0, errors


@pytest.mark.parametrize('script, arguments', [
    ('profile_follower', ['no_such_profile.txt']),
    ('p3dx_demo', ['profile', 'profile:=no_such_profile.txt', 'show:=false']),
])
def test_a_missing_profile_is_one_error_line_and_exit_2(script, arguments, tmp_path):
    done = subprocess.run([str(BIN / script), *arguments], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path)
    assert done.returncode == 2
    errors = [line for line in done.stderr.splitlines() if not line.startswith('[INFO]')]
    assert len(errors) == 1 and 'error: profile file' in errors[0], done.stderr
    assert 'no_such_profile.txt' in errors[0]
    assert 'taller2_profile.txt' in errors[0]  # the profiles that do exist
    assert not any(tmp_path.iterdir())
