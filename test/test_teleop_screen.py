"""The teleop screen: a status line that never wraps, with every other line above it."""

import io
import os
import pty
import subprocess
import sys

from p3dx_kinematics.teleop.screen import TeleopScreen
from terminal_model import TerminalModel

STATUS = 'running | set 0.50 m/s  1.00 rad/s | forward           v +0.50 w +0.00 | h keys'


def rendered(screen_output, columns=80, onlcr=True):
    terminal = TerminalModel(columns, onlcr)
    terminal.feed(screen_output)
    return terminal


def test_lines_go_above_the_status_line_and_it_is_redrawn_below_them():
    stream = io.StringIO()
    screen = TeleopScreen(stream, columns=80)
    screen.show_status('stopped')
    screen.write_lines(['first note', 'second note'])
    screen.show_status(STATUS)
    terminal = rendered(stream.getvalue())
    assert terminal.lines() == ['first note', 'second note', STATUS]
    assert terminal.cursor_line == STATUS


def test_a_status_line_wider_than_the_terminal_is_cut_one_column_short():
    stream = io.StringIO()
    screen = TeleopScreen(stream, columns=40)
    screen.show_status(STATUS)
    terminal = rendered(stream.getvalue(), columns=40)
    assert terminal.lines() == [STATUS[:39]] and not terminal.wrapped_rows


def test_end_leaves_the_status_and_moves_to_a_new_line():
    stream = io.StringIO()
    screen = TeleopScreen(stream, columns=80)
    screen.show_status(STATUS)
    screen.end()
    screen.write_lines(['after'])
    assert rendered(stream.getvalue()).lines() == [STATUS, 'after', '']


CHILD = r"""
import ctypes, os, sys
from p3dx_kinematics.teleop.screen import StderrThroughScreen, TeleopScreen
screen = TeleopScreen(sys.stdout, columns=80)
with StderrThroughScreen(screen) as route:
    screen.show_status('STATUS LINE')
    libc = ctypes.CDLL(None)
    libc.write(2, b'[INFO] from C\n', 14)   # as rcutils writes: below Python
    print('from python', file=sys.stderr)
    os.write(2, b'partial ')
    os.write(2, b'line\n')
    screen.show_status('STATUS AGAIN')
    print('active' if route.active else 'inactive', file=sys.stderr)
screen.end()
"""


def test_stderr_of_c_and_python_goes_above_the_status_line_in_a_terminal():
    master, slave = pty.openpty()
    process = subprocess.Popen([sys.executable, '-c', CHILD], stdin=slave, stdout=slave,
                               stderr=slave)
    os.close(slave)
    output = b''
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:
            break
        if not data:
            break
        output += data
    os.close(master)
    assert process.wait(timeout=30) == 0
    lines = rendered(output.decode(), onlcr=False).lines()
    assert lines == ['[INFO] from C', 'from python', 'partial line', 'active',
                     'STATUS AGAIN', ''], lines
