"""The Qt window probe: a broken display becomes one line, never an abort."""

from p3dx_kinematics.gui import qt_display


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
