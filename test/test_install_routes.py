"""
Where the console scripts land, for pip and for colcon.

``venv/bin`` after ``pip install -e .``, with any pip; ``lib/p3dx_kinematics/`` after
``colcon build`` (where ``ros2 run`` looks), symlinked or not.
"""

import os
from pathlib import Path
import re
import subprocess
import sys
import sysconfig

import pytest

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
pytestmark = pytest.mark.e2e


def console_scripts():
    """Return the console-script names of setup.py."""
    return sorted(re.findall(r"'(\w+) = [\w.]+:\w+'", (ROOT / 'setup.py').read_text()))


def run(command, **kwargs):
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, **kwargs)
    assert done.returncode == 0, f'{command}:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}'
    return done


def test_python_311s_own_pip_installs_the_scripts_into_the_venv_bin(tmp_path):
    # The base interpreter's ensurepip pip (23.2.1 for Python 3.11), not upgraded, beside
    # setuptools and wheel (this suite's pinned ones, seen through a .pth file: no network
    # needed): the combination that runs the legacy `setup.py develop` when a project has
    # no pyproject.toml.
    base_python = Path(sys.base_prefix) / 'bin' / f'python{sys.version_info[0]}'
    venv = tmp_path / 'venv'
    run([str(base_python), '-m', 'venv', str(venv)])
    python = str(venv / 'bin' / 'python')
    new_site = run([python, '-c', 'import sysconfig; print(sysconfig.get_paths()["purelib"])'])
    (Path(new_site.stdout.strip()) / 'suite_packages.pth').write_text(
        sysconfig.get_paths()['purelib'] + '\n')
    print(run([python, '-m', 'pip', '--version']).stdout)
    # The venv's own setuptools (ensurepip's) would come first: the pinned one instead.
    run([python, '-m', 'pip', 'uninstall', '--quiet', '--yes', 'setuptools'])
    versions = run([python, '-c', 'import setuptools, wheel; '
                    'print(setuptools.__version__, wheel.__version__)']).stdout.split()
    pins = dict(line.split('==') for line in (ROOT / 'requirements.txt').read_text()
                .splitlines() if line.startswith(('setuptools==', 'wheel==')))
    assert versions == [pins['setuptools'], pins['wheel']]
    run([python, '-m', 'pip', 'install', '--quiet', '--no-deps', '--no-build-isolation',
         '--no-index', '-e', str(ROOT)], cwd=tmp_path)
    for name in console_scripts():
        assert os.access(venv / 'bin' / name, os.X_OK), name
    assert not (venv / 'lib' / 'p3dx_kinematics').exists()
    # The script runs (the imports come from this suite's packages, through the .pth).
    assert 'pose_calculator' in run([str(venv / 'bin' / 'pose_calculator'), '--help']).stdout


@pytest.mark.parametrize('symlink', [False, True], ids=['install', 'symlink-install'])
def test_colcon_build_installs_the_scripts_where_ros2_run_finds_them(tmp_path, symlink):
    if not (BIN / 'colcon').exists():
        pytest.skip('colcon is not installed in this venv (requirements.txt has it)')
    run([str(BIN / 'colcon'), 'build', '--base-paths', str(ROOT), '--build-base',
         str(tmp_path / 'build'), '--install-base', str(tmp_path / 'install'),
         *(['--symlink-install'] if symlink else [])], cwd=tmp_path,
        env=dict(os.environ, PATH=f'{BIN}{os.pathsep}{os.environ["PATH"]}'))
    prefix = tmp_path / 'install' / 'p3dx_kinematics'
    for name in console_scripts():
        assert os.access(prefix / 'lib' / 'p3dx_kinematics' / name, os.X_OK), name
    assert not (prefix / 'bin').exists()
