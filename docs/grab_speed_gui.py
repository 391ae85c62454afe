"""
Save a picture of the speed GUI window for the README: ``grab_speed_gui.py OUT.png``.

Run by ``make docs``: the real SpeedWindow in the state it shows while connected to a
running teleop_keyboard (speed 0.50 m/s, sim running), drawn offscreen without ROS by
``p3dx_kinematics.gui.window_picture``, the same picture the report shows for point 2.
"""

from pathlib import Path
import sys

from p3dx_kinematics.gui.window_picture import speed_window_png

SHOWN_SPEED_M_S = 0.5


def main(argv):
    """Render the window and save it to ``argv[1]``; return the exit code."""
    if len(argv) != 2:
        print('usage: grab_speed_gui.py OUT.png', file=sys.stderr)
        return 2
    Path(argv[1]).write_bytes(speed_window_png(SHOWN_SPEED_M_S))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
