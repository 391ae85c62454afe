"""The Qt window probe: a broken display becomes one line, never an abort; no Qt to ask."""

from pathlib import Path
import subprocess
import sys

from p3dx_kinematics.gui import qt_display
import pytest


def probe(monkeypatch, **environment):
    for name in ('DISPLAY', 'WAYLAND_DISPLAY', 'QT_QPA_PLATFORM'):
        monkeypatch.delenv(name, raising=False)
    for name, value in environment.items():
        monkeypatch.setenv(name, value)
    qt_display.qt_window_problem.cache_clear()
    try:
        return qt_display.qt_window_problem()
    finally:
        qt_display.qt_window_problem.cache_clear()


def test_offscreen_qt_always_works(monkeypatch):
    assert probe(monkeypatch, QT_QPA_PLATFORM='offscreen') is None


def test_no_display_is_named(monkeypatch):
    assert 'no display' in probe(monkeypatch)


def test_an_unreachable_display_is_reported_not_aborted(monkeypatch):
    problem = probe(monkeypatch, DISPLAY=':97531')
    assert problem.startswith('Qt cannot open a window: ')
    assert 'apt install' in problem


def test_a_display_is_either_variable_in_the_environment_given():
    assert qt_display.display_available({'DISPLAY': ':0'})
    assert qt_display.display_available({'WAYLAND_DISPLAY': 'wayland-0'})
    assert not qt_display.display_available({'DISPLAY': '', 'QT_QPA_PLATFORM': 'offscreen'})


def test_the_launch_files_build_their_description_without_importing_qt():
    # They ask display_available for their show default: loading one must stay fast and
    # work where Qt cannot start, so neither they nor launch_support may import Qt.
    pytest.importorskip('launch_ros', reason='the launch files need launch_ros: the ros2 CLI '
                                             'kit (make test installs it) or a ROS install')
    launch_files = sorted((Path(__file__).resolve().parent.parent / 'launch').glob('*.py'))
    script = ('import runpy, sys\n'
              f'for path in {[str(path) for path in launch_files]!r}:\n'
              '    runpy.run_path(path)["generate_launch_description"]()\n'
              'print(sorted(name for name in sys.modules if name.startswith("PyQt5")))\n')
    done = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                          timeout=60, check=False)
    assert (done.returncode, done.stdout.strip()) == (0, '[]'), done.stderr
