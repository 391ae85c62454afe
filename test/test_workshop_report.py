"""make report: the report of the newest run of each scenario, only missing runs made."""

import re

from handin_runs import go_to_pose_run, profile_run, teleop_run
from optional_imports import pypdf
from p3dx_kinematics.apps import workshop_report
import pytest


def test_the_newest_run_of_each_scenario_is_shown_and_only_the_missing_are_made(tmp_path):
    profile_run(tmp_path / 'profile' / '20261215-090000')
    mine = profile_run(tmp_path / 'profile' / '20261215-093000_mine')
    teleop = teleop_run(tmp_path / 'teleop' / '20261215-080000')
    runs, missing = workshop_report.choose_runs(tmp_path, fresh=False)
    assert runs == {'profile': mine, 'teleop': teleop}
    assert missing == ['pose_calculator', 'go_to_pose']  # teleop is never run by make
    runs, missing = workshop_report.choose_runs(tmp_path, fresh=True)
    assert missing == ['pose_calculator', 'profile', 'go_to_pose'] and 'teleop' in runs


def test_runs_named_are_the_ones_reported(tmp_path, capsys):
    one = go_to_pose_run(tmp_path / 'go_to_pose' / 'a')
    other = profile_run(tmp_path / 'profile' / 'b')
    for folder in (one, other):
        (folder / 'run.mp4').write_bytes(b'a video already')  # none to render
    out = tmp_path / 'report'
    assert workshop_report.main(['--results', str(tmp_path), '--out', str(out),
                                 '--runs', f'{one} {other}', '--lang', 'en']) == 0
    assert 'make report: the runs given' in capsys.readouterr().out
    text = pypdf().PdfReader(out / 'report.pdf').pages[0].extract_text()
    assert '../go_to_pose/a' in text and '../profile/b' in text


def test_a_folder_that_is_no_run_is_one_line_and_exit_2(tmp_path, capsys):
    assert workshop_report.main(['--runs', str(tmp_path / 'nowhere')]) == 2
    assert capsys.readouterr().err.count('\n') == 1


class ShortDrive:
    """The keys of a short drive: Up held, '+' once, Up again, then Ctrl-C (quit)."""

    def __init__(self):
        self.polls = 0

    def poll(self):
        from p3dx_kinematics.teleop.keys import KEY_CTRL_C, KEY_UP

        self.polls += 1
        if self.polls == 40:
            return ['+']
        return [KEY_UP] if self.polls <= 80 else [KEY_CTRL_C]


STUDENTS_YAML = """\
title: Taller 2 del grupo 4
course: Robótica móvil 2026-1
authors: [Ana Pérez, Luis Gómez]
group: '4'
"""


@pytest.mark.e2e
def test_make_report_after_a_students_own_runs_is_their_spanish_report(tmp_path):
    from p3dx_kinematics.apps import p3dx_demo
    from p3dx_kinematics.teleop.commands import key_map_lines
    from test_report_language import english_headings, pdf_lines

    results = tmp_path / 'results'
    own = ['show:=false', f'results_dir:={results}']
    assert p3dx_demo.main(['p3dx_demo', 'teleop', *own], key_source=ShortDrive()) == 0
    profile = tmp_path / 'mine.txt'
    profile.write_text('2\n6 6 2   # straight\n3 -3 1  # on the spot\n')
    assert p3dx_demo.main(['p3dx_demo', 'profile', f'profile:={profile}',
                           'real_time_factor:=0', *own]) == 0
    assert p3dx_demo.main(['p3dx_demo', 'go_to_pose', 'real_time_factor:=0', *own,
                           '--ros-args', '-p', 'k_rho:=3.0']) == 0
    (results / 'report.yaml').write_text(STUDENTS_YAML)

    assert workshop_report.main(['--results', str(results)]) == 0
    # point 1 had no run: made; every run shown got its video
    shown = [next((results / s).glob('2*')) for s in
             ('pose_calculator', 'teleop', 'profile', 'go_to_pose')]
    assert all((folder / 'run.mp4').stat().st_size > 0 for folder in shown)
    pdf = results / 'report' / 'report.pdf'
    lines = pdf_lines(pdf)
    text = '\n'.join(lines)
    first = pypdf().PdfReader(pdf).pages[0].extract_text()
    for field in ('Taller 2 del grupo 4', 'Curso: Robótica móvil 2026-1',
                  'Autores: Ana Pérez, Luis Gómez', 'Grupo: 4'):
        assert field in first
    assert all(f'../{f.parent.name}/{f.name}' in first for f in shown)
    for line in key_map_lines(0.6, 0.2):  # the key map, as teleop prints it
        assert line.strip() in text
    assert 'terminada por el usuario' in text
    assert 'mine.txt (2 segmentos, 3 s)' in text
    assert 'k_ρ = 3' in text
    markdown = (results / 'report' / 'report.md').read_text()
    assert r'v = k_\rho\,\rho = 3\,\rho' in markdown  # the law with this run's gain
    assert not re.search(r'k_ρ = 2(?![\d.])', text)  # no claim of the default for this run
    assert 'Escogidas' not in text
    assert '/tmp' not in text and str(tmp_path) not in text
    headings = english_headings(shown, results / 'report')
    assert not headings & set(lines)

    assert workshop_report.main(['--results', str(results), '--lang', 'en']) == 0
    english = set(pdf_lines(pdf))
    assert {'Introduction', 'The driving interface', 'Conclusions'} <= english
