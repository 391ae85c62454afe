"""make report: the report of the newest run of each scenario, only missing runs made."""

import json

from handin_runs import go_to_pose_run, profile_run, teleop_run
from p3dx_kinematics.apps import workshop_report
from pypdf import PdfReader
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
    text = PdfReader(out / 'report.pdf').pages[0].extract_text()
    assert '../go_to_pose/a' in text and '../profile/b' in text


def test_a_folder_that_is_no_run_is_one_line_and_exit_2(tmp_path, capsys):
    assert workshop_report.main(['--runs', str(tmp_path / 'nowhere')]) == 2
    assert capsys.readouterr().err.count('\n') == 1
