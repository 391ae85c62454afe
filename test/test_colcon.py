"""
``colcon build`` and ``colcon test`` of the package in a throw-away workspace, as a ROS user.

The workspace is built from this checkout with the venv's colcon; ``colcon test`` then runs
pytest as on a ROS install, with launch_testing's pytest plugin loaded, and without the
pip-only test readers (pypdf, imageio-ffmpeg, mcap, mcap-ros2-support: a ``sitecustomize``
makes them impossible to import, as if they were not installed). Two runs: every test module
must be collected without an error, and a fast subset must pass, its tests of the missing
readers skipped with their reason. The whole suite inside colcon would double the suite's
time for nothing new: the other tests run in the suite itself.
"""

import os
from pathlib import Path
import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
PACKAGE = 'p3dx_kinematics'
pytestmark = pytest.mark.e2e

NOT_INSTALLED = ('pypdf', 'imageio_ffmpeg', 'mcap', 'mcap_ros2')
SITECUSTOMIZE = f'''"""A ROS install without the pip-only test readers: they cannot be imported."""
import sys


class NotInstalled:
    """Find nothing for {NOT_INSTALLED}: an import of them fails as if they were missing."""

    @staticmethod
    def find_spec(name, path=None, target=None):
        if name.split('.')[0] in {NOT_INSTALLED!r}:
            raise ModuleNotFoundError(f'No module named {{name!r}}', name=name)
        return None


sys.meta_path.insert(0, NotInstalled)
'''
# Fast tests that use the missing readers (they must skip) and some that need none.
FAST_SUBSET = ('test/test_bag_writer.py', 'test/test_run_folder_format.py',
               'test/test_package_xml.py', 'test/test_kinematics_core.py')


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Yield ``(workspace, environment)`` of the package built with colcon."""
    if not (BIN / 'colcon').exists():
        pytest.skip('colcon is not installed in this venv (requirements.txt has it)')
    folder = tmp_path_factory.mktemp('colcon_test_ws')
    (folder / 'not_installed').mkdir()
    (folder / 'not_installed' / 'sitecustomize.py').write_text(SITECUSTOMIZE)
    environment = dict(os.environ, PATH=f'{BIN}{os.pathsep}{os.environ["PATH"]}',
                       PYTHONPATH=str(folder / 'not_installed'))
    colcon(folder, environment, 'build')
    yield folder, environment


def colcon(folder, environment, verb, *arguments):
    """Run ``colcon VERB`` on this checkout in ``folder``; return its output (it must succeed)."""
    done = subprocess.run(
        [str(BIN / 'colcon'), verb, '--base-paths', str(ROOT), '--build-base',
         str(folder / 'build'), '--install-base', str(folder / 'install'),
         '--event-handlers', 'console_direct+', *arguments],
        cwd=folder, env=environment, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-4000:]
    return done.stdout


def test_the_readers_are_missing_in_the_workspace_environment(workspace):
    _, environment = workspace
    done = subprocess.run([sys.executable, '-c', 'import pypdf'], env=environment,
                          capture_output=True, text=True, timeout=60)
    assert "No module named 'pypdf'" in done.stderr


def test_colcon_test_collects_every_test_module_without_an_error(workspace):
    folder, environment = workspace
    out = colcon(folder, environment, 'test', '--packages-select', PACKAGE,
                 '--pytest-args', '--collect-only', '-q')
    collected = re.search(r'^(\d+) tests collected', out, re.M)
    assert collected, out[-3000:]
    assert 'error' not in collected.group(0)
    assert int(collected.group(1)) > 700


def test_colcon_test_of_a_fast_subset_is_green_with_the_readers_tests_skipped(workspace):
    folder, environment = workspace
    colcon(folder, environment, 'test', '--packages-select', PACKAGE,
           '--pytest-args', *FAST_SUBSET)
    result = subprocess.run(
        [str(BIN / 'colcon'), 'test-result', '--test-result-base', str(folder / 'build'),
         '--verbose'], cwd=folder, env=environment, capture_output=True, text=True,
        timeout=120)
    assert result.returncode == 0, result.stdout[-3000:]
    summary = re.search(r'(\d+) tests, (\d+) errors, (\d+) failures, (\d+) skipped',
                        result.stdout)
    assert summary, result.stdout
    tests, errors, failures, skipped = map(int, summary.groups())
    assert (errors, failures) == (0, 0) and tests > 50
    cases = ElementTree.parse(folder / 'build' / PACKAGE / 'pytest.xml').getroot().iter(
        'testcase')
    reasons = {(case.get('classname'), case.get('name')): skip.get('message')
               for case in cases for skip in case.iter('skipped')}
    assert skipped == len(reasons) > 0
    assert all('pip install' in reason for reason in reasons.values()), reasons
    assert {module.rsplit('.', 1)[-1] for module, _ in reasons} == {'test_bag_writer'}
