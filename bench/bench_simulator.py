"""
Print the real-time factor the simulator reaches at real_time_factor 0 (not a timed test).

Run from the repository root:
``.venv/bin/python bench/bench_simulator.py [sim_seconds [step_size_s]]``.
Measures (1) the physics core alone, (2) the ``p3dx_sim`` node publishing ``/clock`` at
every step and ``odom``/``joint_states`` at 50 Hz, spun by the events executor (what the
``simulator`` executable uses) and by the single-threaded executor (what in-process tests
and the demo use), (3) the same node with a ``/clock`` and ``odom`` subscriber in the same
process. At the default step size unless given, wheels commanded to a constant turn.
"""

import os
from pathlib import Path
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


def main():
    """Run the benchmarks and print one line each."""
    sim_seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 60.0
    step = float(sys.argv[2]) if len(sys.argv) > 2 else DEFAULT_STEP_SIZE_S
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
