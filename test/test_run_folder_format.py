"""The run-folder format: its names, writing a run and reading it back, clear refusals."""

import json
import math

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.runs.recording import RunRecording
from p3dx_kinematics.runs.run_folder import CSV_COLUMNS, figure_name, GOAL_METRICS_KEYS, \
    load_run, metrics_json_name, RUN_METRICS_KEYS, trajectory_csv_name, write_run_data
import pytest

HEADER = 't_s,sim_x_m,sim_y_m,sim_theta_rad,exact_x_m,exact_y_m,exact_theta_rad\n'


def write_run(folder, rows, metrics=None, header=HEADER):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / 'profile_trajectory.csv').write_text(header + ''.join(rows))
    (folder / 'profile_metrics.json').write_text(
        json.dumps(metrics if metrics is not None else {'scenario': 'profile'}))
    return folder


def test_columns_and_metrics_are_read_through_the_latest_link(tmp_path):
    run = write_run(tmp_path / 'profile' / '20261215-120000',
                    ['0.0,0,0,0,0,0,0\n', '0.02,0.01,0.0,0.5,0.01,nan,0.5\n'],
                    {'scenario': 'profile', 'final_position_error_m': 0.25})
    (tmp_path / 'profile' / 'latest').symlink_to(run.name)
    saved = load_run(tmp_path / 'profile' / 'latest')
    assert saved.name == '20261215-120000'
    assert saved.scenario == 'profile'
    assert saved.metrics['final_position_error_m'] == 0.25
    assert saved.times_s.tolist() == [0.0, 0.02]
    assert saved.sim_poses[1].tolist() == [0.01, 0.0, 0.5]
    assert math.isnan(saved.exact_poses[1, 1])
    assert all(math.isnan(value) for value in saved.column('phase'))


def test_a_run_without_exact_columns_has_nan_exact_poses(tmp_path):
    run = write_run(tmp_path / 'teleop', ['0.0,1,2,3\n'],
                    header='t_s,sim_x_m,sim_y_m,sim_theta_rad\n')
    assert math.isnan(load_run(run).exact_poses[0, 0])


def test_an_exact_model_run_draws_the_exact_robot(tmp_path):
    run = write_run(tmp_path / 'motions', ['0.0,1,2,3\n'],
                    header='t_s,exact_x_m,exact_y_m,exact_theta_rad\n')
    saved = load_run(run)
    assert not saved.has_simulation
    assert saved.robot_poses[0].tolist() == [1.0, 2.0, 3.0]


def test_a_header_without_poses_is_refused(tmp_path):
    run = write_run(tmp_path / 'run', ['0.0,1\n'], header='t_s,sim_x_m\n')
    with pytest.raises(InputError, match='line 1: expected a header with t_s'):
        load_run(run)


def test_the_bag_folder_of_a_run_stands_for_its_run_folder(tmp_path):
    run = write_run(tmp_path / 'profile' / '20261215-120000', ['0.0,0,0,0,0,0,0\n'])
    (run / 'bag').mkdir()
    (run / 'bag' / 'metadata.yaml').write_text('rosbag2_bagfile_information: {}\n')
    saved = load_run(run / 'bag')
    assert saved.folder == run.resolve()
    assert saved.times_s.tolist() == [0.0]


def test_a_bag_without_its_run_folder_is_refused_saying_why(tmp_path):
    (tmp_path / 'bag').mkdir()
    (tmp_path / 'bag' / 'metadata.yaml').write_text('rosbag2_bagfile_information: {}\n')
    with pytest.raises(InputError, match=r'a bag without its run folder .* a bag does not '
                                         r'hold them\)$'):
        load_run(tmp_path / 'bag')


def test_a_missing_folder_is_named(tmp_path):
    with pytest.raises(InputError, match='no such run folder'):
        load_run(tmp_path / 'nowhere')


def test_a_folder_without_a_trajectory_says_what_it_expected(tmp_path):
    with pytest.raises(InputError, match=r'no \*_trajectory.csv'):
        load_run(tmp_path)


def test_a_malformed_value_names_line_and_column(tmp_path):
    run = write_run(tmp_path / 'run', ['0.0,0,0,0,0,0,0\n', '0.02,0,abc,0,0,0,0\n'])
    with pytest.raises(InputError, match=r'line 3: column sim_y_m: "abc" is not a number'):
        load_run(run)


def test_a_short_row_names_its_line(tmp_path):
    run = write_run(tmp_path / 'run', ['0.0,0,0\n'])
    with pytest.raises(InputError, match='line 2: 3 values, expected 7'):
        load_run(run)


def test_times_out_of_order_are_refused(tmp_path):
    run = write_run(tmp_path / 'run', ['0.1,0,0,0,0,0,0\n', '0.1,0,0,0,0,0,0\n'])
    with pytest.raises(InputError, match='increasing order'):
        load_run(run)


def test_broken_metrics_json_names_its_line(tmp_path):
    run = write_run(tmp_path / 'run', ['0.0,0,0,0,0,0,0\n'])
    (run / 'profile_metrics.json').write_text('{\n"a": }')
    with pytest.raises(InputError, match='line 2: not valid JSON'):
        load_run(run)


def test_the_file_names_carry_the_scenario_prefix():
    assert trajectory_csv_name('go_to_pose') == 'go_to_pose_trajectory.csv'
    assert metrics_json_name('teleop') == 'teleop_metrics.json'
    assert figure_name('profile', 'controller') == 'profile_controller.png'


def a_recording_with_a_goal():
    recording = RunRecording('go_to_pose', title='to (1, 0)', goal=(1.0, 0.0, 0.0))
    for k in range(3):
        recording.add_sim_pose(0.1 * k, (0.25 * k, 0.0, 0.0))
        recording.add_exact_pose(0.1 * k, (0.25 * k, 0.01, 0.0))
    recording.set_info(metrics={'k_rho': 0.5}, final=True, events=[(0.1, 'turn in place')])
    return recording


def test_the_metrics_keys_are_the_run_keys_then_the_goal_keys_in_file_order():
    metrics = a_recording_with_a_goal().metrics()
    assert tuple(metrics) == ('k_rho',) + RUN_METRICS_KEYS + GOAL_METRICS_KEYS
    assert metrics['events'] == [{'t_s': 0.1, 'label': 'turn in place'}]


def test_a_written_run_reads_back_with_the_same_columns_values_and_events(tmp_path):
    recording = a_recording_with_a_goal()
    paths = write_run_data(tmp_path, recording)
    assert sorted(path.name for path in tmp_path.iterdir()) == [
        'go_to_pose_metrics.json', 'go_to_pose_trajectory.csv']
    assert paths['trajectory_csv'].read_text().splitlines()[0] == ','.join(CSV_COLUMNS)
    saved = load_run(tmp_path)
    assert tuple(saved.columns) == CSV_COLUMNS
    assert saved.sim_poses[:, 0].tolist() == [0.0, 0.25, 0.5]
    # The exact pose is 0.01 m to the side of the simulated one at every stamp.
    assert saved.column('position_error_m') == pytest.approx([0.01] * 3, abs=1e-15)
    assert saved.events == [(0.1, 'turn in place')]
    assert saved.metrics_path == tmp_path / 'go_to_pose_metrics.json'
    assert saved.metrics == json.loads(paths['metrics_json'].read_text())
