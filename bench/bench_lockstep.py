"""
What lockstep costs: the simulator's real-time factor with 0 to 3 lockstep clients.

Each client is a minimal recorder: it answers every odom sample with a receipt. The
simulator runs at real_time_factor 0 (as fast as it can) for SIM_SECONDS of sim time after
its clients joined (wait_for_clients), first with the clients in its own process and
executor, then with each client in a process of its own. The free-running figure is the
one with 0 clients. Then the Table 1 profile end to end: p3dx_demo (one process) and, where
the real ros2 command line is installed, ros2 launch (with process start).

    .venv/bin/python bench/bench_lockstep.py
"""

import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile
import time

from nav_msgs.msg import Odometry
from p3dx_kinematics.ros.lockstep import LockstepClient
from p3dx_kinematics.ros.process import make_executor
from p3dx_sim.ros.simulator_node import SimulatorNode
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

SIM_SECONDS = 60.0
BIN = Path(sys.executable).parent
CLIENT_SCRIPT = """
import sys, rclpy
sys.path.insert(0, {bench!r})
from bench_lockstep import ReceiptClient
from p3dx_kinematics.ros.process import make_executor
rclpy.init()
node = ReceiptClient(sys.argv[1])
executor = make_executor()
executor.add_node(node)
try:
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.1)
except Exception:  # terminated by the benchmark
    pass
"""


class ReceiptClient(Node):
    """A lockstep client that answers every odom sample with a receipt."""

    def __init__(self, name, **kwargs):
        """Subscribe to odom and join."""
        super().__init__(name, **kwargs)
        self.lockstep = LockstepClient(self)
        self.create_subscription(Odometry, 'odom', self._on_odom, 100)

    def _on_odom(self, msg):
        self.lockstep.answer(msg.header.stamp)


def simulator(context, clients):
    return SimulatorNode(context=context, parameter_overrides=[
        Parameter('real_time_factor', value=0.0), Parameter('cmd_timeout', value=0.0),
        Parameter('wait_for_clients', value=clients)])


def measure(executor, sim):
    """Return the real-time factor over SIM_SECONDS, counted from the first step."""
    while sim.state != 'running':
        executor.spin_once(timeout_sec=0.1)
    start_wall, start_sim = time.monotonic(), sim.sim_time_s
    while sim.sim_time_s - start_sim < SIM_SECONDS:
        executor.spin_once(timeout_sec=0.1)
    return (sim.sim_time_s - start_sim) / (time.monotonic() - start_wall)


def in_one_process(clients):
    context = rclpy.Context()
    rclpy.init(context=context)
    nodes = [ReceiptClient(f'client{k}', context=context) for k in range(clients)]
    sim = simulator(context, clients)
    executor = make_executor(context=context)
    for node in nodes + [sim]:
        executor.add_node(node)
    try:
        return measure(executor, sim)
    finally:
        for node in nodes + [sim]:
            node.destroy_node()
        rclpy.shutdown(context=context)


def across_processes(clients):
    script = CLIENT_SCRIPT.format(bench=str(Path(__file__).resolve().parent))
    processes = [subprocess.Popen([sys.executable, '-c', script, f'remote{k}'])
                 for k in range(clients)]
    context = rclpy.Context()
    rclpy.init(context=context)
    sim = simulator(context, clients)
    executor = make_executor(context=context)
    executor.add_node(sim)
    try:
        return measure(executor, sim)
    finally:
        sim.destroy_node()
        rclpy.shutdown(context=context)
        for process in processes:
            process.terminate()
            process.wait()


def wall_time(command, env=None):
    start = time.monotonic()
    done = subprocess.run(command, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    return time.monotonic() - start


def end_to_end():
    results = tempfile.mkdtemp(prefix='bench_lockstep_')
    try:
        demo_s = wall_time([str(BIN / 'p3dx_demo'), 'profile', 'real_time_factor:=0',
                            'show:=false', f'results_dir:={results}/demo'])
        print(f'Table 1 profile (39 s of sim time), p3dx_demo, real_time_factor 0: '
              f'{demo_s:.2f} s wall')
        if shutil.which('ros2', path=str(BIN)) is None or not os.environ.get(
                'P3DX_BENCH_LAUNCH_ENV'):
            print('ros2 launch: skipped (run from a shell where the colcon-built workspace is '
                  'sourced, with P3DX_BENCH_LAUNCH_ENV=1)')
            return
        launch_s = wall_time(['ros2', 'launch', 'p3dx_kinematics', 'profile.launch.py',
                              'real_time_factor:=0', 'show:=false',
                              f'results_dir:={results}/launch'])
        print(f'Table 1 profile, ros2 launch (3 processes, with their start), real_time_factor '
              f'0: {launch_s:.2f} s wall')
    finally:
        shutil.rmtree(results, ignore_errors=True)


def main():
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    print(f'simulator real-time factor at real_time_factor 0, {SIM_SECONDS:g} s of sim time, '
          'step 20 ms, odom at 50 Hz:')
    free = None
    for clients in range(4):
        local = in_one_process(clients)
        free = local if clients == 0 else free
        line = f'  {clients} lockstep client(s): one process {local:7.1f}x'
        if clients:
            remote = across_processes(clients)
            line += f' ({local / free:.0%} of free)   separate processes {remote:7.1f}x ' \
                    f'({remote / free:.0%} of free)'
        else:
            line += ' (free-running)'
        print(line, flush=True)
    end_to_end()


if __name__ == '__main__':
    main()
