"""One folder per run: names, the latest link, no overwrite, refused run names."""

import time

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.runs.folders import check_run_name, latest_run_folder, RunFolders
import pytest

NOON = time.struct_time((2026, 12, 15, 12, 0, 5, 1, 349, 0))


def test_each_run_gets_its_own_folder_named_by_time_and_run_name(tmp_path):
    folders = RunFolders(tmp_path, 'profile', 'gains_a', clock=lambda: NOON)
    first = folders.folder(0)
    assert first == tmp_path / 'profile' / '20261215-120005_gains_a' and first.is_dir()
    assert folders.folder(0) == first  # the same run saved again: the same folder
    second = folders.folder(1)  # a second run in the same second
    assert second.name == '20261215-120005_gains_a-2'
    # Another process starting at the same second cannot take those names either.
    other = RunFolders(tmp_path, 'profile', 'gains_a', clock=lambda: NOON).folder(0)
    assert other.name == '20261215-120005_gains_a-3'


def test_latest_points_at_the_newest_folder_and_is_replaced(tmp_path):
    folders = RunFolders(tmp_path, 'go_to_pose', clock=lambda: NOON)
    assert latest_run_folder(tmp_path, 'go_to_pose') is None
    first = folders.folder('a')
    folders.point_latest(first)
    assert latest_run_folder(tmp_path, 'go_to_pose') == first.resolve()
    second = folders.folder('b')
    folders.point_latest(second)
    link = tmp_path / 'go_to_pose' / 'latest'
    assert link.is_symlink() and str(link.readlink()) == second.name  # relative
    assert latest_run_folder(tmp_path, 'go_to_pose') == second.resolve()
    assert sorted(p.name for p in (tmp_path / 'go_to_pose').iterdir()) == [
        '20261215-120005', '20261215-120005-2', 'latest']


@pytest.mark.parametrize('name', ['../up', 'a b', '-lead', 'x' * 65, 'tab\there', 'ñ'])
def test_unsafe_run_names_are_refused(name):
    with pytest.raises(InputError, match='run_name'):
        check_run_name(name)


def test_an_unwritable_results_dir_is_an_input_error_naming_it(tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('')
    with pytest.raises(InputError, match='file'):
        RunFolders(blocker, 'profile').folder(0)


def test_the_newest_saved_run_is_found_by_the_time_in_its_name_own_names_included(tmp_path):
    from p3dx_kinematics.runs.folders import newest_run_folder, run_folders

    scenario = tmp_path / 'go_to_pose'
    for name in ('20261215-100000', '20261215-100000-2', '20261215-120000_gains_b',
                 '20261215-110000_k3', 'not-a-run-yet'):
        (scenario / name).mkdir(parents=True)
        if name != 'not-a-run-yet':  # a folder without its metrics is no saved run
            (scenario / name / 'go_to_pose_metrics.json').write_text('{}')
    (scenario / 'latest').symlink_to('20261215-100000')
    assert [path.name for path in run_folders(tmp_path, 'go_to_pose')] == [
        '20261215-100000', '20261215-100000-2', '20261215-110000_k3',
        '20261215-120000_gains_b']
    assert newest_run_folder(tmp_path, 'go_to_pose').name == '20261215-120000_gains_b'
    assert newest_run_folder(tmp_path, 'profile') is None
