"""Assignment point 1: the solver against independent calculations, and the CLI."""

import json
import math
import subprocess
import sys

import numpy as np
from p3dx_kinematics.apps.pose_calculator import main
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.angles import wrap_angle
from p3dx_kinematics.kinematics.motion_sequence import (
    ASSIGNMENT_INITIAL_POSE, ASSIGNMENT_MOTIONS, Motion, sample_exact_motions, solve_motions)
from p3dx_kinematics.number_expressions import parse_number
import pytest


def fine_integration(initial_pose, motions, steps_per_second=20000):
    """Integrate every motion with many tiny Euler steps (an independent reference)."""
    x, y, theta = initial_pose
    for motion in motions:
        n = max(1, int(motion.duration_s * steps_per_second))
        h = motion.duration_s / n
        a, b, w = motion.velocity
        for _ in range(n):
            mid = theta + w * h / 2  # midpoint heading: second order
            if motion.frame == 'R':
                x += h * (math.cos(mid) * a - math.sin(mid) * b)
                y += h * (math.sin(mid) * a + math.cos(mid) * b)
            else:
                x += h * a
                y += h * b
            theta += w * h
    return np.array([x, y, math.atan2(math.sin(theta), math.cos(theta))])


def test_assignment_exact_answer():
    final = solve_motions(ASSIGNMENT_INITIAL_POSE, ASSIGNMENT_MOTIONS)[-1].end_pose
    assert final == pytest.approx([10.1453, -0.6986, 2.7489], abs=5e-5)
    assert final[2] == pytest.approx(7 * math.pi / 8, abs=1e-12)


def test_assignment_exact_answer_matches_fine_integration():
    final = solve_motions(ASSIGNMENT_INITIAL_POSE, ASSIGNMENT_MOTIONS)[-1].end_pose
    assert final == pytest.approx(fine_integration(ASSIGNMENT_INITIAL_POSE,
                                                   ASSIGNMENT_MOTIONS), abs=1e-9)


def test_euler_reproduces_the_seed_position_and_corrects_its_heading():
    steps = solve_motions(ASSIGNMENT_INITIAL_POSE, ASSIGNMENT_MOTIONS, method='euler')
    assert steps[0].end_pose == pytest.approx([1.75, -4.25, -5 * math.pi / 8])
    assert steps[1].end_pose[:2] == pytest.approx([5.4455, -5.7807], abs=5e-5)
    # The seed printed -pi/8; -5pi/8 - pi/2 = -9pi/8, which wraps to 7pi/8.
    assert steps[-1].end_pose == pytest.approx([11.4455, 0.2193, 7 * math.pi / 8], abs=5e-5)


@pytest.mark.parametrize('initial_pose, motions', [
    ((0.0, 0.0, 0.0), [Motion('R', (1.0, 0.0, math.pi / 2), 2.0)]),
    ((2.0, -1.0, 0.4), [Motion('R', (0.5, 0.2, -0.3), 4.0), Motion('I', (0.1, -0.4, 1.0), 1.5),
                        Motion('R', (-1.0, 0.0, 2.0), 0.7)]),
    ((-3.0, 5.0, -2.5), [Motion('R', (2.0, -1.0, 0.0), 3.0), Motion('R', (0.0, 0.0, 1.0), 2.0)]),
])
def test_other_problems_match_fine_integration(initial_pose, motions):
    final = solve_motions(initial_pose, motions)[-1].end_pose
    expected = fine_integration(initial_pose, motions)
    assert final[:2] == pytest.approx(expected[:2], abs=1e-9)
    assert wrap_angle(final[2] - expected[2]) == pytest.approx(0.0, abs=1e-9)


def test_steps_report_the_matrix_and_global_velocity_at_the_start():
    step = solve_motions(ASSIGNMENT_INITIAL_POSE, ASSIGNMENT_MOTIONS)[0]
    assert step.rotation_inverse == pytest.approx(np.diag([-1.0, -1.0, 1.0]), abs=1e-15)
    assert step.global_velocity == pytest.approx([0.5, -1.5, math.pi / 4])


@pytest.mark.parametrize('text, value', [('1.5', 1.5), ('-pi', -math.pi), ('pi/4', math.pi / 4),
                                         ('3*pi/2', 1.5 * math.pi), ('-0.5e-3', -5e-4), (2, 2.0)])
def test_number_expressions(text, value):
    assert parse_number(text) == pytest.approx(value)


@pytest.mark.parametrize('text', ['1,5', 'abc', '__import__("os")', 'nan', 'inf', '1/0', True])
def test_bad_number_expressions_are_refused(text):
    with pytest.raises(InputError):
        parse_number(text)


def test_cli_default_prints_partial_poses_and_final_pose(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert 'xi_I1 = [ 2.7671, -3.3715, -1.9635]' in out
    assert 'xi_I2 = [ 4.1453, -6.6986,  2.7489]' in out
    assert 'Final pose after 6.500 s: x = 10.1453 m, y = -0.6986 m, theta = 2.7489 rad' in out
    assert 'R(theta)^-1' in out


def test_cli_both_shows_the_difference_and_the_seed_note(capsys):
    assert main(['--method', 'both']) == 0
    out = capsys.readouterr().out
    assert 'x = 11.4455 m, y = 0.2193 m' in out
    assert 'position error = 1.5916 m' in out
    assert 'sign error' in out


def test_cli_custom_motions_and_json(capsys):
    assert main(['--initial-pose', '0', '0', '-pi/2', '--motion', 'R', '1', '0', 'pi/2', '2',
                 '--motion', 'i', '0.5', '0', '0', '1', '--json']) == 0
    document = json.loads(capsys.readouterr().out)
    motions = [Motion('R', (1.0, 0.0, math.pi / 2), 2.0), Motion('I', (0.5, 0.0, 0.0), 1.0)]
    expected = fine_integration((0.0, 0.0, -math.pi / 2), motions)
    final = document['final_pose']
    assert [final['x_m'], final['y_m'], final['theta_rad']] == pytest.approx(expected, abs=1e-9)
    assert len(document['steps']) == 2


def test_cli_problem_file(tmp_path, capsys):
    problem = tmp_path / 'p.json'
    problem.write_text(json.dumps({'initial_pose': [1, -2, '-pi'], 'motions': [
        {'frame': 'R', 'velocity': [-0.5, 1.5, 'pi/4'], 'duration': 1.5},
        {'frame': 'R', 'velocity': [0, 2, '-pi/4'], 'duration': 2},
        {'frame': 'I', 'velocity': [2, 2, 0], 'duration': 3}]}))
    assert main(['--problem', str(problem), '--json']) == 0
    assert json.loads(capsys.readouterr().out)['final_pose']['x_m'] == pytest.approx(10.1453,
                                                                                     abs=5e-5)


def test_cli_shipped_problem_file_is_the_assignment(capsys):
    assert main(['--problem', 'point1_assignment.yaml', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['final_pose']['y_m'] == pytest.approx(-0.6986,
                                                                                     abs=5e-5)


@pytest.mark.parametrize('argv, message', [
    (['--motion', 'R', '1', '0', '2'], 'expected 5 arguments'),
    (['--motion', 'R', '1', 'x', '0', '2'], '--motion 1 velocity: expected a number'),
    (['--motion', 'R', '1', '1,5', '0', '2'], 'decimal point'),
    (['--motion', 'R', '1', '0', 'inf', '2'], 'finite'),
    (['--motion', 'R', '1', '0', '0', '-2'], '--motion 1: motion duration must be >= 0'),
    (['--motion', 'Q', '1', '0', '0', '2'], 'frame must be R (robot) or I (global)'),
    (['--initial-pose', '0', 'nan', '0', '--motion', 'R', '1', '0', '0', '1'], 'finite'),
    (['--problem', 'no_such_problem.yaml'], 'cannot read problem file'),
    (['--method', 'rk4'], 'invalid choice'),
])
def test_cli_bad_input_exits_2_with_one_line(argv, message):
    result = subprocess.run([sys.executable, '-m', 'p3dx_kinematics.apps.pose_calculator', *argv],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert message in result.stderr
    assert 'Traceback' not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_cli_bad_problem_file_names_the_motion(tmp_path, capsys):
    problem = tmp_path / 'bad.yaml'
    problem.write_text('motions:\n  - {frame: R, velocity: [1, 2], duration: 1}\n')
    assert main(['--problem', str(problem)]) == 2
    assert 'motion 1: velocity needs 3 numbers' in capsys.readouterr().err


def test_cli_problem_file_that_is_not_utf8_exits_2_with_one_line(tmp_path):
    problem = tmp_path / 'latin1.yaml'
    problem.write_bytes('motions: []  # r\xe9sum\xe9\n'.encode('latin-1'))
    result = subprocess.run([sys.executable, '-m', 'p3dx_kinematics.apps.pose_calculator',
                             '--problem', str(problem)], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f'pose_calculator: error: {problem}: not a UTF-8 text file (byte 16); expected a '
        'YAML or JSON problem file']


def test_the_sampled_exact_path_lies_on_the_arcs_and_ends_at_the_answer():
    times, poses = sample_exact_motions(ASSIGNMENT_INITIAL_POSE, ASSIGNMENT_MOTIONS, 0.01)
    assert len(times) == 651 and times[-1] == pytest.approx(6.5)
    assert np.diff(times) == pytest.approx(np.full(650, 0.01))
    assert poses[-1] == pytest.approx([10.1453, -0.6986, 2.7489], abs=5e-5)
    # motion 1, [-0.5, 1.5, pi/4] in R from heading -pi: a circle of radius
    # |v| / omega = sqrt(2.5) / (pi/4) about (1, -2) + R(-pi)^-1 [-1.5, -0.5] / (pi/4)
    centre = np.array([1.0 + 1.5 * 4 / math.pi, -2.0 + 0.5 * 4 / math.pi])
    first = poses[times <= 1.5 + 1e-9]
    assert np.hypot(*(first[:, :2] - centre).T) == pytest.approx(
        np.full(len(first), math.sqrt(2.5) * 4 / math.pi))
    # motion 3 is a straight line at [2, 2] m/s
    last = poses[times >= 3.5 - 1e-9]
    assert np.diff(last[:, 0]) == pytest.approx(np.diff(last[:, 1]))


def test_results_dir_saves_point_1_as_a_run_folder(tmp_path, capsys):
    assert main(['--results-dir', str(tmp_path), '--run-name', 'point1']) == 0
    folder = tmp_path / 'pose_calculator' / 'latest'
    assert folder.resolve().name.endswith('_point1')
    assert f'Run folder: {folder.resolve()}' in capsys.readouterr().out
    header = (folder / 'pose_calculator_trajectory.csv').read_text().splitlines()[0]
    assert header == 't_s,exact_x_m,exact_y_m,exact_theta_rad'
    metrics = json.loads((folder / 'pose_calculator_metrics.json').read_text())
    assert metrics['scenario'] == 'pose_calculator'
    assert metrics['final_pose_exact'] == pytest.approx([10.1453, -0.6986, 2.7489], abs=5e-5)
    assert metrics['final_pose_euler'][:2] == pytest.approx([11.4455, 0.2193], abs=5e-5)
    assert [m['duration_s'] for m in metrics['motions']] == [1.5, 2.0, 3.0]
    assert set(metrics['methods']) == {'exact', 'euler'}
    assert (folder / 'pose_calculator_trajectory.png').stat().st_size > 0


def test_run_name_without_results_dir_exits_2(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(['--run-name', 'x'])
    assert exit_info.value.code == 2
    assert 'give --results-dir too' in capsys.readouterr().err
