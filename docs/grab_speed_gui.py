"""
Save a picture of the speed GUI window for the README: ``grab_speed_gui.py OUT.png``.

Run by ``make docs`` with ``QT_QPA_PLATFORM=offscreen``: it renders the real SpeedWindow in
the state it shows while connected to a running teleop_keyboard (speed 0.50 m/s, sim
running), without ROS.
"""

import sys

from p3dx_kinematics.gui.speed_window import SpeedWindow
from p3dx_kinematics.teleop.commands import top_speed_m_s
from PyQt5.QtWidgets import QApplication

SHOWN_SPEED_M_S = 0.5


def main(argv):
    """Render the window and save it to ``argv[1]``; return the exit code."""
    if len(argv) != 2:
        print('usage: grab_speed_gui.py OUT.png', file=sys.stderr)
        return 2
    application = QApplication(argv[:1])
    window = SpeedWindow(top_speed_m_s())
    window.set_target_available(True)
    window.show_speed(SHOWN_SPEED_M_S)
    window.show_sim_state('running')
    window.show_status(f'{window.target_name} speed set to {SHOWN_SPEED_M_S:.2f} m/s')
    window.show()
    application.processEvents()
    return 0 if window.grab().save(argv[1]) else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv))
