"""
The PyQt5 window of ``speed_gui``: speed slider and spin box, simulator buttons, e-stop.

Pure Qt, no ROS: the window only emits what the user asked for (``speed_requested``,
``sim_service_requested``, ``emergency_stop_requested``) and shows what it is told
(``show_speed``, ``set_target_available``, ``show_sim_state``, ``show_status``). The ROS
side lives in ``p3dx_kinematics.nodes.speed_gui``. Values shown by ``show_speed`` move the
controls without emitting ``speed_requested``, so a change made elsewhere never echoes back.
"""

import math

from PyQt5.QtCore import pyqtSignal, Qt
from PyQt5.QtWidgets import (
    QDoubleSpinBox, QFrame, QGridLayout, QGroupBox, QHBoxLayout, QLabel, QPushButton, QSlider,
    QVBoxLayout, QWidget)

SPEED_STEP_M_S = 0.05
SLIDER_UNITS_PER_M_S = 100
"""The slider counts centimetres per second: drag resolution 0.01 m/s, arrow keys 0.05."""
SIM_SERVICES = ('start', 'pause', 'stop', 'reset')
_SIM_BUTTON_TIPS = {
    'start': 'p3dx_sim/start: run the simulation',
    'pause': 'p3dx_sim/pause: freeze the simulation (sim time stands still)',
    'stop': 'p3dx_sim/stop: end this run; path_plotter saves it (Start begins a new run)',
    'reset': 'p3dx_sim/reset: robot back to initial_pose, sim time back to 0',
}
_STATE_COLOURS = {'running': '#1b7f3a', 'paused': '#b36b00', 'stopped': '#a61b1b'}
STATUS_LINES = 2
"""Lines of status text the window has room for from the start."""
STATUS_PADDING_PX = 10
"""The status panel's padding and frame [px], above and below its lines."""


class SpeedWindow(QWidget):
    """A small window in the spirit of rqt_robot_steering for the teleop ``speed``."""

    speed_requested = pyqtSignal(float)
    """The user chose a new speed [m/s]."""
    sim_service_requested = pyqtSignal(str)
    """The user pressed a simulator button: 'start', 'pause', 'stop' or 'reset'."""
    emergency_stop_requested = pyqtSignal()
    """The user pressed the emergency stop."""

    def __init__(self, top_speed_m_s, target_name='/teleop_keyboard', parent=None):
        """Build the controls for speeds in [0.05, ``top_speed_m_s``] m/s."""
        super().__init__(parent)
        self.setWindowTitle('P3-DX speed')
        self.target_name = target_name
        # Largest multiple of 0.01 m/s not above the top speed (1.20 for the P3-DX).
        self.max_speed_m_s = math.floor(top_speed_m_s * SLIDER_UNITS_PER_M_S + 1e-9) \
            / SLIDER_UNITS_PER_M_S
        self.min_speed_m_s = SPEED_STEP_M_S
        self._confirmed_speed = None

        self.target_label = QLabel()
        self.target_label.setWordWrap(True)

        self.slider = QSlider(Qt.Horizontal)
        self.slider.setRange(self._to_slider(self.min_speed_m_s),
                             self._to_slider(self.max_speed_m_s))
        self.slider.setSingleStep(self._to_slider(SPEED_STEP_M_S))
        self.slider.setPageStep(self._to_slider(0.1))
        self.slider.setTickPosition(QSlider.TicksBelow)
        self.slider.setTickInterval(self._to_slider(0.1))
        self.slider.setTracking(False)  # one request on release, not one per pixel
        self.slider.setMinimumWidth(260)
        self.slider.setToolTip('general speed [m/s]; the turning rate follows from it')

        self.spin_box = QDoubleSpinBox()
        self.spin_box.setRange(self.min_speed_m_s, self.max_speed_m_s)
        self.spin_box.setSingleStep(SPEED_STEP_M_S)
        self.spin_box.setDecimals(2)
        self.spin_box.setSuffix(' m/s')
        self.spin_box.setKeyboardTracking(False)  # typing "0.7" sends 0.7, not 0 then 0.7
        self.spin_box.setToolTip('general speed [m/s]')

        self.current_label = QLabel()
        font = self.current_label.font()
        font.setPointSize(font.pointSize() + 6)
        font.setBold(True)
        self.current_label.setFont(font)
        self.current_label.setAlignment(Qt.AlignCenter)

        self.sim_state_label = QLabel('Simulation: unknown')
        self.sim_buttons = {}
        for name in SIM_SERVICES:
            button = QPushButton(name.capitalize())
            button.setToolTip(_SIM_BUTTON_TIPS[name])
            button.clicked.connect(
                lambda _checked=False, n=name: self.sim_service_requested.emit(n))
            self.sim_buttons[name] = button

        self.emergency_button = QPushButton('EMERGENCY STOP')
        self.emergency_button.setToolTip('publish a zero twist on cmd_vel')
        self.emergency_button.setMinimumHeight(44)
        self.emergency_button.setStyleSheet(
            'QPushButton { background-color: #c62828; color: white; font-weight: bold;'
            ' border-radius: 4px; padding: 6px; }'
            'QPushButton:pressed { background-color: #8e0000; }')
        self.emergency_button.clicked.connect(self.emergency_stop_requested.emit)

        self.status_label = QLabel(' ')
        self.status_label.setWordWrap(True)
        self.status_label.setFrameShape(QFrame.StyledPanel)
        self.status_label.setStyleSheet('color: #444; padding: 3px;')
        # Room for two lines from the start ("p3dx_sim/start: ok (new run from initial_pose
        # at time 0)" wraps): the window keeps its layout when such a status comes.
        self.status_label.setMinimumHeight(
            STATUS_LINES * self.status_label.fontMetrics().lineSpacing() + STATUS_PADDING_PX)

        self._layout()
        self.slider.sliderMoved.connect(self._on_slider_moved)
        self.slider.valueChanged.connect(self._on_slider_changed)
        self.spin_box.valueChanged.connect(self._on_spin_box_changed)
        self.set_target_available(False)

    def _layout(self):
        speed_box = QGroupBox('Teleop speed')
        grid = QGridLayout(speed_box)
        grid.addWidget(self.target_label, 0, 0, 1, 3)
        grid.addWidget(QLabel(f'{self.min_speed_m_s:.2f}'), 1, 0)
        grid.addWidget(self.slider, 1, 1)
        grid.addWidget(QLabel(f'{self.max_speed_m_s:.2f}'), 1, 2)
        row = QHBoxLayout()
        row.addWidget(QLabel('Set:'))
        row.addWidget(self.spin_box)
        row.addStretch(1)
        row.addWidget(QLabel('Current:'))
        row.addWidget(self.current_label)
        grid.addLayout(row, 2, 0, 1, 3)

        sim_box = QGroupBox('Simulator')
        sim_layout = QVBoxLayout(sim_box)
        sim_layout.addWidget(self.sim_state_label)
        buttons = QHBoxLayout()
        for name in SIM_SERVICES:
            buttons.addWidget(self.sim_buttons[name])
        sim_layout.addLayout(buttons)

        layout = QVBoxLayout(self)
        layout.addWidget(speed_box)
        layout.addWidget(sim_box)
        layout.addWidget(self.emergency_button)
        layout.addWidget(self.status_label)

    # ---- told by the ROS side ---------------------------------------------------------

    def set_target_available(self, available, message=None):
        """Enable the speed controls when the target node is there; say why otherwise."""
        self.slider.setEnabled(available)
        self.spin_box.setEnabled(available)
        if available:
            self.target_label.setText(f'Target node: <b>{self.target_name}</b>')
        else:
            self.target_label.setText(
                message or f'<span style="color:#a61b1b">Waiting for <b>{self.target_name}</b>'
                           ': its parameter service is not available yet; the speed controls '
                           'come alive when it starts.</span>')
            self.current_label.setText('-- m/s')
            self._confirmed_speed = None

    @property
    def speed_controls_enabled(self):
        """Return whether the slider and spin box accept input."""
        return self.slider.isEnabled()

    @property
    def confirmed_speed(self):
        """Return the speed [m/s] last reported by the target node, or None."""
        return self._confirmed_speed

    def show_speed(self, speed_m_s):
        """Show the target node's speed and move the controls to it, without a request."""
        self._confirmed_speed = float(speed_m_s)
        self.current_label.setText(f'{speed_m_s:.2f} m/s')
        self._show_in_controls(speed_m_s)

    def show_sim_state(self, state):
        """Show the simulator's state ('running', 'paused', 'stopped')."""
        colour = _STATE_COLOURS.get(state, '#444')
        self.sim_state_label.setText(
            f'Simulation: <b><span style="color:{colour}">{state}</span></b>')

    def show_status(self, text):
        """Show the result of the last action; a longer one makes the window taller."""
        self.status_label.setText(text)
        self._fit_height()

    def _fit_height(self):
        """
        Grow the window to the height its content needs at its width, if it has less.

        A top-level window whose layout holds a word-wrapped label does not grow by itself
        when the label needs another line: the other rows would be squashed instead (the
        spin box cut to half its height).
        """
        layout = self.layout()
        layout.activate()
        needed = layout.totalHeightForWidth(self.width()) if layout.hasHeightForWidth() \
            else layout.totalSizeHint().height()
        if needed > self.height():
            self.resize(self.width(), needed)

    # ---- user input -------------------------------------------------------------------

    def _to_slider(self, speed_m_s):
        return int(round(speed_m_s * SLIDER_UNITS_PER_M_S))

    def _show_in_controls(self, speed_m_s):
        for widget, value in ((self.slider, self._to_slider(speed_m_s)),
                              (self.spin_box, speed_m_s)):
            blocked = widget.blockSignals(True)
            widget.setValue(value)
            widget.blockSignals(blocked)

    def _on_slider_moved(self, position):
        blocked = self.spin_box.blockSignals(True)
        self.spin_box.setValue(position / SLIDER_UNITS_PER_M_S)
        self.spin_box.blockSignals(blocked)

    def _on_slider_changed(self, position):
        speed = position / SLIDER_UNITS_PER_M_S
        self._show_in_controls(speed)
        self.speed_requested.emit(speed)

    def _on_spin_box_changed(self, speed):
        self._show_in_controls(speed)
        self.speed_requested.emit(round(speed, 2))
