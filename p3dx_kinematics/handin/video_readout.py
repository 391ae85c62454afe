"""
The text of a run's video: its title, the numbers under the legend, the event line.

``Readout(run)`` says, for a sample of a SavedRun, what the info panel reads: the sim time,
x, y, theta, v and omega (measured, else commanded), a teleop run's speed setting, the
distance to the goal, the position error to the exact model (one value a line, as
``labels()``), and the scenario's event in force (a teleop run: the key, "key w:
forward"). ``video_title(run)`` is the figure's title. The drawing is
``handin.video_frames``. No matplotlib, no rclpy.
"""

import math
import textwrap

import numpy as np
from p3dx_kinematics.plots.figure_style import SCENARIO_NAMES
from p3dx_kinematics.runs.run_folder import COMMANDED_TWIST_COLUMNS, MEASURED_TWIST_COLUMNS, \
    POSITION_ERROR_COLUMN
from p3dx_kinematics.teleop.commands import is_speed_event, parse_speed_event

TITLE_WIDTH_CHARS = 110
NO_KEY_YET = 'no key pressed yet'


def video_title(run):
    """Return the two title lines: the scenario and run, then its parameters and motor model."""
    metrics = run.metrics
    name = SCENARIO_NAMES.get(run.scenario, run.scenario.replace('_', ' '))
    details = [str(metrics['title'])] if metrics.get('title') else []
    simulator = metrics.get('simulator')
    if isinstance(simulator, dict) and simulator.get('motor_model'):
        details.append(f'simulator motor model {simulator["motor_model"]}')
    elif not run.has_simulation:
        details.append('exact model, no simulator')
    lines = [f'{name}: replay of run {run.name}']
    if details:
        lines += textwrap.wrap(', '.join(details), TITLE_WIDTH_CHARS)
    return '\n'.join(lines[:3])


class Readout:
    """
    What the info panel of a run's video reads at each sample (see the module's text).

    ``goal`` is the run's goal ``(x [m], y [m], theta [rad])`` in I, or None; ``teleop``
    says whether the run is a teleop run (keys on the event line, the speed setting among
    the numbers).
    """

    def __init__(self, run):
        """Read the events, speed settings, goal, twist and error columns of ``run``."""
        self.run = run
        self.start_s = float(run.times_s[0])
        events = run.events
        self.teleop = run.scenario == 'teleop'
        # A teleop run: its keys in the event line, its speed settings among the numbers.
        self._events = [e for e in events if not (self.teleop and is_speed_event(e[1]))]
        self._speeds = [(t, parse_speed_event(label)[0]) for t, label in events
                        if self.teleop and is_speed_event(label)
                        and parse_speed_event(label) is not None]
        initial = run.metrics.get('initial_speed_m_s', run.metrics.get('speed_m_s'))
        self._initial_speed = float(initial) if isinstance(initial, (int, float)) else None
        goal = run.metrics.get('goal')
        self.goal = (tuple(float(v) for v in goal)
                     if isinstance(goal, (list, tuple)) and len(goal) == 3 else None)
        self._twist, self._twist_label = self._twist_columns()
        self._error = run.column(POSITION_ERROR_COLUMN) if run.has_simulation else None
        if self._error is not None and not np.isfinite(self._error).any():
            self._error = None

    def _twist_columns(self):
        """Return (v [m/s], omega [rad/s]) per sample and what they are, or (None, '')."""
        for (v_name, omega_name), label in ((MEASURED_TWIST_COLUMNS, 'measured'),
                                            (COMMANDED_TWIST_COLUMNS, 'commanded')):
            v, omega = self.run.column(v_name), self.run.column(omega_name)
            if np.isfinite(v).any():
                return np.column_stack((v, omega)), label
        return None, ''

    def labels(self):
        """Return the ``(name, unit)`` of each line of the numbers, top down."""
        duration_s = float(self.run.times_s[-1]) - self.start_s
        labels = [('t', f's of {duration_s:.2f} s sim time'), ('x, y', 'm (frame I)'),
                  ('theta', 'deg')]
        if self._twist is not None:
            labels += [('v', f'm/s ({self._twist_label})'), ('omega', 'rad/s')]
        if self.teleop and self._initial_speed is not None:
            labels.append(('speed set', 'm/s (keys + -, window)'))
        if self.goal is not None:
            labels.append(('to goal', 'm'))
        if self._error is not None:
            labels.append(('error', 'm (robot to exact model)'))
        return labels

    def event(self, time_s):
        """
        Return the label of the last event at or before ``time_s``, or ''.

        A teleop run's keys read as they were recorded ("key w: forward"), before the
        first one NO_KEY_YET.
        """
        current = [label for event_s, label in self._events if event_s <= time_s]
        if not current:
            return NO_KEY_YET if self.teleop else ''
        return current[-1]

    def speed_setting(self, time_s):
        """Return the teleop speed setting [m/s] in force at ``time_s`` (None: unknown)."""
        current = [speed for event_s, speed in self._speeds if event_s <= time_s]
        return current[-1] if current else self._initial_speed

    def values(self, time_s, index):
        """Return the numbers at ``time_s`` of sample ``index``, one a line (as ``labels()``)."""
        pose = self.run.robot_poses[index]
        known = bool(np.all(np.isfinite(pose)))
        lines = [f'{time_s - self.start_s:.2f}',
                 f'{pose[0]:+.2f}, {pose[1]:+.2f}' if known else '-',
                 f'{math.degrees(pose[2]):+.1f}' if known else '-']
        if self._twist is not None:
            lines += [f'{value:+.3f}' for value in self._twist[index]]
        if self.teleop and self._initial_speed is not None:
            lines.append(f'{self.speed_setting(time_s):.2f}')
        if self.goal is not None:
            lines.append(f'{math.hypot(self.goal[0] - pose[0], self.goal[1] - pose[1]):.3f}'
                         if known else '-')
        if self._error is not None:
            error = self._error[index]
            lines.append(f'{error:.3f}' if math.isfinite(error) else '-')
        return '\n'.join(lines)
