"""Helpers for tests that run nodes in-process through an rclpy executor."""

import itertools
import time

from p3dx_kinematics.runs.folders import latest_run_folder
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter


def sim_time_override():
    """Return the parameter override that puts a node on simulation time."""
    return Parameter('use_sim_time', Parameter.Type.BOOL, True)


def make_executor(context, *nodes):
    """Return a SingleThreadedExecutor on ``context`` with ``nodes`` added."""
    executor = SingleThreadedExecutor(context=context)
    for node in nodes:
        executor.add_node(node)
    return executor


def end_process(process):
    """Kill ``process`` if a failed test left it running, and close its stderr pipe."""
    if process.poll() is None:
        process.kill()
        process.wait()
    process.stderr.close()


def spin_until(executor, predicate, timeout_s=10.0):
    """
    Spin ``executor`` until ``predicate()`` is true; return whether it became true.

    ``timeout_s`` is wall-clock time, a safety net against a hung test, not a measurement.
    """
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.01)
    return True


def latest_run(results_dir, scenario):
    """Return the newest run folder of ``scenario`` under ``results_dir`` (asserts one)."""
    folder = latest_run_folder(results_dir, scenario)
    assert folder is not None, f'no {scenario} run folder in {results_dir}'
    return folder


class Listener:
    """
    A node of the test process that keeps what the processes under test publish on a topic.

    For tests of real processes: the state they are in is read from the ROS graph, as
    another node on the domain sees it (the simulator's /clock, a lockstep membership).
    """

    def __init__(self, context, msg_type, topic, qos):
        """Subscribe to ``topic`` on ``context`` (the test's ros_context)."""
        self.messages = []
        self.node = rclpy.create_node(f'test_listener_{next(_LISTENER_NUMBERS)}',
                                      context=context)
        self.node.create_subscription(msg_type, topic, self.messages.append, qos)
        self.executor = make_executor(context, self.node)

    def wait_for(self, predicate, timeout_s=60.0):
        """Spin until ``predicate(messages)``; return whether it came true (a safety net)."""
        return spin_until(self.executor, lambda: predicate(self.messages), timeout_s)


_LISTENER_NUMBERS = itertools.count()


def sim_time_s(clock_message):
    """Return the time [s] of a rosgraph_msgs/Clock message."""
    return clock_message.clock.sec + clock_message.clock.nanosec * 1e-9


def clock_listener(context):
    """Return a Listener of the simulator's /clock (best effort: any publisher matches)."""
    from rclpy.qos import qos_profile_sensor_data
    from rosgraph_msgs.msg import Clock
    return Listener(context, Clock, '/clock', qos_profile_sensor_data)
