"""
The node protocol (ros.node_protocol) and the scenario nodes' one rule for p3dx_sim/stop.

``ScenarioNode.stop_simulation(then)``: ``then(True)`` once the simulator stopped;
``then(False)`` after one warning when it refused, when nobody serves the call, or when
``STOP_WAIT_S`` passes without an answer, on a clock the test drives; never twice.
"""

import signal

from p3dx_kinematics.ros.node_protocol import ProcessNode
from p3dx_kinematics.ros.process import run_node
from p3dx_kinematics.ros.scenario_node import ScenarioNode, STOP_SERVICE, STOP_WAIT_S
import pytest
from rclpy.clock import ClockType, ROSClock
from rclpy.node import Node
from rclpy.task import Future
from rclpy.time import Time
from ros_harness import make_executor, spin_until
from std_srvs.srv import Trigger


class StopService(Node):
    """A simulator's ``p3dx_sim/stop`` only, answering ``success`` (and counting calls)."""

    def __init__(self, success, **kwargs):
        """Serve the stop; ``success`` is what it answers."""
        super().__init__('fake_sim_stop', **kwargs)
        self.calls = 0
        self._success = success
        self.create_service(Trigger, STOP_SERVICE, self._on_stop)

    def _on_stop(self, _request, response):
        self.calls += 1
        response.success = self._success
        response.message = 'stopped' if self._success else 'the simulator is resetting'
        return response


class Driver(ScenarioNode):
    """The smallest scenario node: it records what ``stop_simulation`` hands to ``then``."""

    def __init__(self, **kwargs):
        """Start a scenario without lockstep."""
        super().__init__('driver', **kwargs)
        self.start_scenario('teleop', answers_samples=False)
        self.outcomes = []


def driven_clock(seconds=0.0):
    """Return a ROS clock whose time is the test's own: ``set_ros_time_override``."""
    clock = ROSClock()
    clock._set_ros_time_is_active(True)
    clock.set_ros_time_override(Time(seconds=seconds, clock_type=ClockType.ROS_TIME))
    return clock


def set_time(clock, seconds):
    clock.set_ros_time_override(Time(seconds=seconds, clock_type=ClockType.ROS_TIME))


def spin_ready_work(executor, slices=20):
    """Serve what is ready now (a spin that waits for nothing)."""
    for _ in range(slices):
        executor.spin_once(timeout_sec=0.0)


def wait_for_stop_service(driver, executor):
    assert spin_until(executor, driver._stop_client.service_is_ready, 10.0)


def test_the_simulator_stopped_then_gets_true_once(ros_context, capfd):
    fake = StopService(True, context=ros_context)
    driver = Driver(context=ros_context)
    executor = make_executor(ros_context, fake, driver)
    wait_for_stop_service(driver, executor)
    driver.stop_simulation(driver.outcomes.append)
    assert spin_until(executor, lambda: driver.outcomes, 10.0)
    spin_ready_work(executor)
    assert driver.outcomes == [True]
    assert fake.calls == 1
    assert 'simulation stopped' in capfd.readouterr().err


def test_a_refused_stop_is_a_warning_and_the_run_finishes(ros_context, capfd):
    fake = StopService(False, context=ros_context)
    driver = Driver(context=ros_context)
    executor = make_executor(ros_context, fake, driver)
    wait_for_stop_service(driver, executor)
    driver.stop_simulation(driver.outcomes.append)
    assert spin_until(executor, lambda: driver.outcomes, 10.0)
    assert driver.outcomes == [False]
    err = capfd.readouterr().err
    assert 'WARN' in err
    assert 'p3dx_sim/stop refused: the simulator is resetting; finishing anyway' in err


def test_no_simulator_is_a_warning_and_then_false_at_once(ros_context, capfd):
    driver = Driver(context=ros_context)
    driver.stop_simulation(driver.outcomes.append)
    assert driver.outcomes == [False]  # before any spinning
    assert 'p3dx_sim/stop is not available; finishing anyway' in capfd.readouterr().err


def test_a_stop_that_never_answers_ends_after_stop_wait_s_of_its_clock(ros_context, capfd):
    # The service is there (discovered), but its node is never spun: no answer comes.
    silent = StopService(True, context=ros_context)
    driver = Driver(context=ros_context)
    clock = driven_clock(100.0)
    driver.stop_wait_clock = clock
    executor = make_executor(ros_context, driver)
    wait_for_stop_service(driver, executor)
    driver.stop_simulation(driver.outcomes.append)
    driver.stop_simulation(driver.outcomes.append)  # a second call while pending: nothing
    set_time(clock, 100.0 + STOP_WAIT_S - 0.01)
    spin_ready_work(executor)
    assert driver.outcomes == []
    set_time(clock, 100.0 + STOP_WAIT_S)
    # Less than STOP_WAIT_S of wall time: the wait is on the node's clock, not the wall's.
    assert spin_until(executor, lambda: driver.outcomes, STOP_WAIT_S / 2)
    set_time(clock, 100.0 + 3 * STOP_WAIT_S)  # the timer is gone: no second outcome
    spin_ready_work(executor)
    assert driver.outcomes == [False]
    assert silent.calls == 0
    assert (f'p3dx_sim/stop did not answer within {STOP_WAIT_S:g} s; finishing anyway'
            in capfd.readouterr().err)


def test_an_answer_after_the_timeout_changes_nothing(ros_context):
    late = StopService(True, context=ros_context)
    driver = Driver(context=ros_context)
    clock = driven_clock(0.0)
    driver.stop_wait_clock = clock
    executor = make_executor(ros_context, driver)
    wait_for_stop_service(driver, executor)
    driver.stop_simulation(driver.outcomes.append)
    set_time(clock, STOP_WAIT_S)
    assert spin_until(executor, lambda: driver.outcomes, 10.0)
    executor.add_node(late)  # now the request is served and answered
    assert spin_until(executor, lambda: late.calls == 1, 10.0)
    spin_ready_work(executor)
    assert driver.outcomes == [False]


def test_finish_leaves_the_exit_code_in_the_finished_future(ros_context):
    driver = Driver(context=ros_context)
    assert not driver.finished.done() and driver.exit_code == 0
    driver.finish(1)
    driver.finish(0)  # a run ends once: a later call changes nothing
    assert driver.finished.result() == 1 and driver.exit_code == 1


def test_the_defaults_are_those_of_a_node_that_serves_until_a_signal(ros_context):
    node = ProcessNode('serving', context=ros_context)
    assert node.finished is None and node.exit_code == 0 and node.refusal is None
    assert node.final_record is None and node.run_in_main_thread is None
    node.interrupt('SIGINT')
    node.shutdown()


def test_run_node_refuses_a_node_outside_the_protocol():
    with pytest.raises(TypeError, match='run_node needs a ProcessNode .* got Node'):
        run_node(lambda _args: Node('plain'), 'plain', ['plain'])


class InterruptedRun(ScenarioNode):
    """A run that a Ctrl-C ends as soon as it is built; it notes the steps of its ending."""

    def __init__(self, steps):
        """Start a scenario, then raise SIGINT in this process."""
        super().__init__('interrupted_run')
        self.start_scenario('teleop', answers_samples=False)
        self.steps = steps
        self.final_record = RecordSpy(steps)
        signal.raise_signal(signal.SIGINT)

    def interrupt(self, signal_name):
        """Note the interruption (a real node publishes its final record here)."""
        self.steps.append(f'interrupt {signal_name}')

    def shutdown(self):
        """Note the step; a real node stops its robot here."""
        self.steps.append('shutdown')


class RecordSpy:
    """A FinalRecord whose acknowledgement is there at once, and notes that it was asked."""

    def __init__(self, steps):
        """Note into ``steps``."""
        self.steps = steps

    def acknowledgement(self, after_signal=False):
        """Note the call; return a done Future."""
        self.steps.append(f'acknowledgement after_signal={after_signal}')
        future = Future()
        future.set_result(True)
        return future


def test_a_run_a_signal_ends_waits_for_its_record_once_the_robot_is_stopped():
    steps = []
    assert run_node(lambda _args: InterruptedRun(steps), 'interrupted_run',
                    ['interrupted_run']) == 130
    assert steps == ['interrupt SIGINT', 'shutdown', 'acknowledgement after_signal=True']
