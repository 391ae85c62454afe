"""
Can Qt open a window here? Asked before any window is made, in a child process.

Qt aborts the whole process (SIGABRT, no Python exception) when its platform plugin
cannot load, e.g. ``xcb`` without its system libraries, or an unreachable ``DISPLAY``.
An abort would leave the terminal in raw mode and the results unsaved, so the nodes ask
a throw-away interpreter first and turn a failure into one clear line.
"""

import functools
import os
import subprocess
import sys

PROBE_SOURCE = 'from PyQt5.QtWidgets import QApplication; QApplication([])'
PROBE_TIMEOUT_S = 20.0
XCB_LIBRARIES_HINT = (
    "on Debian/Ubuntu install the libraries of Qt's xcb plugin: sudo apt install "
    'libxcb-icccm4 libxcb-keysyms1 libxcb-xinerama0 libxcb-image0 libxcb-render-util0 '
    'libxkbcommon-x11-0')


def display_available(environ=None):
    """
    Return whether a graphical display is configured (DISPLAY or WAYLAND_DISPLAY).

    ``environ`` is the environment to look in, ``os.environ`` by default. Launch files ask
    this for their ``show`` default, so this module imports no Qt.
    """
    environ = os.environ if environ is None else environ
    return bool(environ.get('DISPLAY') or environ.get('WAYLAND_DISPLAY'))


@functools.lru_cache(maxsize=None)
def qt_window_problem():
    """
    Return None when Qt can open a window in this environment, else a one-line reason.

    ``QT_QPA_PLATFORM=offscreen`` always works (windows nobody sees, as in the tests).
    Otherwise a child interpreter creates a QApplication; the answer is cached for the
    life of the process.
    """
    platform = os.environ.get('QT_QPA_PLATFORM', '')
    if platform == 'offscreen':
        return None
    if not (display_available() or platform):
        return 'there is no display (DISPLAY and WAYLAND_DISPLAY are not set)'
    try:
        probe = subprocess.run([sys.executable, '-c', PROBE_SOURCE], capture_output=True,
                               text=True, timeout=PROBE_TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        return (f'Qt did not open a window within {PROBE_TIMEOUT_S:g} s (is display '
                f'{os.environ.get("DISPLAY", "")!r} reachable?)')
    if probe.returncode == 0:
        return None
    lines = [line.strip() for line in probe.stderr.splitlines() if line.strip()]
    reason = next((line for line in lines if 'plugin' in line or 'display' in line),
                  lines[0] if lines else f'exit code {probe.returncode}')
    return f'Qt cannot open a window: {reason} ({XCB_LIBRARIES_HINT})'
