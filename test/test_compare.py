"""p3dx_compare: several saved runs of one scenario overlaid, with a table of their metrics."""

import json
from pathlib import Path
import subprocess
import sys

from handin_runs import go_to_pose_run, profile_run
from p3dx_kinematics.apps.p3dx_compare import main
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin import compare
from p3dx_kinematics.runs.run_folder import load_run
from PIL import Image
import pytest


@pytest.fixture
def two_gain_sets(tmp_path):
    return [load_run(go_to_pose_run(tmp_path / 'go_to_pose' / 'slow', k_rho=1.0)),
            load_run(go_to_pose_run(tmp_path / 'go_to_pose' / 'fast', k_rho=2.5,
                                    k_alpha=15.0))]


def test_the_table_has_a_row_per_run_with_its_gains_as_typed(two_gain_sets):
    table = compare.comparison_table(two_gain_sets)
    assert table.header[:5] == ('run', 'k_ρ', 'k_α', 'k_β', 'motor model')
    assert table.rows[0][:5] == ('slow', '1', '7.25', '-2.5', 'vrep')
    assert table.rows[1][:5] == ('fast', '2.5', '15', '-2.5', 'vrep')
    column = table.header.index('final error [m]')
    assert [row[column] for row in table.rows] == ['0.0100', '0.0100']


def test_a_metric_one_run_lacks_shows_a_dash(tmp_path):
    runs = [load_run(go_to_pose_run(tmp_path / 'a', time_to_goal_s=None)),
            load_run(go_to_pose_run(tmp_path / 'b', time_to_goal_s=12.5))]
    table = compare.comparison_table(runs)
    column = table.header.index('time to goal [s]')
    assert [row[column] for row in table.rows] == ['–', '12.50']


def test_the_figure_overlays_paths_errors_and_distances(two_gain_sets):
    figure = compare.comparison_figure(two_gain_sets)
    paths, error, distance = figure.axes
    assert paths.get_aspect() == 1.0
    assert paths.get_xlabel() == 'x [m] (global frame I)'
    assert error.get_ylabel() == 'position error [m]'
    assert distance.get_ylabel() == 'distance to the goal [m]'
    assert distance.get_xlabel() == 'simulation time t [s]'
    labels = [text.get_text() for text in paths.get_legend().get_texts()]
    assert labels == ['slow, k = 1 / 7.25 / -2.5, vrep', 'fast, k = 2.5 / 15 / -2.5, vrep',
                      'start', 'goal']
    # the curves are the saved columns: the robot 0.01 m beside the exact one, 1 m to go
    assert error.lines[0].get_ydata().tolist() == pytest.approx([0.01] * 11)
    assert distance.lines[0].get_ydata()[0] == pytest.approx((1.0 + 0.01 ** 2) ** 0.5)


def test_runs_of_the_same_path_stay_distinguishable(tmp_path):
    # three runs of one path: each must still be seen (none hidden under another)
    runs = [load_run(go_to_pose_run(tmp_path / name)) for name in ('a', 'b', 'c')]
    paths = compare.comparison_figure(runs).axes[0]
    curves = [line for line in paths.lines if len(line.get_xdata()) > 1]
    assert len(curves) == 3
    assert len({str(compare.run_style(index, 11)['linestyle']) for index in range(3)}) == 3
    assert len({line.get_marker() for line in curves}) == 3
    widths = [line.get_linewidth() for line in curves]
    assert widths == sorted(widths, reverse=True) and widths[0] > widths[-1]
    orders = [line.get_zorder() for line in curves]
    assert orders == sorted(orders) and len(set(orders)) == 3  # the last drawn on top
    assert all(line.get_alpha() < 1.0 for line in curves)
    # on a run of 2400 samples the markers of each run sit at other samples than the others'
    assert len({compare.run_style(index, 2400)['markevery'][0] for index in range(3)}) == 3


def test_runs_without_a_goal_have_no_distance_panel(tmp_path):
    runs = [load_run(profile_run(tmp_path / name)) for name in ('a', 'b')]
    assert len(compare.comparison_figure(runs).axes) == 2


def test_runs_of_different_scenarios_are_refused_by_name(tmp_path):
    runs = [load_run(go_to_pose_run(tmp_path / 'g')), load_run(profile_run(tmp_path / 'p'))]
    with pytest.raises(InputError, match='runs of different scenarios cannot be compared') as e:
        compare.check_same_scenario(runs)
    assert 'g is go_to_pose' in str(e.value) and 'p is profile' in str(e.value)


def test_one_run_is_not_a_comparison(tmp_path):
    with pytest.raises(InputError, match='at least two runs, got 1'):
        compare.check_same_scenario([load_run(profile_run(tmp_path / 'a'))])


def test_the_command_writes_the_png_and_the_markdown(tmp_path, capsys):
    runs = [go_to_pose_run(tmp_path / 'go_to_pose' / n) for n in ('a', 'b', 'c')]
    out = tmp_path / 'out'
    assert main([str(r) for r in runs] + ['--out', str(out)]) == 0
    with Image.open(out / 'compare_go_to_pose.png') as image:
        assert image.size == (1800, 900)  # 12 x 6 in at 150 dpi
    markdown = (out / 'compare_go_to_pose.md').read_text()
    # in the course's language unless told otherwise, as p3dx_report
    assert '### Comparación de las 3 ejecuciones de go_to_pose' in markdown
    assert markdown.count('\n| a |') == 1
    assert main([str(r) for r in runs] + ['--out', str(out), '--lang', 'en']) == 0
    markdown = (out / 'compare_go_to_pose.md').read_text()
    assert '### Comparison of the 3 go_to_pose runs' in markdown
    assert '![go_to_pose: the runs compared (compare_go_to_pose.png)](compare_go_to_pose.png)' \
        in markdown


def test_the_command_refuses_mixed_scenarios_with_one_line(tmp_path, capsys):
    out = tmp_path / 'out'
    assert main([str(go_to_pose_run(tmp_path / 'g')), str(profile_run(tmp_path / 'p')),
                 '--out', str(out)]) == 2
    error = capsys.readouterr().err
    assert error.startswith('p3dx_compare: error: runs of different scenarios')
    assert error.count('\n') == 1
    assert not out.exists()


@pytest.mark.e2e
def test_p3dx_compare_as_a_process_on_two_runs_that_p3dx_demo_made(tmp_path):
    """Two gain sets on one goal, run by p3dx_demo; p3dx_compare started as a user does."""
    bin_dir = Path(sys.executable).parent
    results = tmp_path / 'results'
    gains = {'gains_a': (1.0, 10.0, -1.5), 'gains_b': (2.0, 20.0, -3.0)}
    for run_name, (k_rho, k_alpha, k_beta) in gains.items():
        done = subprocess.run(
            [str(bin_dir / 'p3dx_demo'), 'go_to_pose', 'x:=1.5', 'y:=0.5', 'theta:=0',
             'start:=0,0,0', 'real_time_factor:=0', 'show:=false', f'results_dir:={results}',
             f'run_name:={run_name}', '--ros-args', '-p', f'k_rho:={k_rho}', '-p',
             f'k_alpha:={k_alpha}', '-p', f'k_beta:={k_beta}'],
            capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-2000:]
    folders = sorted((results / 'go_to_pose').glob('*_gains_?'))
    assert [folder.name[-7:] for folder in folders] == ['gains_a', 'gains_b']
    out = tmp_path / 'compare'
    done = subprocess.run([str(bin_dir / 'p3dx_compare'), *map(str, folders), '--out', str(out)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and 'Traceback' not in done.stderr, done.stderr
    with Image.open(out / 'compare_go_to_pose.png') as image:
        assert image.size == (1800, 900)
    rows = {line.split(' | ')[0].lstrip('| '): line.strip(' |').split(' | ')
            for line in (out / 'compare_go_to_pose.md').read_text().splitlines()
            if line.startswith('| ') and '_gains_' in line}
    assert sorted(rows) == [folder.name for folder in folders]
    for folder in folders:
        metrics = json.loads((folder / 'go_to_pose_metrics.json').read_text())
        k_rho, k_alpha, k_beta = gains[folder.name[-7:]]
        assert rows[folder.name][1:5] == [f'{k_rho:g}', f'{k_alpha:g}', f'{k_beta:g}', 'vrep']
        assert metrics['goal_reached'] is True
        assert f'{metrics["final_position_error_m"]:.4f}' in rows[folder.name]
        assert f'{metrics["time_to_goal_s"]:.2f}' in rows[folder.name]
