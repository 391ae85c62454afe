"""
Two hosts over DDS: the simulator on one, go_to_pose and path_plotter on the other.

The two hosts are two network namespaces of this machine joined by a veth pair, the way
two computers share an Ethernet link: host A is 10.200.0.1/24, host B 10.200.0.2/24,
addresses that exist only inside those namespaces. Each namespace is held open by a
``sleep`` started with ``unshare -n`` and entered with ``nsenter -n``; nothing is named or
mounted (no ``ip netns``), so killing the two holders removes the namespaces and the veth
pair with them, whatever happened in the test. DDS is told what it would be told on a
real network: ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` (multicast discovery on the link),
and only the UDPv4 transport (``FASTDDS_BUILTIN_TRANSPORTS=UDPv4``: Fast DDS would otherwise
pass the data through shared memory, which two processes on one machine share whatever
their network namespaces). The run must reach its goal, give the samples of the
one-process ``p3dx_demo`` run, and have crossed the link (its byte counters).

Needs root, util-linux ``unshare``/``nsenter`` and iproute2 ``ip``; skips otherwise.
"""

import json
import math
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
from p3dx_kinematics.runs.folders import latest_run_folder
import pytest
from ros_harness import latest_run

BIN = Path(sys.executable).parent
HOSTS = {'A': ('p3dx_a', '10.200.0.1/24'), 'B': ('p3dx_b', '10.200.0.2/24')}
GOAL = ('1.0', '0.5', '0.0')
pytestmark = pytest.mark.e2e


def why_no_namespaces():
    """Return why this machine cannot make the test's network namespaces, or None."""
    if os.geteuid() != 0:
        return 'making network namespaces needs root'
    missing = [tool for tool in ('unshare', 'nsenter', 'ip') if shutil.which(tool) is None]
    if missing:
        return f'{", ".join(missing)} not found (util-linux, iproute2)'
    if subprocess.run(['unshare', '-n', 'true'], capture_output=True).returncode != 0:
        return 'unshare -n fails here (no CAP_SYS_ADMIN, or namespaces disabled)'
    return None


def in_host(pid, *command, **options):
    """Run ``command`` in the network namespace of process ``pid``; it must succeed."""
    return subprocess.run(['nsenter', '-t', str(pid), '-n', '--', *command], check=True,
                          capture_output=True, text=True, timeout=30, **options)


@pytest.fixture
def two_hosts():
    """Yield {'A': pid, 'B': pid}: two network namespaces joined by a veth pair."""
    reason = why_no_namespaces()
    if reason is not None:
        pytest.skip(f'two-host test: {reason}')
    own = os.readlink('/proc/self/ns/net')
    holders = {name: subprocess.Popen(['unshare', '-n', 'sleep', 'infinity'])
               for name in HOSTS}
    try:
        deadline = time.monotonic() + 10.0
        while any(os.readlink(f'/proc/{p.pid}/ns/net') == own for p in holders.values()):
            assert time.monotonic() < deadline, 'unshare -n did not make a namespace'
            time.sleep(0.01)
        pids = {name: process.pid for name, process in holders.items()}
        # Made inside host A with its peer end put straight into host B: the namespace
        # this test runs in never holds either end.
        in_host(pids['A'], 'ip', 'link', 'add', HOSTS['A'][0], 'type', 'veth',
                'peer', 'name', HOSTS['B'][0], 'netns', str(pids['B']))
        for name, (device, address) in HOSTS.items():
            for command in (('ip', 'link', 'set', 'lo', 'up'),
                            ('ip', 'address', 'add', address, 'dev', device),
                            ('ip', 'link', 'set', device, 'multicast', 'on', 'up'),
                            # No default route on these hosts: DDS discovery multicast
                            # (239.255.0.1) needs a route of its own.
                            ('ip', 'route', 'add', '224.0.0.0/4', 'dev', device)):
                in_host(pids[name], *command)
        yield pids
    finally:
        for process in holders.values():
            process.kill()
            process.wait()


def host_environment():
    """Return the environment of a process on one of the hosts: DDS over the link."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
               FASTDDS_BUILTIN_TRANSPORTS='UDPv4')
    env.pop('ROS_STATIC_PEERS', None)
    return env


def start_on(pid, script, *arguments):
    """Start a console script on the host of ``pid``, in a session of its own."""
    return subprocess.Popen(
        ['nsenter', '-t', str(pid), '-n', '--', str(BIN / script), *arguments],
        env=host_environment(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        start_new_session=True)


def end(process, timeout_s=20.0, interrupt=True):
    """SIGINT the process group unless it has ended; return (exit code, stderr)."""
    if interrupt and process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
    try:
        code = process.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        code = process.wait()
    errors = process.stderr.read()
    process.stderr.close()
    return code, errors


def link_bytes(pid, device):
    """Return the bytes sent and received on ``device`` of the host of ``pid``."""
    shown = json.loads(in_host(pid, 'ip', '-j', '-s', 'link', 'show', 'dev', device).stdout)
    stats = shown[0]['stats64']
    return stats['tx']['bytes'], stats['rx']['bytes']


def test_simulator_on_one_host_and_go_to_pose_with_path_plotter_on_another(
        two_hosts, tmp_path):
    reference = subprocess.run(
        [str(BIN / 'p3dx_demo'), 'go_to_pose', *[f'{k}:={v}' for k, v in zip('xy', GOAL)],
         f'theta:={GOAL[2]}', 'real_time_factor:=0', 'show:=false',
         f'results_dir:={tmp_path / "one_host"}', '--ros-args', '-r', '__ns:=/one_host'],
        capture_output=True, text=True, timeout=120)
    assert reference.returncode == 0, reference.stderr
    results = tmp_path / 'two_hosts'
    ros_args = ['--ros-args', '-r', '__ns:=/two_hosts']
    simulator = start_on(two_hosts['A'], 'simulator', *ros_args, '-p', 'wait_for_clients:=2',
                         '-p', 'real_time_factor:=0',
                         '-p', f'initial_pose:=[0.0, 0.0, {-math.pi!r}]')
    plotter = start_on(two_hosts['B'], 'path_plotter', *ros_args, '-p', 'scenario:=go_to_pose',
                       '-p', f'results_dir:={results}', '-p', 'show:=false')
    go_to_pose = start_on(two_hosts['B'], 'go_to_pose', *GOAL, *ros_args)
    code, errors = end(go_to_pose, timeout_s=120.0, interrupt=False)

    def saved():
        folder = latest_run_folder(results, 'go_to_pose')
        return folder is not None and (folder / 'go_to_pose_metrics.json').exists()

    deadline = time.monotonic() + 30.0  # a safety net: path_plotter saves on `stopped`
    while code == 0 and not saved() and time.monotonic() < deadline:
        time.sleep(0.1)
    sent, received = link_bytes(two_hosts['B'], HOSTS['B'][0])
    background = [end(simulator), end(plotter)]
    assert code == 0, errors
    assert saved(), background
    for background_code, background_errors in background:
        assert background_code == 0, background_errors
        assert 'Traceback' not in background_errors
    run = latest_run(results, 'go_to_pose')
    metrics = json.loads((run / 'go_to_pose_metrics.json').read_text())
    assert metrics['goal_reached'] is True and metrics['sim_start_time_s'] == 0.0
    one_host = np.genfromtxt(latest_run(tmp_path / 'one_host', 'go_to_pose')
                             / 'go_to_pose_trajectory.csv', delimiter=',', skip_header=1)
    over_the_link = np.genfromtxt(run / 'go_to_pose_trajectory.csv', delimiter=',',
                                  skip_header=1)
    assert over_the_link.shape == one_host.shape
    np.testing.assert_allclose(over_the_link, one_host, rtol=0.0, atol=1e-9)
    # Every odom sample and every command crossed the link (a few hundred bytes each).
    assert min(sent, received) > 100 * len(one_host), (sent, received)
