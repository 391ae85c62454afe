"""
Print the real-time factor the simulator reaches at real_time_factor 0 (not a timed test).

Run from the repository root:
``.venv/bin/python bench/bench_simulator.py [sim_seconds [step_size_s]]``.
Measures (1) the physics core alone, (2) the ``p3dx_sim`` node publishing ``/clock`` at
every step and ``odom``/``joint_states`` at 50 Hz, spun by the events executor (what the
``simulator`` executable uses) and by the single-threaded executor (what in-process tests
and the demo use), (3) the same node with a ``/clock`` and ``odom`` subscriber in the same
process. At the default step size unless given, wheels commanded to a constant turn.

Paired against another checkout (the first round's code, commit d832d96, say):
``.venv/bin/python bench/bench_simulator.py --pairs 3 --against /work/bench-d832d96``
runs that checkout's ``bench/bench_simulator.py`` and this one alternately (old, new, old,
new, ...), each in a process of its own with this interpreter, and prints every run, each
row's means and new/old, with the load average before each run. Interleaving shares the
machine's load between the two sides; the means are still only as steady as that load.
"""

import argparse
import os
from pathlib import Path
import re
import statistics
import subprocess
import sys
import time

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from nav_msgs.msg import Odometry  # noqa: E402
from p3dx_sim.physics.pymunk_model import DEFAULT_STEP_SIZE_S, P3dxPhysics  # noqa: E402
from p3dx_sim.ros.simulator_node import SimulatorNode  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.experimental import EventsExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402


def bench_physics(sim_seconds, step_size_s):
    """Return the real-time factor of the physics core alone."""
    physics = P3dxPhysics(step_size_s=step_size_s)
    physics.set_wheel_targets(4.0, 6.0)
    start = time.perf_counter()
    physics.advance(sim_seconds)
    return sim_seconds / (time.perf_counter() - start)


def bench_node(executor_class, sim_seconds, step_size_s, with_subscriber=False):
    """Return the real-time factor of the simulator node spun alone by ``executor_class``."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        sim = SimulatorNode(context=context, parameter_overrides=[
            Parameter('real_time_factor', value=0.0), Parameter('cmd_timeout', value=0.0),
            Parameter('step_size', value=step_size_s)])
        sim.physics.set_wheel_targets(4.0, 6.0)
        executor = executor_class(context=context)
        executor.add_node(sim)
        received = [0]
        if with_subscriber:
            listener = Node('bench_listener', context=context)
            listener.create_subscription(Clock, '/clock', lambda _m: None, 10)
            listener.create_subscription(
                Odometry, 'odom', lambda _m: received.__setitem__(0, received[0] + 1), 10)
            executor.add_node(listener)
        start_sim = sim.sim_time_s
        start = time.perf_counter()
        while sim.sim_time_s - start_sim < sim_seconds:
            executor.spin_once(timeout_sec=0.1)
        factor = (sim.sim_time_s - start_sim) / (time.perf_counter() - start)
        executor.shutdown()
        sim.destroy_node()
        return factor, received[0]
    finally:
        rclpy.shutdown(context=context)


ROW = re.compile(r'^(?P<row>[^:]+):\s+(?P<factor>[0-9.]+) x real time')


def run_once(script, sim_seconds, step):
    """Run ``script`` (a bench_simulator.py) in a process; return {row: factor}."""
    result = subprocess.run([sys.executable, str(script), f'{sim_seconds:g}', f'{step:g}'],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                            check=True)
    rows = {}
    for line in result.stdout.splitlines():
        match = ROW.match(line)
        if match:
            rows[match['row'].strip()] = float(match['factor'])
    return rows


def paired(against, pairs, sim_seconds, step):
    """Run ``against``'s benchmark and this one alternately ``pairs`` times; print a table."""
    scripts = {'old': Path(against).resolve() / 'bench' / 'bench_simulator.py',
               'new': Path(__file__).resolve()}
    if not scripts['old'].is_file():
        raise SystemExit(f'--against {against}: no bench/bench_simulator.py there')
    runs = {'old': [], 'new': []}
    print(f'paired: old = {scripts["old"].parent.parent}, new = '
          f'{scripts["new"].parent.parent}; {pairs} pair(s), {sim_seconds:g} s of sim time, '
          f'step {step * 1e3:g} ms, {os.cpu_count()} CPUs')
    for pair in range(1, pairs + 1):
        for side in ('old', 'new'):
            load = ' '.join(f'{value:.2f}' for value in os.getloadavg())
            runs[side].append(run_once(scripts[side], sim_seconds, step))
            print(f'pair {pair} {side}: load average {load}: '
                  + ', '.join(f'{factor:.0f}' for factor in runs[side][-1].values()))
    rows = [row for row in runs['new'][0] if all(row in run for run in runs['old'])]
    print(f'\n{"x real time (mean)":44s} {"old":>7s} {"new":>7s} {"new/old":>8s}  runs old | new')
    for row in rows:
        old = [run[row] for run in runs['old']]
        new = [run[row] for run in runs['new']]
        old_mean, new_mean = statistics.mean(old), statistics.mean(new)
        print(f'{row:44s} {old_mean:7.0f} {new_mean:7.0f} {new_mean / old_mean:8.2f}  '
              + ' '.join(f'{value:.0f}' for value in old) + ' | '
              + ' '.join(f'{value:.0f}' for value in new))


def main():
    """Run the benchmarks and print one line each (or the paired table, --against)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('sim_seconds', nargs='?', type=float, default=60.0,
                        help='sim time per node run [s] (default 60)')
    parser.add_argument('step_size', nargs='?', type=float, default=DEFAULT_STEP_SIZE_S,
                        help=f'physics step [s] (default {DEFAULT_STEP_SIZE_S:g})')
    parser.add_argument('--against', metavar='DIR',
                        help='a checkout to run alternately with this one (paired runs)')
    parser.add_argument('--pairs', type=int, default=3,
                        help='number of old/new pairs with --against (default 3)')
    options = parser.parse_args()
    if options.against:
        paired(options.against, options.pairs, options.sim_seconds, options.step_size)
        return
    sim_seconds, step = options.sim_seconds, options.step_size
    load = os.getloadavg()
    print(f'step size {step * 1e3:g} ms, {sim_seconds:g} s of sim time, '
          f'{os.cpu_count()} CPUs, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}')
    factor = bench_physics(sim_seconds, step)
    print(f'physics core alone:                 {factor:8.0f} x real time')
    for name, executor_class in (('events executor', EventsExecutor),
                                 ('single-threaded executor', SingleThreadedExecutor)):
        factor, _ = bench_node(executor_class, sim_seconds, step)
        print(f'node, {name + ":":29s} {factor:8.0f} x real time')
    for name, executor_class in (('events executor', EventsExecutor),
                                 ('single-threaded executor', SingleThreadedExecutor)):
        factor, count = bench_node(executor_class, sim_seconds, step, with_subscriber=True)
        print(f'node + listener, {name + ":":18s} {factor:8.0f} x real time '
              f'({count} odom received)')


if __name__ == '__main__':
    main()
