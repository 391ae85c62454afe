"""Specification of the p3dx_sim node, run in-process through an rclpy executor."""

import json
import math
import os
from pathlib import Path
import subprocess
import sys

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.command_history import CommandHistory
from p3dx_kinematics.kinematics.wheel_model import WheelSpeeds
from p3dx_kinematics.ros.messages import pose_from_odometry, stamp_to_seconds
from p3dx_kinematics.ros.parameters import warn_undeclared_parameters
from p3dx_kinematics.ros.qos import LATCHED_QOS
from p3dx_sim.ros import simulator_node
from p3dx_sim.ros.simulator_node import SimulatorNode
import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_harness import make_executor, sim_time_override, spin_until
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float32, Float32MultiArray, Float64MultiArray, String
from std_srvs.srv import Trigger

REPO_ROOT = Path(__file__).resolve().parent.parent


class Probe(Node):
    """A test node that records the simulator's topics and calls its services."""

    def __init__(self, context, vrep=False):
        """Subscribe to everything the simulator publishes."""
        super().__init__('probe', context=context)
        self.odoms, self.clocks, self.states = [], [], []
        self.vrep_poses, self.vrep_times = [], []
        self.create_subscription(Odometry, 'odom', self.odoms.append, 100)
        self.create_subscription(Clock, '/clock', self.clocks.append, 1000)
        self.create_subscription(String, 'p3dx_sim/state',
                                 lambda msg: self.states.append(msg.data), LATCHED_QOS)
        self.cmd_vel = self.create_publisher(Twist, 'cmd_vel', 10)
        self.wheel_cmd = self.create_publisher(Float64MultiArray, 'wheel_cmd', 10)
        if vrep:
            self.create_subscription(Twist, '/pioneerPosition', self.vrep_poses.append, 100)
            self.create_subscription(Float32, '/simulationTime', self.vrep_times.append, 100)
            self.motors_vel = self.create_publisher(Float32MultiArray, '/motorsVel', 10)
        self.clients_by_name = {name: self.create_client(Trigger, f'p3dx_sim/{name}')
                                for name in ('start', 'pause', 'stop', 'reset')}

    def publish_twist(self, linear, angular=0.0):
        """Publish a cmd_vel."""
        msg = Twist()
        msg.linear.x, msg.angular.z = float(linear), float(angular)
        self.cmd_vel.publish(msg)

    def publish_wheels(self, values):
        """Publish a wheel_cmd [left, right]."""
        self.wheel_cmd.publish(Float64MultiArray(data=[float(v) for v in values]))


@pytest.fixture
def make_sim(ros_context):
    """Return a factory of (simulator, probe, executor) on the test's context."""
    created = []

    def factory(vrep=False, **parameters):
        values = {'real_time_factor': 0.0, 'autostart': False, 'vrep_compat': vrep}
        values.update(parameters)
        sim = SimulatorNode(context=ros_context, parameter_overrides=[
            Parameter(name, value=value) for name, value in values.items()])
        probe = Probe(ros_context, vrep=vrep)
        executor = make_executor(ros_context, sim, probe)
        created.append((executor, sim, probe))
        assert spin_until(executor, lambda: probe.cmd_vel.get_subscription_count() > 0
                          and probe.wheel_cmd.get_subscription_count() > 0
                          and sim._samples.odom_pub.get_subscription_count() > 0
                          and sim._samples.clock_pub.get_subscription_count() > 0
                          and all(c.service_is_ready() for c in probe.clients_by_name.values()),
                          timeout_s=5.0)
        return sim, probe, executor

    yield factory
    for executor, sim, probe in created:
        executor.shutdown()
        sim.destroy_node()
        probe.destroy_node()


def call(executor, probe, name):
    """Call p3dx_sim/<name> and return its response."""
    future = probe.clients_by_name[name].call_async(Trigger.Request())
    assert spin_until(executor, future.done, timeout_s=5.0)
    return future.result()


def run_until(executor, sim, sim_time_s, timeout_s=10.0):
    """Spin until the simulation time reaches ``sim_time_s``."""
    assert spin_until(executor, lambda: sim.sim_time_s >= sim_time_s - 1e-9, timeout_s)


def served_while_paused(executor, probe, round_trips=5):
    """
    Let the simulator serve ``round_trips`` service calls, one after another.

    At real_time_factor 0 a running simulator steps on a zero-period timer, which the
    executor serves between any two other callbacks: after these round trips it would
    have stepped if it could.
    """
    for _ in range(round_trips):
        call(executor, probe, 'pause')


class FakeWallClock:
    """The simulator's ``time`` module with a monotonic clock that the test moves."""

    now = 1000.0

    @classmethod
    def monotonic(cls):
        return cls.now


def step_timer_ticks(monkeypatch, sim):
    """Count the simulator's step-timer ticks; return the list that grows with each one."""
    ticks = []
    advance = sim._advance_chunk

    def counted():
        ticks.append(sim.physics.step_count)
        advance()

    monkeypatch.setattr(sim, '_advance_chunk', counted)
    return ticks


def paces_to(executor, sim, ticks, wall_s, steps):
    """
    Move the fake wall clock by ``wall_s``; return whether the sim then steps ``steps``.

    It must reach them (the ticks catch up with the wall clock, at most 50 steps each),
    and stay there over ten more ticks, as long as the wall clock stands still.
    """
    target = sim.physics.step_count + steps
    FakeWallClock.now += wall_s
    if not spin_until(executor, lambda: sim.physics.step_count >= target):
        return False
    more = len(ticks) + 10
    assert spin_until(executor, lambda: len(ticks) >= more)
    return sim.physics.step_count == target


def test_clock_advances_by_the_step_size(make_sim):
    sim, probe, executor = make_sim(step_size=0.005)
    call(executor, probe, 'start')
    assert spin_until(executor, lambda: len(probe.clocks) >= 60, timeout_s=5.0)
    stamps = [msg.clock.sec * 1_000_000_000 + msg.clock.nanosec for msg in probe.clocks]
    assert stamps[0] % 5_000_000 == 0
    assert set(np.diff(stamps)) == {5_000_000}


def test_a_node_on_sim_time_follows_the_clock(make_sim, ros_context):
    sim, probe, executor = make_sim()
    follower = Node('follower', context=ros_context, parameter_overrides=[sim_time_override()])
    executor.add_node(follower)
    try:
        call(executor, probe, 'start')
        run_until(executor, sim, 1.0)
        assert spin_until(executor, lambda: follower.get_clock().now().nanoseconds
                          >= 1_000_000_000, 5.0)
        assert follower.get_clock().now().nanoseconds % 20_000_000 == 0
    finally:
        executor.remove_node(follower)
        follower.destroy_node()


def test_odom_is_published_at_publish_rate_in_sim_time(make_sim):
    sim, probe, executor = make_sim(publish_rate=25.0, step_size=0.01)
    call(executor, probe, 'start')
    run_until(executor, sim, 1.0)
    assert spin_until(executor, lambda: stamp_to_seconds(
        probe.odoms[-1].header.stamp) >= 1.0 - 1e-9, timeout_s=2.0)
    times = [stamp_to_seconds(msg.header.stamp) for msg in probe.odoms]
    assert np.allclose(np.diff(times), 0.04, atol=1e-9)
    assert probe.odoms[-1].header.frame_id == 'odom'
    assert probe.odoms[-1].child_frame_id == 'base_link'


def test_driving_straight_at_v_for_t_moves_about_v_t(make_sim):
    sim, probe, executor = make_sim()
    probe.create_subscription(Odometry, 'odom', lambda _msg: probe.publish_twist(0.4), 10)
    call(executor, probe, 'start')
    run_until(executor, sim, 5.0)
    x, y, theta = sim.physics.pose
    # v T minus the spin-up at the tyres' friction limit (motor_model vrep: about
    # mu g (1 - caster share) = 6.3 m/s^2, so v^2 / 2a = 0.013 m) and one to three odom
    # periods of command latency (0.008 m each: the probe is no lockstep client).
    spin_up_m = 0.4 ** 2 / (2 * 0.8 * 9.81 * 0.8)
    assert 0.4 * 5.0 - spin_up_m - 3 * 0.008 - 1e-3 < x < 0.4 * 5.0 - spin_up_m - 0.008
    assert abs(y) < 1e-9 and abs(theta) < 1e-9
    assert probe.odoms[-1].twist.twist.linear.x == pytest.approx(0.4, rel=1e-3)


def test_turning_in_place_with_wheel_cmd_keeps_the_position(make_sim):
    sim, probe, executor = make_sim(initial_pose=[1.0, -1.0, 0.0])
    probe.create_subscription(Odometry, 'odom', lambda _msg: probe.publish_wheels([-4, 4]), 10)
    call(executor, probe, 'start')
    run_until(executor, sim, 4.0)
    x, y, _ = sim.physics.pose
    assert math.hypot(x - 1.0, y + 1.0) < 1e-3
    assert sim.physics.body_twist[1] == pytest.approx(8 * 0.0975 / 0.33, rel=1e-3)


def test_wheel_speed_saturates_at_max_wheel_speed(make_sim):
    sim, probe, executor = make_sim(max_wheel_speed=8.0)
    probe.create_subscription(Odometry, 'odom', lambda _msg: probe.publish_twist(5.0), 10)
    call(executor, probe, 'start')
    run_until(executor, sim, 2.0)
    assert sim.physics.wheel_targets == (8.0, 8.0)
    assert spin_until(executor, lambda: stamp_to_seconds(
        probe.odoms[-1].header.stamp) >= 2.0 - 1e-9, timeout_s=2.0)
    assert probe.odoms[-1].twist.twist.linear.x == pytest.approx(8.0 * 0.0975, rel=1e-3)


def test_cmd_timeout_stops_the_robot(make_sim):
    sim, probe, executor = make_sim(cmd_timeout=0.5)
    probe.publish_twist(0.5)
    assert spin_until(executor, lambda: sim.physics.wheel_targets != (0.0, 0.0), 2.0)
    call(executor, probe, 'start')
    run_until(executor, sim, 3.0)
    assert sim.physics.wheel_targets == (0.0, 0.0)
    assert abs(sim.physics.body_twist[0]) < 1e-6
    # About 0.5 s of accelerating at ~1 m/s^2 and as long braking: ~0.12 m.
    assert 0.05 < sim.physics.pose[0] < 0.3


def test_bad_commands_are_dropped_and_the_sim_keeps_running(make_sim):
    sim, probe, executor = make_sim(cmd_timeout=0.0)
    probe.publish_wheels([2.0, 3.0])
    assert spin_until(executor, lambda: sim.physics.wheel_targets == (2.0, 3.0), 2.0)
    call(executor, probe, 'start')
    probe.publish_twist(math.nan, 0.0)
    probe.publish_twist(0.2, math.inf)
    probe.publish_wheels([1.0, 2.0, 3.0])
    probe.publish_wheels([math.nan, 1.0])
    probe.publish_wheels([])
    run_until(executor, sim, 1.0)
    assert sim.physics.wheel_targets == (2.0, 3.0)
    assert np.all(np.isfinite(sim.physics.pose))
    run_until(executor, sim, 2.0)
    assert sim.state == 'running'


def test_services_pause_stop_start_reset_and_the_state_topic(make_sim):
    sim, probe, executor = make_sim(initial_pose=[0.5, 0.0, 0.0], cmd_timeout=0.0)
    assert spin_until(executor, lambda: probe.states[-1:] == ['paused'], 2.0)
    assert sim.sim_time_s == 0.0  # autostart false waits for start
    probe.publish_wheels([3.0, 3.0])
    assert spin_until(executor, lambda: sim.physics.wheel_targets == (3.0, 3.0), 2.0)
    assert call(executor, probe, 'start').success
    run_until(executor, sim, 1.0)
    assert call(executor, probe, 'pause').success
    assert spin_until(executor, lambda: probe.states[-1] == 'paused', 2.0)
    frozen = sim.sim_time_s
    assert call(executor, probe, 'pause').message == 'already paused'
    served_while_paused(executor, probe)
    assert sim.sim_time_s == frozen
    assert call(executor, probe, 'start').message == 'resumed'
    run_until(executor, sim, frozen + 1.0)
    assert call(executor, probe, 'stop').success
    assert spin_until(executor, lambda: probe.states[-1] == 'stopped', 2.0)
    stopped_time, stopped_pose = sim.sim_time_s, sim.physics.pose
    assert stopped_pose[0] > 0.6 and sim.physics.wheel_targets == (0.0, 0.0)
    assert not call(executor, probe, 'pause').success
    served_while_paused(executor, probe)
    assert sim.sim_time_s == stopped_time
    # start after stop: a new run from initial_pose at time 0.
    assert call(executor, probe, 'start').success
    assert spin_until(executor, lambda: probe.states[-1] == 'running', 2.0)
    assert sim.sim_time_s < 0.5 and sim.physics.pose[0] < 0.51
    probe.publish_wheels([3.0, 3.0])
    run_until(executor, sim, 1.0)
    assert call(executor, probe, 'reset').success
    assert sim.sim_time_s < 0.1
    assert sim.physics.wheel_targets == (0.0, 0.0)
    assert sim.physics.pose[0] < 0.501
    assert sim.state == 'running'
    assert probe.states == ['paused', 'running', 'paused', 'running', 'stopped', 'running']


def test_late_subscriber_still_receives_the_state(make_sim, ros_context):
    sim, probe, executor = make_sim()
    call(executor, probe, 'start')
    run_until(executor, sim, 0.5)
    late = Node('late', context=ros_context)
    received = []
    late.create_subscription(String, 'p3dx_sim/state', lambda m: received.append(m.data),
                             LATCHED_QOS)
    executor.add_node(late)
    try:
        assert spin_until(executor, lambda: received == ['running'], 5.0)
    finally:
        executor.remove_node(late)
        late.destroy_node()


@pytest.mark.parametrize('motor_model, overrides, expected', [
    ('vrep', {}, {'max_acceleration_m_s2': 20.0, 'trans_accel_m_s2': None}),
    ('p3dx', {}, {'max_acceleration_m_s2': 1.0, 'trans_accel_m_s2': 0.3,
                  'rot_decel_rad_s2': pytest.approx(math.radians(100.0))}),
    ('p3dx', {'trans_accel': 0.0, 'max_acceleration': 2.0},
     {'max_acceleration_m_s2': 2.0, 'trans_accel_m_s2': None, 'trans_decel_m_s2': 0.3}),
])
def test_config_topic_says_the_motor_model_and_its_parameters_to_late_joiners(
        make_sim, ros_context, motor_model, overrides, expected):
    sim, probe, executor = make_sim(motor_model=motor_model, **overrides)
    assert sim.get_parameter('max_acceleration').value == expected['max_acceleration_m_s2']
    late = Node('late_config', context=ros_context)
    received = []
    late.create_subscription(String, 'p3dx_sim/config',
                             lambda m: received.append(json.loads(m.data)), LATCHED_QOS)
    executor.add_node(late)
    try:
        assert spin_until(executor, lambda: received, 5.0)
    finally:
        executor.remove_node(late)
        late.destroy_node()
    config = received[0]
    assert config['motor_model'] == motor_model and config['step_size_s'] == 0.02
    for name, value in expected.items():
        assert config['physical_parameters'][name] == value, name


def test_vrep_compat_topics_carry_the_odom_pose_and_clock_time(make_sim):
    sim, probe, executor = make_sim(vrep=True, cmd_timeout=0.0)
    assert spin_until(executor, lambda: probe.motors_vel.get_subscription_count() > 0, 2.0)
    probe.motors_vel.publish(Float32MultiArray(data=[2.0, 4.0]))
    assert spin_until(executor, lambda: sim.physics.wheel_targets == (2.0, 4.0), 2.0)
    call(executor, probe, 'start')
    run_until(executor, sim, 2.0)
    call(executor, probe, 'pause')
    final_time = sim.sim_time_s
    assert spin_until(executor, lambda: probe.vrep_times and probe.odoms and math.isclose(
        probe.vrep_times[-1].data, final_time, abs_tol=1e-6) and math.isclose(
        stamp_to_seconds(probe.odoms[-1].header.stamp), final_time, abs_tol=1e-9), 2.0)
    x, y, theta = pose_from_odometry(probe.odoms[-1])
    vrep = probe.vrep_poses[-1]
    assert (vrep.linear.x, vrep.linear.y, vrep.angular.z) == pytest.approx((x, y, theta))
    clock = probe.clocks[-1].clock
    assert probe.vrep_times[-1].data == pytest.approx(clock.sec + clock.nanosec * 1e-9)
    assert theta > 0.3  # the robot turned left under /motorsVel [2, 4]


@pytest.mark.e2e
def test_table_1_open_loop_through_the_node_is_close_to_the_exact_pose(make_sim):
    """End to end: the Table-1 profile as wheel_cmd, switched on the odom stamps."""
    table = ((7.0, 0.0, 8.0), (2.0, 1.0, 10.0), (6.0, 2.0, 10.0), (-4.0, -2.0, 10.0))
    ends = np.cumsum([duration for _, _, duration in table])
    sim, probe, executor = make_sim()

    def on_odom(msg):
        now = stamp_to_seconds(msg.header.stamp)
        index = int(np.searchsorted(ends, now + 1e-9, side='right'))
        right, left = (table[index][0], table[index][1]) if index < len(table) else (0, 0)
        probe.publish_wheels([left, right])

    probe.create_subscription(Odometry, 'odom', on_odom, 10)
    probe.publish_wheels([table[0][1], table[0][0]])
    assert spin_until(executor, lambda: sim.physics.wheel_targets == (0.0, 7.0), 2.0)
    call(executor, probe, 'start')
    history = CommandHistory((0.0, 0.0, 0.0))
    start = 0.0
    for right, left, duration in table:
        history.set_wheel_speeds(start, WheelSpeeds(left=left, right=right))
        start += duration
    run_until(executor, sim, 38.0, timeout_s=20.0)
    call(executor, probe, 'pause')
    exact = history.pose_at(sim.sim_time_s)
    pose = sim.physics.pose
    position_error = math.hypot(pose[0] - exact[0], pose[1] - exact[1])
    heading_error = abs(math.remainder(pose[2] - exact[2], 2 * math.pi))
    # Physics core alone: 0.173 m, 0.253 rad. Through the node each switch is applied one
    # publish period (20 ms) after the odom that triggered it (measured 0.143 m, 0.306 rad).
    # The yaw-rate changes at the three switches sum to 4.4 rad/s, so each period of latency
    # moves the heading by up to 0.09 rad: bound 0.253 + 2 x 0.09 rad, and 0.3 m.
    assert 0.05 < position_error < 0.3
    assert 0.05 < heading_error < 0.45


def test_events_executor_runs_the_node_unpaced_then_paced(ros_context, monkeypatch):
    """The executor main() uses (a zero-period timer, no guard condition), at 0 then 1."""
    from rclpy.experimental import EventsExecutor
    monkeypatch.setattr(simulator_node, 'time', FakeWallClock)
    sim = SimulatorNode(context=ros_context, parameter_overrides=[
        Parameter('real_time_factor', value=0.0), Parameter('autostart', value=False),
        Parameter('cmd_timeout', value=0.0)])
    ticks = step_timer_ticks(monkeypatch, sim)
    probe = Probe(ros_context)
    executor = EventsExecutor(context=ros_context)
    executor.add_node(sim)
    executor.add_node(probe)
    try:
        assert spin_until(executor, lambda: probe.wheel_cmd.get_subscription_count() > 0
                          and probe.clients_by_name['start'].service_is_ready(), 5.0)
        probe.publish_wheels([3.0, 3.0])
        assert spin_until(executor, lambda: sim.physics.wheel_targets == (3.0, 3.0), 2.0)
        assert call(executor, probe, 'start').success
        run_until(executor, sim, 2.0)
        assert sim.physics.pose[0] > 0.4
        assert spin_until(executor, lambda: len(probe.odoms) > 10, 2.0)
        # Paced from here: 0.5 s of (fake) wall time at real time is 25 steps of 20 ms.
        assert sim.set_parameters([Parameter('real_time_factor', value=1.0)])[0].successful
        assert paces_to(executor, sim, ticks, wall_s=0.5, steps=25)
    finally:
        executor.shutdown()
        sim.destroy_node()
        probe.destroy_node()


@pytest.mark.parametrize('name, value', [
    ('wheel_radius', -0.1), ('wheel_separation', 0.0), ('step_size', 0.003),
    ('initial_pose', [0.0, 0.0]), ('initial_pose', [0.0, math.nan, 0.0]),
    ('publish_rate', 'fast'), ('real_time_factor', -1.0), ('mass', 0.0),
    ('motor_model', 'vrpe'), ('trans_accel', -0.3),
])
def test_invalid_parameters_raise_input_error(ros_context, name, value):
    with pytest.raises(InputError, match=name):
        SimulatorNode(context=ros_context, parameter_overrides=[Parameter(name, value=value)])


def test_live_parameters_change_and_the_others_are_refused(make_sim):
    sim, probe, executor = make_sim()
    refused = sim.set_parameters([Parameter('step_size', value=0.01)])[0]
    assert not refused.successful and 'read-only' in refused.reason
    assert sim.step_size_s == 0.02
    assert not sim.set_parameters([Parameter('cmd_timeout', value=-1.0)])[0].successful
    assert sim.set_parameters([Parameter('cmd_timeout', value=2.0)])[0].successful
    assert sim.cmd_timeout_s == 2.0
    assert sim.set_parameters([Parameter('real_time_factor', value=3.0)])[0].successful
    assert sim.real_time_factor == 3.0


def test_real_time_factor_paces_the_simulation(make_sim, monkeypatch):
    monkeypatch.setattr(simulator_node, 'time', FakeWallClock)
    sim, probe, executor = make_sim(real_time_factor=2.0)
    ticks = step_timer_ticks(monkeypatch, sim)
    call(executor, probe, 'start')
    assert sim.physics.step_count == 0  # the wall clock has not moved since the start
    # At 2x, 0.6 s of wall time is 1.2 s of sim time: 60 steps of 20 ms, in two ticks.
    assert paces_to(executor, sim, ticks, wall_s=0.6, steps=60)
    assert paces_to(executor, sim, ticks, wall_s=0.1, steps=10)


def test_paced_stepping_follows_absolute_wall_time_without_drift(ros_context, monkeypatch):
    class FakeTime:
        now = 1000.0

        @classmethod
        def monotonic(cls):
            return cls.now

    monkeypatch.setattr(simulator_node, 'time', FakeTime)
    sim = SimulatorNode(context=ros_context, parameter_overrides=[
        Parameter('real_time_factor', value=2.5)])
    try:
        rng = np.random.default_rng(1)
        timer_period_s = 0.02 / 2.5  # the paced timer: one physics step of wall time
        while FakeTime.now < 1008.0:
            # Jittered ticks; from 1005 s a busy neighbour callback delays every tick to
            # three periods; at 1003 s a 0.3 s stall. The sim catches up each time.
            late = 3.0 if FakeTime.now > 1005.0 else 1.0
            FakeTime.now += late * timer_period_s * rng.uniform(0.5, 1.5)
            if 1003.0 < FakeTime.now < 1003.0 + timer_period_s:
                FakeTime.now += 0.3
            sim._on_step_timer()
        # 8 s of wall time at 2.5x: 20 s of sim, to within one step, whatever the jitter.
        assert sim.sim_time_s == pytest.approx(2.5 * (FakeTime.now - 1000.0), abs=0.021)
    finally:
        sim.destroy_node()


def test_main_reports_an_invalid_parameter_in_one_line_and_exits_2():
    env = dict(os.environ, PYTHONPATH=str(REPO_ROOT))
    result = subprocess.run(
        [sys.executable, '-c',
         'import sys; from p3dx_sim.ros.simulator_node import main; sys.exit(main(sys.argv))',
         '--ros-args', '-p', 'wheel_radius:=-1.0'],
        cwd=REPO_ROOT, env=env, capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('simulator: error: parameter wheel_radius')


def test_odom_twist_of_a_robot_come_to_rest_is_exactly_zero(make_sim):
    sim, probe, executor = make_sim(cmd_timeout=0.0)
    call(executor, probe, 'start')
    probe.publish_twist(0.8, 0.5)
    run_until(executor, sim, 1.0)
    probe.publish_twist(0.0)
    run_until(executor, sim, 8.0)
    twist = probe.odoms[-1].twist.twist
    assert (twist.linear.x, twist.linear.y, twist.angular.z) == (0.0, 0.0, 0.0)


def test_whole_numbers_are_accepted_at_runtime_for_double_parameters(make_sim):
    sim, probe, executor = make_sim()
    result = sim.set_parameters([Parameter('cmd_timeout', Parameter.Type.INTEGER, 1)])[0]
    assert result.successful, result.reason
    assert sim.get_parameter('cmd_timeout').type_ == Parameter.Type.DOUBLE
    assert sim.cmd_timeout_s == 1.0
    refused = sim.set_parameters([Parameter('real_time_factor', Parameter.Type.INTEGER, -1)])[0]
    assert not refused.successful and 'INTEGER' not in refused.reason


def test_a_simulator_refuses_to_start_beside_another_clock_publisher(ros_context):
    player = Node('bag_player', context=ros_context, namespace='/elsewhere')
    player.create_publisher(Clock, '/clock', 10)
    with pytest.raises(InputError) as error:
        SimulatorNode(context=ros_context, namespace='/robot2')
    message = str(error.value)
    assert '/elsewhere/bag_player publishes /clock' in message
    assert f'ROS_DOMAIN_ID {ros_context.get_domain_id()}' in message
    assert 'namespace /robot2' in message
    player.destroy_node()


def test_a_misspelt_command_line_parameter_is_named_with_the_closest_declared_one():
    context = rclpy.Context()
    rclpy.init(args=['simulator', '--ros-args', '-p', 'wheel_radiu:=0.1', '-p',
                     'cmd_timeout:=1'], context=context)
    try:
        sim = SimulatorNode(context=context, parameter_overrides=[
            Parameter('autostart', value=False), Parameter('not_given_by_the_user', value=1)])
        assert warn_undeclared_parameters(sim) == [('wheel_radiu', 'wheel_radius')]
        assert sim.cmd_timeout_s == 1.0
        sim.destroy_node()
    finally:
        rclpy.shutdown(context=context)
