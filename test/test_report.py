"""p3dx_report: the workshop report of saved run folders, as Markdown and as PDF."""

import json
import os
from pathlib import Path
import subprocess
import sys

from handin_runs import go_to_pose_run, profile_run
from optional_imports import pypdf
from p3dx_kinematics.apps import pose_calculator
from p3dx_kinematics.apps.p3dx_report import main
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.report_blocks import (Equation, Figure, Heading, Link, Paragraph,
                                                  Preformatted, Table, to_markdown)
from p3dx_kinematics.handin.report_pdf import render_equation
from p3dx_kinematics.handin.report_point4 import read_sweep, stability_rows
from PIL import Image
import pytest

REPOSITORY = Path(__file__).resolve().parent.parent


def pdf_text(path):
    """Return the text of every page of the PDF at ``path``."""
    return [page.extract_text() for page in pypdf().PdfReader(path).pages]


def outline_pages(path):
    """Return ``{title: page index}`` of the PDF's bookmarks (scenario sections)."""
    reader = pypdf().PdfReader(path)

    def walk(items):
        for item in items:
            if isinstance(item, list):
                yield from walk(item)
            else:
                yield item.title, reader.get_destination_page_number(item)

    return dict(walk(reader.outline))


@pytest.fixture
def point1_run(tmp_path):
    assert pose_calculator.main(['--results-dir', str(tmp_path / 'runs')]) == 0
    return tmp_path / 'runs' / 'pose_calculator' / 'latest'


# -- the stability check, for hand-picked gains ---------------------------------------------

def test_stability_rows_hold_for_strongly_stable_gains():
    # 7.25 + 5/3 (-2.5) - 2/pi 1.5 = 7.25 - 4.1667 - 0.9549 = 2.128
    rows = stability_rows(1.5, 7.25, -2.5)
    assert [holds for _c, _v, holds in rows] == [True, True, True, True]
    assert rows[2][1] == '7.25 − 1.5 = 5.75'
    assert rows[3][1].endswith('= 2.128')


def test_stability_rows_flag_a_set_that_is_only_locally_stable():
    # 4 + 5/3 (-2) - 2/pi 3 = 4 - 3.333 - 1.910 = -1.243: local yes, strong no
    assert [holds for _c, _v, holds in stability_rows(3.0, 4.0, -2.0)] == [
        True, True, True, False]


def test_the_seeds_gains_fail_the_sign_of_k_beta():
    assert [holds for _c, _v, holds in stability_rows(0.02, 0.4, 0.01)][:3] == [
        True, False, True]


# -- the pieces ---------------------------------------------------------------------------

def test_markdown_links_figures_and_videos_relative_to_the_report(tmp_path):
    figure = tmp_path / 'runs' / 'go_to_pose' / 'a' / 'go_to_pose_error.png'
    blocks = [Heading(2, 'Point 4'), Paragraph('text'), Equation(r'v = k_\rho\,\rho'),
              Table(('a', 'b|c'), (('1', '2'),)), Preformatted('x = 1\n'),
              Figure(figure, 'Error'), Link('Video', figure.with_name('run.mp4'))]
    text = to_markdown(blocks, tmp_path / 'report')
    assert '## Point 4' in text
    assert '$$\nv = k_\\rho\\,\\rho\n$$' in text
    assert '| a | b\\|c |\n|---|---|\n| 1 | 2 |' in text
    assert '```text\nx = 1\n```' in text
    assert '![Error](../runs/go_to_pose/a/go_to_pose_error.png)' in text
    assert '[Video](../runs/go_to_pose/a/run.mp4)' in text


def test_an_equation_is_drawn_at_its_natural_size():
    data, width_mm, height_mm = render_equation(r'v = k_\rho\,\rho')
    assert data.startswith(b'\x89PNG')
    # 11 pt text: a line of about 4 mm; "v = k ρ" is a few times wider than high
    assert 2.0 < height_mm < 8.0 and 2.0 * height_mm < width_mm < 40.0


def test_the_sweep_table_is_read_from_the_go_to_pose_page():
    header, rows = read_sweep(REPOSITORY / 'docs' / 'go_to_pose.md')
    assert header[:3] == ('k_rho', 'k_alpha', 'k_beta')
    # the chosen set, bold in the page, as plain cells
    assert ('2', '20', '-3', 'yes') in {row[:4] for row in rows}


def test_a_page_without_the_sweep_section_is_named(tmp_path):
    page = tmp_path / 'go_to_pose.md'
    page.write_text('# go_to_pose\n\nNo sweep here.\n')
    with pytest.raises(InputError, match='go_to_pose.md: no section "How the default gains'):
        read_sweep(page)


# -- whole reports ------------------------------------------------------------------------

def english_report(*arguments):
    """Run p3dx_report in English; return its exit code."""
    return main([str(argument) for argument in arguments] + ['--lang', 'en'])


def test_the_report_fills_in_the_gains_as_typed_and_checks_them(tmp_path):
    run = go_to_pose_run(tmp_path / 'runs' / 'go_to_pose' / '20261215-100000')
    assert english_report(run, '--out', tmp_path / 'report') == 0
    markdown = (tmp_path / 'report' / 'report.md').read_text()
    assert r'v = k_\rho\,\rho = 1.5\,\rho' in markdown
    assert r'= 7.25\,\alpha - 2.5\,\beta' in markdown
    assert '| k_α − k_ρ > 0 | 7.25 − 1.5 = 5.75 | yes |' in markdown
    assert '| limit of \\|v\\| | 1.2 | m/s |' in markdown
    assert 'r = 0.0975 m and l = 0.165 m' in markdown
    assert '(../runs/go_to_pose/20261215-100000/go_to_pose_trajectory.png)' in markdown
    assert 'run.mp4' not in markdown
    text = '\n'.join(pdf_text(tmp_path / 'report' / 'report.pdf'))
    assert 'Point 4: Driving to a goal pose' in text
    assert '7.25 + 5/3·(-2.5) − 2/π·1.5 = 2.128' in text


def test_a_run_video_is_linked_when_the_folder_has_one(tmp_path):
    run = go_to_pose_run(tmp_path / 'runs' / 'go_to_pose' / 'a')
    (run / 'run.mp4').write_bytes(b'not really a video')
    assert english_report(run, '--out', tmp_path / 'report') == 0
    assert '(../runs/go_to_pose/a/run.mp4)' in (tmp_path / 'report' / 'report.md').read_text()


def test_the_profile_table_shows_each_line_and_its_twist(tmp_path):
    run = profile_run(tmp_path / 'runs' / 'profile' / 'a')
    assert english_report(run, '--out', tmp_path / 'report') == 0
    markdown = (tmp_path / 'report' / 'report.md').read_text()
    # line 2: v = 0.0975 * 7 / 2, omega = 0.0975 * 7 / 0.33 = 2.0682, radius v/omega = l
    assert '| 2 | 7 | 0 | 8 | 0–8 |' in markdown and '| 2.0682 | 0.165 |' in markdown
    # line 3: both wheels at 2 rad/s, v = 0.195 m/s straight ahead
    assert '| 3 | 2 | 2 | 10 | 8–18 | 0.1950 | 0.0000 | ∞ (straight) |' in markdown
    assert '| motor model (preset) | vrep |' in markdown


def test_point_1_shows_the_working_and_both_results(tmp_path, point1_run):
    assert english_report(point1_run, '--out', tmp_path / 'report') == 0
    markdown = (tmp_path / 'report' / 'report.md').read_text()
    # the assignment's answers (test_pose_calculator): exact and the 2019 solution's Euler
    assert '| exact (arcs) | 10.1453 | -0.6986 | 2.7489 | 157.50 |' in markdown
    assert '| one Euler step per motion | 11.4455 | 0.2193 | 2.7489 | 157.50 |' in markdown
    # the working as a table, a column per motion: motion 1 turns pi/4 * 1.5 s on an arc
    working = markdown.split('| quantity | motion 1 | motion 2 | motion 3 |')[1]
    assert '| frame of the velocity | robot R | robot R | global I |' in working
    assert '| Δθ = θ̇ t [rad] | 1.1781 | −1.5708 | 0.0000 |' in working
    assert '| end pose ξ_I [m, m, rad] | [' in working and '[10.1453, −0.6986, 2.7489] |' \
        in working
    assert 'Motion 2: robot frame R' not in markdown  # no terminal dump
    text = '\n'.join(pdf_text(tmp_path / 'report' / 'report.pdf'))
    assert 'x = 10.1453 m, y = -0.6986 m' in text


def test_point_1_states_its_answer_with_theta_as_a_part_of_pi(tmp_path, point1_run):
    assert english_report(point1_run, '--out', tmp_path / 'report') == 0
    markdown = (tmp_path / 'report' / 'report.md').read_text()
    assert ('Answer: after 6.5 s the robot is at x = 10.1453 m, y = -0.6986 m, '
            'θ = 7π/8 = 2.7489 rad (157.50°)') in markdown


def test_several_runs_of_a_scenario_get_a_comparison_and_one_gain_section(tmp_path):
    runs = [go_to_pose_run(tmp_path / 'go_to_pose' / name, k_rho=2.0, k_alpha=20.0,
                           k_beta=-3.0) for name in ('first', 'second')]
    assert english_report(*runs, '--out', tmp_path / 'report') == 0
    markdown = (tmp_path / 'report' / 'report.md').read_text()
    assert '### Comparison of the 2 go_to_pose runs' in markdown
    assert '](compare_go_to_pose.png)' in markdown
    assert (tmp_path / 'report' / 'compare_go_to_pose.png').stat().st_size > 0
    # both have the default gains: the sweep that chose them is shown once
    assert markdown.count('The rule: a set qualifies') == 1
    assert markdown.count('how they were chosen is shown above') == 1
    assert '### Run first' in markdown and '### Run second' in markdown


def test_the_pdf_has_one_section_per_point_in_the_workshops_order(tmp_path, point1_run):
    profile = profile_run(tmp_path / 'runs' / 'profile' / 'a')
    goal = go_to_pose_run(tmp_path / 'runs' / 'go_to_pose' / 'a')
    # given out of order: the report puts point 1 first
    assert english_report(goal, profile, point1_run, '--out', tmp_path / 'report') == 0
    pdf = tmp_path / 'report' / 'report.pdf'
    pages = outline_pages(pdf)
    starts = [pages[title] for title in (
        'Point 1: Pose after consecutive constant-velocity motions (pose_calculator)',
        'Point 3: Following a wheel-speed profile read from a file (profile)',
        'Point 4: Driving to a goal pose with a polar control law (go_to_pose)')]
    # page 0 is the cover, page 1 the introduction
    assert starts == sorted(starts) and starts[0] == 2
    text = pdf_text(pdf)
    for start, point in zip(starts, ('Point 1', 'Point 3', 'Point 4')):
        assert text[start].startswith(point)
    assert len(text) > starts[-1]
    # every run figure is embedded at its own pixel size
    sizes = {image.image.size for page in pypdf().PdfReader(pdf).pages for image in page.images}
    assert {(320, 200), (300, 150)} <= sizes


# -- refusals -----------------------------------------------------------------------------

def test_a_folder_that_is_not_a_run_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys):
    assert main([str(tmp_path / 'nowhere'), '--out', str(tmp_path / 'report')]) == 2
    error = capsys.readouterr().err
    assert error.startswith('p3dx_report: error: ') and error.count('\n') == 1
    assert 'no such run folder' in error
    assert not (tmp_path / 'report').exists()


def test_ctrl_c_while_writing_is_one_line_and_exit_130(tmp_path, capsys, monkeypatch):
    from p3dx_kinematics.apps import p3dx_report as report_cli

    def interrupted(_runs, _out, **_options):
        raise KeyboardInterrupt
    monkeypatch.setattr(report_cli, 'write_report', interrupted)
    run = profile_run(tmp_path / 'runs')
    assert main([str(run), '--out', str(tmp_path / 'report')]) == 130
    error = capsys.readouterr().err
    assert error == 'p3dx_report: interrupted; no file is left half-written\n'


def test_an_unwritable_out_exits_2_and_leaves_no_report(tmp_path, capsys):
    run = go_to_pose_run(tmp_path / 'runs' / 'go_to_pose' / 'a')
    blocker = tmp_path / 'file'
    blocker.write_text('a file, not a folder')
    assert main([str(run), '--out', str(blocker / 'report')]) == 2
    error = capsys.readouterr().err
    assert error.startswith('p3dx_report: error: ') and error.count('\n') == 1
    assert not list(tmp_path.rglob('report.*'))


def test_a_broken_figure_is_named_and_no_report_is_written(tmp_path, capsys):
    run = go_to_pose_run(tmp_path / 'go_to_pose' / 'a')
    (run / 'go_to_pose_error.png').write_bytes(b'\x89PNG\r\n\x1a\n cut short')
    assert main([str(run), '--out', str(tmp_path / 'report')]) == 2
    error = capsys.readouterr().err
    assert f'{run.resolve()}/go_to_pose_error.png: not a readable PNG figure' in error
    assert not list(tmp_path.rglob('report.*'))


def test_a_run_given_twice_is_refused(tmp_path, capsys):
    run = go_to_pose_run(tmp_path / 'go_to_pose' / 'a')
    (run.parent / 'latest').symlink_to('a')
    assert main([str(run), str(run.parent / 'latest'), '--out', str(tmp_path / 'r')]) == 2
    assert 'is given twice' in capsys.readouterr().err


def test_a_go_to_pose_run_without_gains_names_its_metrics_file(tmp_path, capsys):
    run = go_to_pose_run(tmp_path / 'go_to_pose' / 'a', k_rho=None)
    assert main([str(run), '--out', str(tmp_path / 'report')]) == 2
    error = capsys.readouterr().err
    assert 'go_to_pose_metrics.json: expected the gains k_rho, k_alpha, k_beta' in error
    assert not (tmp_path / 'report' / 'report.md').exists()


def test_the_console_script_exits_2_without_a_traceback(tmp_path):
    script = Path(sys.executable).with_name('p3dx_report')
    if not script.exists():
        pytest.skip(f'{script} is not installed (pip install -e . installs it)')
    result = subprocess.run([str(script), str(tmp_path / 'nowhere')], capture_output=True,
                            text=True, timeout=60, env={**os.environ, 'MPLBACKEND': 'Agg'})
    assert result.returncode == 2
    assert 'Traceback' not in result.stderr and result.stderr.count('\n') == 1


def test_the_handin_commands_import_no_rclpy():
    code = ('import sys; import p3dx_kinematics.apps.p3dx_report, '
            'p3dx_kinematics.apps.p3dx_compare; '
            "sys.exit(1 if 'rclpy' in sys.modules else 0)")
    assert subprocess.run([sys.executable, '-c', code], timeout=60).returncode == 0


# -- end to end, through the real demo's output ---------------------------------------------

def test_a_report_of_the_three_scenarios_from_the_real_demo(tmp_path, point1_run):
    from p3dx_kinematics.apps import p3dx_demo as demo
    results = tmp_path / 'runs'
    assert demo.main(['p3dx_demo', 'profile', 'go_to_pose', 'real_time_factor:=0',
                      'show:=false', f'results_dir:={results}']) == 0
    # what the scenario nodes record for the report: the profile's lines, the limits
    profile = json.loads((results / 'profile' / 'latest' / 'profile_metrics.json').read_text())
    assert [(s['line'], s['right_rad_s'], s['left_rad_s'], s['duration_s'])
            for s in profile['profile_segments']] == [
        (2, 7.0, 0.0, 8.0), (3, 2.0, 1.0, 10.0), (4, 6.0, 2.0, 10.0), (5, -4.0, -2.0, 10.0)]
    goal = json.loads((results / 'go_to_pose' / 'latest' / 'go_to_pose_metrics.json')
                      .read_text())
    assert goal['limits']['max_linear_speed_m_s'] == 1.2
    assert goal['limits']['position_tolerance_m'] == 0.05
    out = tmp_path / 'report'
    scenarios = ('pose_calculator', 'profile', 'go_to_pose')
    assert english_report(*(results / s / 'latest' for s in scenarios), '--out', out) == 0
    text = '\n'.join(pdf_text(out / 'report.pdf'))
    # the default gains and limits of go_to_pose, as its metrics record them
    assert 'k_α − k_ρ > 0 20 − 2 = 18 yes' in text
    assert 'Here v_max = 1.2 m/s, ω_max = 2 rad/s, φ̇_max = 12.3 rad/s.' in text
    assert 'taller2_profile.txt (4 segments, 38 s)' in text
    markdown = (out / 'report.md').read_text()
    for name in ('pose_calculator_trajectory.png', 'profile_error.png',
                 'go_to_pose_controller.png'):
        assert name + ')' in markdown


# -- point 2 described, point 4's gains justified ---------------------------------------------

def test_point_2_has_the_key_map_the_window_and_the_wheel_speeds_of_the_run(tmp_path):
    from handin_runs import teleop_run
    from p3dx_kinematics.teleop.commands import key_map_lines

    run = teleop_run(tmp_path / 'runs' / 'teleop' / '20261215-090000')
    out = tmp_path / 'report'
    assert english_report(run, '--out', out) == 0
    markdown = (out / 'report.md').read_text()
    # the very lines teleop_keyboard prints, for the run's timeouts
    assert '\n'.join(key_map_lines(0.6, 0.2)) in markdown
    # forward at the run's starting speed 0.5 m/s: both wheels at 0.5 / 0.0975 rad/s
    assert '| forward | w i Up | +0.500 | +0.000 | +5.128 | +5.128 |' in markdown
    # on the spot at omega_s = 0.5 / 0.5 = 1 rad/s: l omega_s / r = 0.165 / 0.0975
    assert '| turn left | a j Left | +0.000 | +1.000 | +1.692 | -1.692 |' in markdown
    assert 'speed:=0.8' in markdown and 'ros2 param set /teleop_keyboard speed 0.8' in markdown
    assert '](speed_window.png)' in markdown
    with Image.open(out / 'speed_window.png') as image:  # drawn now, by the window's code
        assert image.size[0] > 200 and image.size[1] > 200
    assert '| 0.50 | speed 0.60 m/s, turning 1.20 rad/s |' in markdown
    assert 'ended by the user (the driver quit teleop_keyboard)' in markdown


def test_a_run_with_its_own_gains_gets_a_sweep_around_them_and_no_chosen_line(tmp_path):
    run = go_to_pose_run(tmp_path / 'runs' / 'go_to_pose' / '20261215-100000_k3', k_rho=3.0,
                         k_alpha=20.0, k_beta=-3.0)
    out = tmp_path / 'report'
    assert main([str(run), '--out', str(out)]) == 0
    text = '\n'.join(pdf_text(out / 'report.pdf'))
    assert 'k_ρ = 3' in text and 'v = k_ρ ρ = 3ρ'.replace(' ', '') not in text
    assert 'Escogidas' not in text and 'k_ρ = 2,' not in text
    markdown = (out / 'report.md').read_text()
    # the run's own row first and highlighted, then the sets with one gain changed
    assert '| **3** | **20** | **-3** | **sí** | **sí** |' in markdown
    assert '| 1.5 | 20 | -3 | sí | sí |' in markdown
    assert '](sweep_20261215-100000_k3.png)' in markdown
    assert (out / 'sweep_20261215-100000_k3.png').stat().st_size > 0


def test_the_default_gains_are_justified_by_the_sweep_that_chose_them(tmp_path):
    run = go_to_pose_run(tmp_path / 'go_to_pose' / 'a', k_rho=2.0, k_alpha=20.0, k_beta=-3.0)
    assert main([str(run), '--out', str(tmp_path / 'report')]) == 0
    markdown = (tmp_path / 'report' / 'report.md').read_text()
    assert 'Escogidas: k_ρ = 2, k_α = 20, k_β = -3, las ganancias de esta ejecución.' \
        in markdown
    assert '| **2** | **20** | **-3** | **sí** |' in markdown  # the table, its row highlighted
    assert '](sweep_' not in markdown  # no sweep of its own
