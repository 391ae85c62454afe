"""
Specification of the profile_follower node, against a tiny scripted stand-in of the simulator.

The fake simulator publishes /clock, a transient-local ``p3dx_sim/state`` and ``odom`` (the
robot moved by the received wheel_cmd along the arcs of ``reference_kinematics``, not with
the package's own model), serves ``p3dx_sim/stop``, and records what the follower
publishes. The test advances its clock step by step. Expected poses come from
``reference_kinematics`` too: an independent closed form, never the follower's model.
"""

import json
import math

from fakes import FakeSimulator
import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.nodes.profile_follower import main, positional_profile, \
    ProfileFollowerNode
from p3dx_kinematics.package_paths import resources_directory
from p3dx_kinematics.ros.qos import SCENARIO_INFO_QOS
from p3dx_kinematics.ros.scenario_info import decode
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from reference_kinematics import pose_after_segments
from ros_harness import latest_run, make_executor, sim_time_override, spin_until
from std_msgs.msg import String

SHORT_PROFILE = '3\n4 2 0.5\n-1 1 0.3   # a pivot\n6 6 0.2\n'
SHORT_SEGMENTS = [(4.0, 2.0, 0.5), (-1.0, 1.0, 0.3), (6.0, 6.0, 0.2)]


def make_follower(context, tmp_path=None, text=SHORT_PROFILE, namespace='/', **parameters):
    """Return a follower; unsynchronised (wheel_cmd) unless ``lockstep=True`` is passed."""
    parameters.setdefault('lockstep', False)
    overrides = [sim_time_override()]
    if tmp_path is not None:
        path = tmp_path / 'short.txt'
        path.write_text(text)
        parameters.setdefault('profile', str(path))
    for name, value in parameters.items():
        overrides.append(Parameter(name, value=value))
    return ProfileFollowerNode(context=context, parameter_overrides=overrides,
                               namespace=namespace)


@pytest.fixture
def rig(ros_context, tmp_path):
    """Build (fake simulator, follower, executor) in a private namespace; tear all down."""
    created = []

    def build(fake_options=None, **parameters):
        namespace = f'/rig{len(created)}_{abs(hash(tmp_path)) % 100000}'
        fake = FakeSimulator(ros_context, namespace, **(fake_options or {}))
        follower = make_follower(ros_context, tmp_path, namespace=namespace, **parameters)
        executor = make_executor(ros_context, fake, follower)
        created.append((executor, fake, follower))
        return fake, follower, executor
    yield build
    for executor, fake, follower in created:
        executor.shutdown()
        fake.destroy_node()
        follower.destroy_node()


def run_steps(executor, fake, follower, times, odom=True):
    """Advance the fake clock through ``times``; wait until the follower has seen each one."""
    for time_s in times:
        fake.step(time_s, odom)

        def seen(time_s=time_s):
            clock_s = follower.get_clock().now().nanoseconds * 1e-9
            if not odom or follower.start_time_s is None:
                return clock_s >= time_s - 1e-9
            return bool(fake.ideal_samples) and fake.ideal_samples[-1][0] >= time_s - 1e-9
        assert spin_until(executor, seen, 5.0), f'follower did not see t={time_s}'
        for _ in range(3):
            executor.spin_once(timeout_sec=0.0)
        if follower.finished.done():
            break


def start(executor, fake, follower):
    fake.set_state('running')
    assert spin_until(executor, lambda: follower.sim_state == 'running', 5.0)
    run_steps(executor, fake, follower, [0.1])
    assert follower.start_time_s == pytest.approx(0.1)


def test_waits_for_running_state_and_clock_before_moving(rig):
    fake, follower, executor = rig()
    fake.set_state('paused')
    run_steps(executor, fake, follower, [0.0, 0.05, 0.1])
    spin_until(executor, lambda: False, 0.1)  # let every queued odom message through
    assert follower.phase == 'waiting' and follower.start_time_s is None
    assert fake.wheel_commands == [] and fake.ideal_samples == []
    fake.set_state('running')
    assert spin_until(executor, lambda: follower.sim_state == 'running', 5.0)
    run_steps(executor, fake, follower, [0.15])
    assert follower.phase == 'running'
    assert follower.start_time_s == pytest.approx(0.15)
    assert spin_until(executor, lambda: fake.wheel_commands, 5.0)
    assert fake.wheel_commands[0][1:] == (2.0, 4.0)  # [left, right]


def test_switches_on_sim_time_and_publishes_exact_ideal_odom(rig):
    fake, follower, executor = rig({'initial_pose': (1.0, -2.0, 0.5)}, settle_time=0.2)
    start(executor, fake, follower)
    # Irregular steps: some land exactly on a switch time, some jump past it.
    times = [0.13, 0.31, 0.6, 0.6001, 0.77, 0.9, 0.95, 1.1, 1.2, 1.3, 1.35]
    run_steps(executor, fake, follower, times)
    t0 = 0.1
    nominal = [t0, t0 + 0.5, t0 + 0.8]
    assert [entry[0] for entry in follower.segment_starts] == [0, 1, 2]
    assert [entry[1] for entry in follower.segment_starts] == pytest.approx(nominal)
    # Each switch happens at the first observed sim time at or after its nominal time.
    assert [entry[2] for entry in follower.segment_starts] == pytest.approx([0.1, 0.6, 0.9])
    # ideal_odom is the closed form at every stamp, from the pose at t0.
    start_pose = (1.0, -2.0, 0.5)
    segments = SHORT_SEGMENTS
    assert len(fake.ideal_samples) == len(times) + 1
    for stamp_s, pose, _, _ in fake.ideal_samples:
        elapsed, done, expected = stamp_s - t0, [], None
        for right, left, duration in segments:
            if elapsed <= duration:
                expected = pose_after_segments(start_pose, done + [(right, left, elapsed)])
                break
            done.append((right, left, duration))
            elapsed -= duration
        if expected is None:
            expected = pose_after_segments(start_pose, segments)
        assert np.allclose(pose, expected, atol=1e-9), stamp_s
    final_stamp, _, final_v, final_w = fake.ideal_samples[-1]
    assert final_stamp == pytest.approx(1.35)
    assert (final_v, final_w) == (0.0, 0.0)
    assert follower.phase == 'done' and follower.finished.done()
    assert follower.exit_code == 0
    assert fake.stop_calls == 1
    # The last command is zero, sent after the profile ended.
    assert fake.wheel_commands[-1][1:] == (0.0, 0.0)
    assert {cmd[1:] for cmd in fake.wheel_commands} == {
        (2.0, 4.0), (1.0, -1.0), (6.0, 6.0), (0.0, 0.0)}


def test_scenario_info_at_start_and_final_metrics_before_stop(rig):
    fake, follower, executor = rig(settle_time=0.0)
    assert spin_until(executor, lambda: fake.infos, 5.0)
    first = fake.infos[0]
    assert first['scenario'] == 'profile' and first['title'] == 'profile short.txt'
    assert first['metrics']['segments'] == 3
    assert first['metrics']['profile_duration_s'] == pytest.approx(1.0)
    start(executor, fake, follower)
    run_steps(executor, fake, follower, [0.5, 0.6, 0.9, 1.1, 1.2])
    assert spin_until(executor, lambda: fake.infos[-1]['metrics'].get('profile_completed'),
                      5.0)
    metrics = fake.infos[-1]['metrics']
    assert metrics['profile_start_time_s'] == pytest.approx(0.1)
    assert metrics['profile_end_time_s'] == pytest.approx(1.1)
    assert metrics['max_switch_delay_s'] == pytest.approx(0.0, abs=1e-9)
    expected = pose_after_segments((0, 0, 0), SHORT_SEGMENTS)
    assert np.allclose(metrics['exact_final_pose'], expected, atol=1e-12)
    assert follower.finished.done() and fake.stop_calls == 1


def test_republishes_wheel_cmd_at_command_rate_on_sim_time(rig):
    fake, follower, executor = rig(text='1\n3 3 10\n', command_rate=10.0)
    start(executor, fake, follower)
    count_before = len(fake.wheel_commands)
    # One simulated second without odom, in clock steps of 10 ms: ~10 timer ticks.
    run_steps(executor, fake, follower, [0.1 + 0.01 * k for k in range(1, 101)], odom=False)
    assert spin_until(executor, lambda: len(fake.wheel_commands) >= count_before + 9, 5.0)
    assert len(fake.wheel_commands) - count_before <= 12
    assert all(cmd[1:] == (3.0, 3.0) for cmd in fake.wheel_commands)


@pytest.mark.parametrize('rate_hz', [10.0, 37.0])
def test_ideal_pose_does_not_depend_on_the_odom_rate(rig, rate_hz):
    fake, follower, executor = rig({'initial_pose': (0.2, 0.3, -1.0)}, settle_time=0.5,
                                   stop_sim_when_done=False)
    start(executor, fake, follower)
    steps = int(math.ceil(1.5 * rate_hz))
    run_steps(executor, fake, follower, [0.1 + k / rate_hz for k in range(1, steps + 1)])
    assert follower.finished.done() and fake.stop_calls == 0
    expected = pose_after_segments((0.2, 0.3, -1.0), SHORT_SEGMENTS)
    assert np.allclose(follower.history.pose_at(1.1), expected, atol=1e-12)
    assert np.allclose(fake.ideal_samples[-1][1], expected, atol=1e-12)


def test_finishes_when_the_stop_service_is_missing(rig):
    fake, follower, executor = rig({'services': ()}, settle_time=0.0)
    start(executor, fake, follower)
    run_steps(executor, fake, follower, [0.6, 1.1, 1.2])
    assert spin_until(executor, follower.finished.done, 5.0)
    assert follower.exit_code == 0


def test_a_simulation_stopped_early_ends_with_failure(rig):
    fake, follower, executor = rig()
    start(executor, fake, follower)
    run_steps(executor, fake, follower, [0.3])
    fake.set_state('stopped')
    assert spin_until(executor, follower.finished.done, 5.0)
    assert follower.exit_code == 1
    assert spin_until(executor, lambda: fake.infos and fake.infos[-1]['metrics'].get(
        'profile_completed') is False, 5.0)
    assert fake.wheel_commands[-1][1:] == (0.0, 0.0)
    # The record says why the profile did not end: the user stopped the simulation.
    assert fake.infos[-1]['final'] is True
    assert fake.infos[-1]['metrics']['aborted'] == (
        'the simulation was stopped at t=0.300 s, before the profile ended')
    assert fake.infos[-1]['t_s'] == pytest.approx(0.3)


def test_a_stop_while_settling_completes_the_profile_without_a_second_stop(rig):
    fake, follower, executor = rig(settle_time=5.0)
    start(executor, fake, follower)
    run_steps(executor, fake, follower, [0.6, 0.9, 1.1, 1.2])
    assert follower.phase == 'settling'
    fake.set_state('stopped')
    assert spin_until(executor, follower.finished.done, 5.0)
    assert follower.exit_code == 0 and fake.stop_calls == 0
    assert spin_until(executor, lambda: fake.infos[-1]['metrics'].get('profile_completed'),
                      5.0)


def test_a_sim_reset_during_the_profile_stops_the_wheels_and_fails(rig):
    fake, follower, executor = rig()
    start(executor, fake, follower)
    run_steps(executor, fake, follower, [0.3, 0.7])
    ideal_before = len(fake.ideal_samples)
    fake.reset()
    fake.step(0.02)
    assert spin_until(executor, follower.finished.done, 5.0)
    assert follower.exit_code == 1
    assert spin_until(executor, lambda: fake.wheel_commands[-1][1:] == (0.0, 0.0), 5.0)
    assert spin_until(executor, lambda: 'aborted' in fake.infos[-1]['metrics'], 5.0)
    assert 'reset' in fake.infos[-1]['metrics']['aborted']
    assert fake.infos[-1]['metrics']['profile_completed'] is False
    assert fake.stop_calls == 0
    # The exact model of the old time line is not continued on the new one.
    spin_until(executor, lambda: False, 0.1)
    assert len(fake.ideal_samples) == ideal_before


class InfoRecorder(Node):
    """Keeps every scenario_info message as it came, text and decoded."""

    def __init__(self, context, namespace):
        super().__init__('info_recorder', context=context, namespace=namespace)
        self.texts = []
        self.create_subscription(String, 'scenario_info', lambda msg: self.texts.append(
            msg.data), SCENARIO_INFO_QOS)


def test_each_segment_costs_one_short_scenario_info_however_long_the_profile(
        rig, ros_context):
    segments = 300
    text = f'{segments}\n' + ''.join(f'{1 + i % 5} {1 + i % 3} 0.05\n' for i in range(segments))
    fake, follower, executor = rig(text=text, settle_time=0.0)
    recorder = InfoRecorder(ros_context, fake.get_namespace())
    executor.add_node(recorder)
    try:
        assert spin_until(executor, lambda: recorder.texts, 5.0)
        start(executor, fake, follower)
        run_steps(executor, fake, follower,
                  [round(0.1 + 0.05 * k, 6) for k in range(1, segments + 2)])
        assert spin_until(executor, follower.finished.done, 5.0)
        assert spin_until(executor, lambda: decode(recorder.texts[-1]).final, 5.0)
    finally:
        executor.remove_node(recorder)
        recorder.destroy_node()
    infos = [decode(text) for text in recorder.texts]
    # One message per event, each carrying that event alone, numbered one after the other:
    # the last segments' messages are no longer than the first ones' (bar two digits more
    # in the line number).
    with_events = [(info, text) for info, text in zip(infos, recorder.texts) if info.events]
    assert [info.events_from for info, _ in with_events] == list(range(segments + 1))
    assert all(len(info.events) == 1 for info, _ in with_events)
    lengths = [len(text) for _, text in with_events]
    assert max(lengths[-50:]) <= max(lengths[:50]) + 2 and max(lengths) < 600
    # Put together, they are the segment starts at t0 + 0.05 k, then the end.
    times = [info.events[0][0] for info, _ in with_events]
    assert times == pytest.approx([0.1 + 0.05 * k for k in range(segments + 1)], abs=1e-9)
    assert with_events[0][0].events[0][1] == 'line 2: R 1, L 1 rad/s for 0.05 s'
    assert with_events[-1][0].events[0][1] == 'profile over: wheels at 0'
    # Only the final word carries the profile's table (300 segments: within the limit).
    assert 'profile_segments' not in infos[-2].metrics
    assert len(infos[-1].metrics['profile_segments']) == segments


def test_shutdown_commands_zero_wheel_speeds(rig):
    fake, follower, executor = rig()
    start(executor, fake, follower)
    run_steps(executor, fake, follower, [0.3])
    assert fake.wheel_commands[-1][1:] != (0.0, 0.0)
    follower.shutdown()  # what run_node does on Ctrl-C or SIGTERM
    assert spin_until(executor, lambda: fake.wheel_commands[-1][1:] == (0.0, 0.0), 5.0)


def test_parameters_cannot_change_after_start(rig):
    _, follower, _ = rig()
    for name, value in (('command_rate', 5.0), ('use_sim_time', False),
                        ('profile', 'square_profile.txt')):
        result = follower.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful and 'read-only' in result.reason
    assert follower.get_parameter('use_sim_time').value is True


def test_a_whole_number_is_taken_for_a_float_parameter(ros_context, tmp_path):
    # -p command_rate:=20 reaches rclpy as an integer.
    follower = make_follower(ros_context, tmp_path, command_rate=20)
    try:
        assert follower.command_rate_hz == 20.0
        assert follower.get_parameter('command_rate').type_ == Parameter.Type.DOUBLE
    finally:
        follower.destroy_node()


def test_runs_on_sim_time_even_without_the_override(ros_context):
    follower = ProfileFollowerNode(context=ros_context)
    try:
        assert follower.get_parameter('use_sim_time').value is True
        assert follower.profile.name == 'taller2_profile.txt'
    finally:
        follower.destroy_node()


@pytest.mark.parametrize('parameters, fragment', [
    ({'profile': 'no_such_profile.txt'}, 'profiles available in resources/: '),
    ({'profile': ''}, 'parameter profile'),
    ({'command_rate': 0.0}, 'parameter command_rate'),
    ({'command_rate': 'fast'}, 'parameter command_rate: wrong type'),
    ({'settle_time': -1.0}, 'parameter settle_time'),
    ({'wheel_radius': 0.0}, 'parameter wheel_radius'),
    ({'max_wheel_speed': 5.0}, 'beyond max_wheel_speed'),
])
def test_bad_inputs_raise_input_error_before_anything_runs(ros_context, parameters, fragment):
    with pytest.raises(InputError) as caught:
        make_follower(ros_context, **parameters)
    assert fragment in str(caught.value)


def test_main_exits_with_code_2_on_a_bad_profile(capsys):
    code = main(['profile_follower', '--ros-args', '-p', 'profile:=no_such_profile.txt'])
    assert code == 2
    error = capsys.readouterr().err
    assert 'no_such_profile.txt' in error and 'taller2_profile.txt' in error


def test_a_positional_file_name_overrides_the_parameter(ros_context):
    assert positional_profile(['profile_follower', '--ros-args', '-p', 'x:=1']) is None
    name = positional_profile(['profile_follower', 'square_profile.txt', '--ros-args'])
    follower = ProfileFollowerNode(profile_override=name, context=ros_context)
    try:
        assert follower.profile.name == 'square_profile.txt'
        assert follower.get_parameter('profile').value == 'square_profile.txt'
    finally:
        follower.destroy_node()


def test_more_than_one_positional_argument_is_refused(capsys):
    with pytest.raises(InputError, match='at most one argument'):
        positional_profile(['profile_follower', 'a.txt', 'b.txt'])
    assert main(['profile_follower', 'a.txt', 'b.txt']) == 2
    assert main(['profile_follower', 'missing_positional.txt']) == 2
    assert 'missing_positional.txt' in capsys.readouterr().err


# ---- end to end: the real simulator (real_time_factor 0) and path_plotter -------------

# Measured by bench/bench_motors.py (physics step 20 ms, motor_model vrep, the default):
# over Table 1 the simulated P3-DX ends 0.013 m from the exact model, through ROS as on the
# physics core, and strays at most 0.097 m. The wheels follow their commands at once, but
# the tyres' friction (mu 0.8) limits the first pivot's spin-up to about 18 rad/s^2: it lags
# 5.7 deg in heading, which turns the following arcs. Bounds: the 0.04 m for the end,
# 1.5x the measured maximum.
FINAL_POSITION_BOUND_M = 0.04
MAX_POSITION_BOUND_M = 0.15


def run_scenario(context, tmp_path, publish_rate_hz, namespace, profile='short.txt',
                 text=SHORT_PROFILE, with_plotter=True, timeout_s=60.0):
    """Run simulator + follower (+ plotter) in one executor until the follower finishes."""
    simulator_node = pytest.importorskip('p3dx_sim.ros.simulator_node')
    plotter_module = pytest.importorskip('p3dx_kinematics.nodes.path_plotter')
    path = tmp_path / profile
    if text is not None:
        path.write_text(text)
    results = tmp_path / f'results_{namespace}'
    sim = simulator_node.SimulatorNode(
        context=context, namespace=namespace, parameter_overrides=[
            Parameter('real_time_factor', value=0.0),
            Parameter('wait_for_clients', value=2 if with_plotter else 1),
            Parameter('publish_rate', value=float(publish_rate_hz))])
    follower = ProfileFollowerNode(
        context=context, namespace=namespace, parameter_overrides=[
            sim_time_override(), Parameter('profile', value=str(path)),
            Parameter('settle_time', value=0.5)])
    nodes = [sim, follower]
    if with_plotter:
        nodes.append(plotter_module.PathPlotterNode(
            context=context, namespace=namespace, parameter_overrides=[
                sim_time_override(), Parameter('scenario', value='profile'),
                Parameter('results_dir', value=str(results)), Parameter('show', value=False)]))
    executor = make_executor(context, *nodes)
    try:
        assert spin_until(executor, follower.finished.done, timeout_s), 'profile did not end'
        if with_plotter:
            assert spin_until(executor, lambda: nodes[2].saved_runs, 10.0), 'nothing saved'
        return sim, follower, results
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()


@pytest.mark.e2e
def test_end_to_end_table_1_with_the_simulator_and_plotter(ros_context, tmp_path):
    profile_text = (resources_directory() / 'taller2_profile.txt').read_text()
    sim, follower, results = run_scenario(
        ros_context, tmp_path, 25.0, '/e2e_table1', 'taller2_profile.txt', profile_text)
    assert follower.exit_code == 0 and sim.state == 'stopped'
    t0 = follower.start_time_s
    assert t0 == 0.0  # lockstep: the simulator waited for its clients
    # Table 1 from [0, 0, 0] with r 0.0975 m, l 0.165 m, worked out by hand arc by arc.
    expected = np.array([0.49625377, -0.49919418, 0.27634968])
    # The exact model at the end is the closed form, to 1e-9.
    assert np.allclose(follower.history.pose_at(t0 + 38.0), expected, atol=1e-8)
    assert np.allclose(follower.history.pose_at(sim.sim_time_s), expected, atol=1e-8)
    # The simulated robot stays within the measured bound of the exact model.
    simulated = sim.physics.pose
    assert math.hypot(*(simulated[:2] - expected[:2])) < FINAL_POSITION_BOUND_M
    names = {'profile_trajectory.png', 'profile_error.png', 'profile_trajectory.csv',
             'profile_metrics.json'}
    results = latest_run(results, 'profile')
    assert names <= {p.name for p in results.iterdir()}
    metrics = json.loads((results / 'profile_metrics.json').read_text())
    assert metrics['profile_completed'] is True and metrics['segments'] == 4
    assert metrics['final_position_error_m'] < FINAL_POSITION_BOUND_M
    assert metrics['max_position_error_m'] < MAX_POSITION_BOUND_M
    assert np.allclose(metrics['exact_final_pose'], expected, atol=1e-8)
    # Every sample from 0 to the end: 25 Hz, 38 s + 0.5 s of settling, which ends on the
    # first sample at or after 38.5 s (38.52 s): 963 periods, 964 samples.
    assert metrics['samples'] == 964 and metrics['sim_start_time_s'] == 0.0
    assert metrics['sim_end_time_s'] == pytest.approx(38.52, abs=1e-9)
    # The metrics agree with the CSV time series.
    rows = (results / 'profile_trajectory.csv').read_text().splitlines()
    header = rows[0].split(',')
    table = np.array([[float(v) if v else math.nan for v in row.split(',')]
                      for row in rows[1:]])
    error = table[:, header.index('position_error_m')]
    assert np.nanmax(error) == pytest.approx(metrics['max_position_error_m'], rel=1e-6)
    assert error[~np.isnan(error)][-1] == pytest.approx(metrics['final_position_error_m'],
                                                        rel=1e-6)


@pytest.mark.e2e
def test_end_to_end_exact_pose_is_the_same_at_another_publish_rate(ros_context, tmp_path):
    finals = []
    for rate_hz, namespace in ((50.0, '/e2e_rate50'), (25.0, '/e2e_rate25')):
        _, follower, _ = run_scenario(ros_context, tmp_path, rate_hz, namespace,
                                      with_plotter=False)
        finals.append(follower.history.pose_at(follower.start_time_s + 1.0))
        assert follower.segment_starts[-1][1] == pytest.approx(follower.start_time_s + 0.8)
    expected = pose_after_segments((0.0, 0.0, 0.0), SHORT_SEGMENTS)
    assert np.allclose(finals[0], expected, atol=1e-12)
    assert np.allclose(finals[1], expected, atol=1e-12)


@pytest.mark.e2e
def test_segments_shorter_than_the_odom_period_are_counted_in_the_metrics(ros_context,
                                                                          tmp_path):
    # At 50 Hz the odom period is 0.02 s: two of the four segments are shorter.
    text = '4\n2 2 0.3\n-2 2 0.005\n2 2 0.3\n4 4 0.0199\n'
    _, follower, results = run_scenario(ros_context, tmp_path, 50.0, '/short_segments',
                                        'short_segments.txt', text)
    assert follower.exit_code == 0
    metrics = json.loads((latest_run(results, 'profile') / 'profile_metrics.json').read_text())
    assert metrics['segments_shorter_than_odom_period'] == 2
