"""Helpers for tests that run nodes in-process through an rclpy executor."""

import time

from p3dx_kinematics.runs.folders import latest_run_folder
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
