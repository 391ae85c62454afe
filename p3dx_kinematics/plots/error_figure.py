"""
The error figure of a run: position and heading error of the simulated robot over sim time.

Against the exact model, with the distance to the goal (go_to_pose) or the commanded and
measured wheel speeds (profile) in a third panel. ``ErrorPlot`` is built once and updated
with ``set_data``, for the final PNG and the live window alike. No rclpy here.
"""

import math

import numpy as np
from p3dx_kinematics.plots.figure_style import (
    EVENT_COLOUR, figure_title, floor_span, GOAL_COLOUR, keep_band_free, marked_events,
    MIN_DISTANCE_SPAN_M, MIN_HEADING_SPAN_DEG, MIN_POSITION_SPAN_M, new_figure,
    outside_view, SIM_COLOUR, SUMMARY_BAND, widen_axis)


class ErrorPlot:
    """
    Position error [m] and heading error [deg] of the simulated robot over sim time [s].

    With ``with_goal`` a third panel shows the distance [m] to the goal. The position panel
    carries a box with the final, max and RMS position error.
    """

    def __init__(self, figure=None, with_goal=False, with_wheels=False):
        """Build the panels on ``figure`` (a new 8 x 6 in figure by default)."""
        self.figure = figure if figure is not None else new_figure()
        self.with_goal = bool(with_goal)
        self.with_wheels = bool(with_wheels)
        rows = 2 + self.with_goal + self.with_wheels
        self.axes = self.figure.subplots(rows, 1, sharex=True, squeeze=True)
        position_ax, heading_ax = self.axes[0], self.axes[1]
        self.position_line, = position_ax.plot([], [], '-', color=SIM_COLOUR, linewidth=1.6)
        position_ax.set_ylabel('position error [m]')
        self.heading_line, = heading_ax.plot([], [], '-', color='tab:purple', linewidth=1.6)
        heading_ax.set_ylabel('heading error [deg]')
        heading_ax.axhline(0.0, color='black', linewidth=0.7, alpha=0.6)
        self.goal_line = None
        if self.with_goal:
            goal_ax = self.axes[2]
            self.goal_line, = goal_ax.plot([], [], '-', color=GOAL_COLOUR, linewidth=1.6)
            goal_ax.set_ylabel('distance to goal [m]')
        self.wheel_lines = {}
        if self.with_wheels:
            wheel_ax = self.axes[-1]
            for side, colour in (('left', 'tab:green'), ('right', 'tab:red')):
                self.wheel_lines[f'{side}_cmd'], = wheel_ax.plot(
                    [], [], '--', color='black', linewidth=0.9, drawstyle='steps-post')
                self.wheel_lines[side], = wheel_ax.plot(
                    [], [], '-', color=colour, linewidth=1.5, label=f'{side} wheel')
            self.wheel_lines['left_cmd'].set_label('commanded')
            wheel_ax.set_ylabel('wheel speed [rad/s]')
            wheel_ax.legend(loc='best', fontsize=8, ncol=3, framealpha=0.85)
        for ax in self.axes:
            ax.grid(True, alpha=0.4)
        self.axes[-1].set_xlabel('simulation time [s]')
        self.summary = position_ax.text(
            0.01, 0.95, '', transform=position_ax.transAxes, va='top', ha='left', fontsize=9,
            bbox={'boxstyle': 'round', 'facecolor': 'white', 'alpha': 0.85,
                  'edgecolor': '0.7'})
        self._event_artists = []
        self._events_key = None
        self._title = None

    def _update_events(self, recording):
        """Draw a numbered vertical line at each event (the trajectory figure's numbers)."""
        events = marked_events(recording.events)
        key = tuple(events)
        if key == self._events_key:
            return
        self._events_key = key
        for artist in self._event_artists:
            artist.remove()
        self._event_artists = []
        for number, (time_s, _) in enumerate(events, start=1):
            for ax in self.axes:
                self._event_artists.append(ax.axvline(
                    time_s, color=EVENT_COLOUR, linewidth=0.9, linestyle=':', zorder=1))
            self._event_artists.append(self.axes[0].annotate(
                str(number), (time_s, 1.0), xycoords=('data', 'axes fraction'),
                xytext=(0, 2), textcoords='offset points', ha='center', va='bottom',
                fontsize=8, color='white', weight='bold',
                bbox={'boxstyle': 'circle,pad=0.2', 'facecolor': EVENT_COLOUR,
                      'edgecolor': 'none'}))

    def update(self, recording, rescale=True):
        """
        Show the errors of ``recording`` (a RunRecording) against its exact model.

        With ``rescale`` false the view limits stay (the live window rescales itself).
        """
        times = recording.sim.times_s
        position, heading = recording.errors()
        self.position_line.set_data(times, position)
        self.heading_line.set_data(times, np.degrees(heading))
        if self.goal_line is not None:
            self.goal_line.set_data(times, recording.distance_to_goal_m())
        if self.with_wheels:
            measured = recording.wheel_speeds.at(times)
            commanded = recording.wheel_commands.at(times)
            for column, side in enumerate(('left', 'right')):
                self.wheel_lines[side].set_data(times, measured[:, column])
                self.wheel_lines[f'{side}_cmd'].set_data(times, commanded[:, column])
        valid = ~np.isnan(position)
        if valid.any():
            last = np.flatnonzero(valid)[-1]
            # The box goes to the side away from the largest error.
            peak = np.flatnonzero(valid)[np.argmax(position[valid])]
            early = times[peak] - times[0] < 0.5 * (times[-1] - times[0])
            self.summary.set_position((0.99, 0.95) if early else (0.01, 0.95))
            self.summary.set_horizontalalignment('right' if early else 'left')
            self.summary.set_text(
                f'final {position[last]:.3f} m   max {position[valid].max():.3f} m   '
                f'RMS {math.sqrt(np.mean(position[valid] ** 2)):.3f} m')
            self.summary.set_visible(True)
        else:
            self.summary.set_visible(False)
        self._update_events(recording)
        title = figure_title(recording, f'error of the simulation against the '
                                        f'{recording.exact_label}')
        if title != self._title:
            self.figure.suptitle(title, fontsize=11)
            self._title = title
        if rescale:
            self.rescale()

    @property
    def dynamic_artists(self):
        """Return the artists that change with every new sample (drawn on top when blitting)."""
        lines = [self.position_line, self.heading_line]
        if self.goal_line is not None:
            lines.append(self.goal_line)
        return lines + list(self.wheel_lines.values()) + [self.summary]

    @property
    def layout_key(self):
        """Return what needs a full redraw when it changes: the title and the events."""
        return (self._title, self._events_key)

    def rescale(self, headroom=0.0):
        """Fit the views to the data, then widen them by ``headroom`` (time and up only)."""
        for ax in self.axes:
            ax.relim()
            ax.autoscale_view()
        # Errors start at zero: keep the baseline in view; and never zoom into rounding
        # noise (a 1e-13 deg heading error is zero).
        floor_span(self.axes[0], MIN_POSITION_SPAN_M, from_zero=True)
        keep_band_free(self.axes[0], self.position_line, SUMMARY_BAND)
        floor_span(self.axes[1], MIN_HEADING_SPAN_DEG, from_zero=False)
        if self.goal_line is not None:
            floor_span(self.axes[2], MIN_DISTANCE_SPAN_M, from_zero=True)
        if headroom > 0.0:
            widen_axis(self.axes[-1], 'x', headroom, from_left=True)
            widen_axis(self.axes[0], 'y', headroom, from_left=True)
            widen_axis(self.axes[1], 'y', headroom, from_left=False)
            if self.goal_line is not None:
                widen_axis(self.axes[2], 'y', headroom, from_left=True)

    def data_outside_view(self):
        """Return whether some data lies outside the current view limits."""
        lines = [line for line in self.dynamic_artists if hasattr(line, 'get_xydata')]
        return any(outside_view(line.axes, line.get_xydata()) for line in lines
                   if len(line.get_xdata()))


def error_figure(recording):
    """
    Return a new error Figure of ``recording``.

    A panel of the distance to the goal when it has a goal; else, when the scenario's wheel
    commands were recorded (profile), a panel of commanded against measured wheel speeds.
    """
    with_goal = recording.goal is not None
    plot = ErrorPlot(with_goal=with_goal,
                     with_wheels=not with_goal and len(recording.wheel_commands) > 0)
    plot.update(recording)
    return plot.figure
