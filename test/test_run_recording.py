"""Specification of the run recording: interpolation, errors and metrics of a run."""

import math

import numpy as np
from p3dx_kinematics.runs.recording import DRIVER_QUIT, interpolate_poses, path_length_m, \
    PoseSeries, RunRecording, SIMULATION_STOPPED
from p3dx_kinematics.runs.run_folder import CSV_COLUMNS
import pytest

OMEGA = 0.7  # rad/s: the heading wraps past pi several times in the runs below
SPEED = 0.4  # m/s


def exact_pose(t):
    """Return the pose of a synthetic exact robot at time t: linear x, y, turning heading."""
    return [SPEED * t, -0.1 * t + 1.0, math.remainder(0.3 + OMEGA * t, 2 * math.pi)]


def wrap(angle):
    return np.remainder(np.asarray(angle) + math.pi, 2 * math.pi) - math.pi


def test_interpolation_is_exact_for_linear_motion_with_different_rates_and_offsets():
    exact_times = np.arange(0.13, 20.0, 1.0 / 7.0)  # 7 Hz, starting 0.13 s late
    query = np.arange(0.0, 21.0, 0.05)  # 20 Hz from 0, running past the exact stream
    poses = np.array([exact_pose(t) for t in exact_times])
    result = interpolate_poses(exact_times, poses, query)
    inside = (query >= exact_times[0]) & (query <= exact_times[-1])
    expected = np.array([exact_pose(t) for t in query[inside]])
    np.testing.assert_allclose(result[inside, :2], expected[:, :2], atol=1e-12)
    # Heading: the wrapped difference, across the +-pi seam.
    np.testing.assert_allclose(wrap(result[inside, 2] - expected[:, 2]), 0.0, atol=1e-12)
    assert np.all(np.isnan(result[~inside]))
    assert np.all(result[inside, 2] <= math.pi) and np.all(result[inside, 2] > -math.pi)


def test_heading_interpolation_takes_the_short_way_across_the_seam():
    result = interpolate_poses([0.0, 1.0], [[0, 0, math.radians(170)], [0, 0, math.radians(-170)]],
                               [0.25, 0.5, 0.75])
    np.testing.assert_allclose(np.degrees(result[:, 2]), [175.0, 180.0, -175.0], atol=1e-9)


def test_pose_series_drops_repeated_and_older_stamps_and_grows():
    series = PoseSeries(capacity=2)
    assert series.append(1.0, 0, 0, 0)
    assert not series.append(1.0, 5, 5, 5)
    assert not series.append(0.5, 5, 5, 5)
    for i in range(2, 50):
        assert series.append(float(i), i, 0, 4.0)
    assert len(series) == 49
    assert series.last_time_s == 49.0
    np.testing.assert_allclose(series.poses[-1], [49, 0, 4.0 - 2 * math.pi])


def make_run(with_goal=False):
    """Return a run whose sim robot is offset from the exact one, with its raw data."""
    recording = RunRecording('profile', title='profile test.txt')
    exact_times = np.arange(0.0, 10.0 + 1e-9, 0.1)  # 10 Hz over [0, 10]
    sim_times = np.arange(0.03, 10.5, 0.04)  # 25 Hz, offset, running 0.5 s past the end
    for t in exact_times:
        recording.add_exact_pose(t, exact_pose(t))
    rng = np.random.default_rng(4)
    sim = []
    for t in sim_times:
        pose = exact_pose(t)
        pose = [pose[0] + 0.01 * t, pose[1] + rng.normal(0, 0.005), pose[2] + 0.02 * math.sin(t)]
        sim.append(pose)
        recording.add_sim_pose(t, pose)
    if with_goal:
        recording.set_goal([5.0, 0.0, math.pi / 2])
    return recording, exact_times, sim_times, np.array(sim)


def test_errors_and_metrics_equal_an_independent_computation():
    recording, exact_times, sim_times, sim = make_run()
    inside = sim_times <= exact_times[-1]
    truth = np.array([exact_pose(t) for t in sim_times])
    position_error = np.hypot(sim[:, 0] - truth[:, 0], sim[:, 1] - truth[:, 1])[inside]
    heading_error = wrap(sim[:, 2] - truth[:, 2])[inside]

    position, heading = recording.errors()
    np.testing.assert_allclose(position[inside], position_error, atol=1e-12)
    np.testing.assert_allclose(heading[inside], heading_error, atol=1e-12)
    assert np.all(np.isnan(position[~inside])) and np.all(np.isnan(heading[~inside]))

    metrics = recording.metrics()
    assert metrics['scenario'] == 'profile'
    assert metrics['title'] == 'profile test.txt'
    assert metrics['samples'] == len(sim_times)
    assert metrics['exact_samples'] == len(exact_times)
    assert metrics['error_samples'] == int(inside.sum())
    assert metrics['sim_duration_s'] == pytest.approx(sim_times[-1] - sim_times[0])
    assert metrics['final_position_error_m'] == pytest.approx(position_error[-1], abs=1e-12)
    assert metrics['max_position_error_m'] == pytest.approx(position_error.max(), abs=1e-12)
    assert metrics['rms_position_error_m'] == pytest.approx(
        np.sqrt(np.mean(position_error ** 2)), abs=1e-12)
    assert metrics['final_heading_error_rad'] == pytest.approx(heading_error[-1], abs=1e-12)
    assert metrics['final_heading_error_deg'] == pytest.approx(
        math.degrees(heading_error[-1]), abs=1e-9)
    assert metrics['path_length_sim_m'] == pytest.approx(
        np.sum(np.hypot(np.diff(sim[:, 0]), np.diff(sim[:, 1]))))
    exact = np.array([exact_pose(t) for t in exact_times])
    assert metrics['path_length_exact_m'] == pytest.approx(
        np.hypot(SPEED, 0.1) * (exact_times[-1] - exact_times[0]))
    assert path_length_m(exact) == pytest.approx(metrics['path_length_exact_m'])
    assert 'goal' not in metrics


def test_goal_metrics_use_the_last_simulated_pose():
    recording, _, _, sim = make_run(with_goal=True)
    metrics = recording.metrics()
    assert metrics['goal'] == [5.0, 0.0, pytest.approx(math.pi / 2)]
    assert metrics['final_distance_to_goal_m'] == pytest.approx(
        math.hypot(sim[-1, 0] - 5.0, sim[-1, 1]))
    to_goal = float(wrap(sim[-1, 2] - math.pi / 2))
    assert metrics['final_heading_error_to_goal_rad'] == pytest.approx(to_goal)
    assert metrics['final_heading_error_to_goal_deg'] == pytest.approx(math.degrees(to_goal))
    np.testing.assert_allclose(recording.distance_to_goal_m(),
                               np.hypot(sim[:, 0] - 5.0, sim[:, 1]))


def test_scenario_metrics_are_merged_but_computed_figures_win():
    recording, _, _, _ = make_run()
    recording.set_info(title='t', metrics={'time_to_goal_s': 12.5, 'samples': -1})
    metrics = recording.metrics()
    assert metrics['time_to_goal_s'] == 12.5
    assert metrics['samples'] == len(recording.sim)
    assert recording.new_run().scenario_metrics == {}
    assert recording.new_run().title == 't'


def test_run_without_exact_stream_has_no_error_figures():
    recording = RunRecording('teleop')
    for t in np.arange(0, 1, 0.1):
        recording.add_sim_pose(t, [t, 0, 0])
    metrics = recording.metrics()
    assert metrics['error_samples'] == 0
    assert metrics['final_position_error_m'] is None
    assert metrics['rms_position_error_m'] is None
    assert metrics['path_length_exact_m'] is None
    assert metrics['path_length_sim_m'] == pytest.approx(0.9)


def test_csv_rows_hold_the_documented_columns_per_odom_sample():
    recording, exact_times, sim_times, sim = make_run(with_goal=True)
    rows = np.array(recording.csv_rows())
    assert rows.shape == (len(sim_times), len(CSV_COLUMNS))
    assert CSV_COLUMNS == ('t_s', 'sim_x_m', 'sim_y_m', 'sim_theta_rad', 'exact_x_m',
                           'exact_y_m', 'exact_theta_rad', 'position_error_m',
                           'heading_error_rad', 'distance_to_goal_m', 'sim_v_m_s',
                           'sim_omega_rad_s', 'left_wheel_rad_s', 'right_wheel_rad_s',
                           'left_wheel_cmd_rad_s', 'right_wheel_cmd_rad_s', 'v_cmd_m_s',
                           'omega_cmd_rad_s', 'phase')
    np.testing.assert_allclose(rows[:, 0], sim_times)
    np.testing.assert_allclose(rows[:, 1:3], sim[:, :2])
    position, _ = recording.errors()
    np.testing.assert_array_equal(np.isnan(rows[:, 7]), np.isnan(position))
    # No twist, wheel or command streams in this run: NaN; no events: phase 0.
    assert np.isnan(rows[:, 10:18]).all() and (rows[:, 18] == 0).all()


def test_wheel_streams_are_matched_to_odom_stamps_and_commands_become_v_and_omega():
    recording = RunRecording('profile')
    recording.set_simulator({'wheel_radius_m': 0.1, 'wheel_separation_m': 0.4})
    for k in range(5):
        recording.add_sim_pose(0.02 * k, [0.0, 0.0, 0.0])
    recording.sim_twists.add(0.02, 0.5, 0.25)
    recording.wheel_speeds.add(0.04, 1.0, 2.0)
    recording.wheel_commands.add(0.06, 3.0, 5.0)
    recording.wheel_commands.add(7.0, 9.0, 9.0)  # no odom sample at 7 s: never shown
    recording.set_info(events=[(0.04, 'second'), (0.0, 'first')])
    rows = np.array(recording.csv_rows())
    column = {name: rows[:, index] for index, name in enumerate(CSV_COLUMNS)}
    np.testing.assert_array_equal(column['sim_v_m_s'], [np.nan, 0.5, np.nan, np.nan, np.nan])
    np.testing.assert_array_equal(column['right_wheel_rad_s'],
                                  [np.nan, np.nan, 2.0, np.nan, np.nan])
    # v = r (R + L) / 2 = 0.1 * 8 / 2, omega = r (R - L) / 2l = 0.1 * 2 / 0.4.
    assert column['v_cmd_m_s'][3] == pytest.approx(0.4)
    assert column['omega_cmd_rad_s'][3] == pytest.approx(0.5)
    # Events are sorted; the phase is the number of the latest event at each sample.
    assert recording.events == [(0.0, 'first'), (0.04, 'second')]
    np.testing.assert_array_equal(column['phase'], [1, 1, 2, 2, 2])
    copied = recording.copy()
    recording.wheel_speeds.add(0.0, 7.0, 7.0)
    assert np.isnan(copied.wheel_speeds.at([0.0])).all()


def test_copy_is_independent_of_later_samples():
    recording, _, _, _ = make_run()
    snapshot = recording.copy()
    recording.add_sim_pose(100.0, [0, 0, 0])
    assert len(snapshot.sim) == len(recording.sim) - 1


def test_non_finite_pose_is_rejected():
    with pytest.raises(ValueError):
        RunRecording('profile').add_sim_pose(0.0, [math.nan, 0, 0])


@pytest.mark.parametrize('final, metrics, outcome', [
    (True, {}, 'completed'),
    (None, {}, 'unfinished'),
    (False, {'interrupted': 'SIGINT'}, 'interrupted'),
    (True, {'aborted': 'the simulation was reset'}, 'aborted'),
    (None, {'ended_by_user': DRIVER_QUIT}, 'ended_by_user'),
    # the driver quit, then launch ended path_plotter with a signal: still the user's end
    (None, {'ended_by_user': DRIVER_QUIT, 'interrupted': 'SIGINT'}, 'ended_by_user'),
])
def test_metrics_say_how_the_run_ended(final, metrics, outcome):
    recording = RunRecording('go_to_pose')
    recording.add_sim_pose(0.0, [0.0, 0.0, 0.0])
    recording.set_info(metrics=metrics, final=final)
    assert recording.metrics()['outcome'] == outcome


def test_a_run_without_a_final_word_stopped_by_its_user_is_ended_by_user():
    teleop = RunRecording('teleop')
    teleop.add_sim_pose(0.0, [0.0, 0.0, 0.0])
    teleop.note_simulation_stopped()
    assert teleop.outcome() == 'ended_by_user'
    assert teleop.metrics()['ended_by_user'] == SIMULATION_STOPPED


@pytest.mark.parametrize('final', [True, False])
def test_a_stop_leaves_the_outcome_of_a_scenario_with_a_final_word_to_it(final):
    profile = RunRecording('profile')
    profile.set_info(final=final)
    profile.note_simulation_stopped()
    assert profile.outcome() == ('completed' if final else 'unfinished')


def test_a_stop_keeps_the_reason_the_scenario_gave():
    teleop = RunRecording('teleop')
    teleop.set_info(metrics={'ended_by_user': DRIVER_QUIT})
    teleop.note_simulation_stopped()
    assert teleop.scenario_metrics['ended_by_user'] == DRIVER_QUIT


def recording_at(times_s, simulator=None):
    recording = RunRecording('teleop', simulator=simulator)
    for time_s in times_s:
        recording.add_sim_pose(time_s, (time_s, 0.0, 0.0))
    return recording


def test_gaps_are_the_steps_longer_than_one_and_a_half_odom_periods():
    # 20 Hz (the simulator said so), with 0.35 s and 0.6 s lost, and one step of 1.4 periods.
    times = [0.0, 0.05, 0.1, 0.5, 0.55, 0.62, 1.3]
    gaps = recording_at(times, {'publish_rate_hz': 20.0}).gaps()
    assert gaps == [{'from_s': 0.1, 'to_s': 0.5, 'missing_samples': 7},
                    {'from_s': 0.62, 'to_s': 1.3, 'missing_samples': 13}]
    metrics = recording_at(times, {'publish_rate_hz': 20.0}).metrics()
    assert metrics['gaps'] == gaps and metrics['missing_samples'] == 20


def test_without_the_simulator_config_the_period_is_the_median_step():
    times = [0.0, 0.1, 0.2, 0.3, 0.9, 1.0]
    assert recording_at(times).sample_period_s() == pytest.approx(0.1)
    assert recording_at(times).gaps() == [{'from_s': 0.3, 'to_s': 0.9, 'missing_samples': 5}]
    assert recording_at([0.0]).gaps() == [] and recording_at([]).sample_period_s() is None


def test_a_whole_record_has_no_gaps():
    times = np.round(np.arange(0.0, 2.0, 0.02), 6)
    metrics = recording_at(times, {'publish_rate_hz': 50.0}).metrics()
    assert metrics['gaps'] == [] and metrics['missing_samples'] == 0


def test_events_added_in_time_order_are_appended_and_a_late_one_is_put_in_its_place():
    recording = RunRecording('profile')
    recording.add_events([(0.0, 'a'), (1.0, 'b')])
    recording.add_events([(2.0, 'c'), (0.5, 'late')])
    assert recording.events == [(0.0, 'a'), (0.5, 'late'), (1.0, 'b'), (2.0, 'c')]
