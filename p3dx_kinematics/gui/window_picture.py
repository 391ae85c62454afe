"""
A picture of the speed window, drawn offscreen by the real widget: for the report and docs.

``speed_window_png(speed_m_s)`` builds ``SpeedWindow`` in the state it shows while
connected to a running teleop_keyboard at that speed, with the simulation running, and
returns it as PNG bytes. No window ever appears: when this process has no QApplication
yet, the one made here uses Qt's ``offscreen`` platform (no display, no X libraries
needed). No ROS.
"""

import os

SHOWN_SIM_STATE = 'running'


class WindowPictureError(RuntimeError):
    """Qt could not draw the window here (PyQt5 missing or its platform failed)."""


def speed_window_png(speed_m_s, top_speed_m_s=None):
    """
    Return the PNG bytes of the speed window showing ``speed_m_s`` [m/s].

    ``top_speed_m_s`` is the slider's top (default: the P3-DX's, as speed_gui uses).
    Raises WindowPictureError when Qt cannot draw here.
    """
    try:
        from PyQt5.QtCore import qInstallMessageHandler, QBuffer, QIODevice
        from PyQt5.QtWidgets import QApplication
        from p3dx_kinematics.gui.speed_window import SpeedWindow
        from p3dx_kinematics.teleop.commands import top_speed_m_s as p3dx_top_speed
    except ImportError as error:
        raise WindowPictureError(f'PyQt5 is not available ({error})') from None
    # Qt's notes about the offscreen platform (no XDG_RUNTIME_DIR, no size hints) are not
    # the user's concern: silenced while the picture is drawn.
    previous_handler = qInstallMessageHandler(lambda *_message: None)
    application = QApplication.instance()
    if application is None:
        os.environ['QT_QPA_PLATFORM'] = 'offscreen'
        application = QApplication(['p3dx_window_picture'])
    window = SpeedWindow(top_speed_m_s or p3dx_top_speed())
    try:
        window.set_target_available(True)
        window.show_speed(speed_m_s)
        window.show_sim_state(SHOWN_SIM_STATE)
        window.show_status(f'{window.target_name} speed set to {speed_m_s:.2f} m/s')
        window.show()
        application.processEvents()
        buffer = QBuffer()
        buffer.open(QIODevice.WriteOnly)
        if not window.grab().save(buffer, 'PNG'):
            raise WindowPictureError('Qt could not encode the window as PNG')
        return bytes(buffer.data())
    finally:
        window.close()
        window.deleteLater()
        application.processEvents()
        qInstallMessageHandler(previous_handler)
