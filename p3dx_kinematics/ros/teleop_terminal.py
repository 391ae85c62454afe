"""
Whether the terminal a launch gives teleop_keyboard can be had here: ``teleop_terminal_problem``.

teleop.launch.py starts teleop_keyboard with a ``prefix`` (default ``xterm -e``): a terminal
program that must be installed and, for one that opens a window, a display. Checked before
the launch starts anything (``launch_support``), so that a missing xterm is one line, not a
traceback and a run without a keyboard. No ``launch`` import: the check is tested without it.
"""

import os
import shutil

from p3dx_kinematics.gui.qt_display import display_available

X_TERMINALS = ('xterm', 'gnome-terminal', 'konsole', 'x-terminal-emulator', 'xfce4-terminal',
               'terminator', 'urxvt', 'kitty', 'alacritty')
"""Terminal programs that open a window, so that they need a display."""


def teleop_terminal_problem(prefix, environ=None):
    """
    Return why ``prefix`` cannot give teleop_keyboard a terminal here, or None if it can.

    The program it names must be installed, and a terminal that opens a window needs a
    display (``DISPLAY`` or ``WAYLAND_DISPLAY`` in ``environ``, default ``os.environ``).
    """
    environ = os.environ if environ is None else environ
    words = prefix.split()
    if not words:
        return None
    program = os.path.basename(words[0])
    instead = ('; or launch with teleop:=false and drive from a second terminal: ros2 run '
               'p3dx_kinematics teleop_keyboard')
    if shutil.which(words[0], path=environ.get('PATH')) is None:
        hint = ' (on Ubuntu: sudo apt install xterm)' if program == 'xterm' else ''
        return (f"prefix:='{prefix}': {words[0]} is not installed{hint}, so teleop_keyboard "
                f'would have no terminal{instead}')
    if program in X_TERMINALS and not display_available(environ):
        return (f"prefix:='{prefix}': {program} opens a window, and there is no display "
                f'(DISPLAY and WAYLAND_DISPLAY are not set){instead}')
    return None
