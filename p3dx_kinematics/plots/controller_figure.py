"""
The go-to-pose controller's own figure: what the polar law saw and did, over sim time.

Siegwart's plots of a polar go-to-pose run, from a ``RunRecording`` with a goal: the
distance to the goal rho (log scale), the bearings alpha and beta in the driving direction
(while the robot drives backwards, those of the reversed robot, heading theta + pi, as the
panel says) and the heading error to the goal, the commanded and measured v and omega, and
the gap between the robot and its ideal twin. The controller's phases (approach driving
forwards, approach driving backwards, turn in place) are shaded, and the scenario's events
are the numbered lines of the trajectory figure. No rclpy.
"""

import math

from matplotlib.figure import Figure
from matplotlib.patches import Patch
import numpy as np
from p3dx_kinematics.control.polar_control import polar_coordinates
from p3dx_kinematics.kinematics.angles import wrap_angle
from p3dx_kinematics.plots.figure_style import (
    EVENT_COLOUR, EXACT_COLOUR, FIGURE_DPI, figure_title, GOAL_COLOUR,
    OUTSIDE_LEGEND_SUPPORTED, SIM_COLOUR)

CONTROLLER_FIGURE_SIZE_IN = (8.0, 10.0)
# Phase shading by the words of the scenario's event labels.
PHASE_SHADES = (
    ('backwards', '#d6e6f5', 'approach, driving backwards'),
    ('forwards', '#e4f2e0', 'approach, driving forwards'),
    ('turn in place', '#fbe3cc', 'turn in place at the goal'),
)
MIN_LOG_DISTANCE_M = 1e-3


def driving_direction(commanded_v_m_s):
    """Return per sample whether the robot drives backwards: the last non-zero command < 0."""
    reverse = np.zeros(len(commanded_v_m_s), dtype=bool)
    backwards = False
    for index, v in enumerate(commanded_v_m_s):
        if math.isfinite(v) and v != 0.0:
            backwards = v < 0.0
        reverse[index] = backwards
    return reverse


def controller_series(recording):
    """
    Return the controller's series of ``recording`` as a dict of arrays (one per odom sample).

    ``rho_m``, ``alpha_rad``, ``beta_rad`` (polar coordinates in the driving direction, as
    ``polar_control.polar_coordinates``), ``heading_error_rad`` (theta - theta_goal),
    ``v_m_s``/``omega_rad_s`` (measured), ``v_cmd_m_s``/``omega_cmd_rad_s`` (commanded),
    ``reverse`` (True where the robot drives backwards: alpha, beta of the reversed robot).
    """
    poses, goal = recording.sim.poses, recording.goal
    commanded = recording.commanded_twists()
    measured = recording.sim_twists.at(recording.sim.times_s)
    reverse = driving_direction(commanded[:, 0])
    polar = np.array([polar_coordinates(pose, goal, backwards)
                      for pose, backwards in zip(poses, reverse)]).reshape(-1, 3)
    return {
        'reverse': reverse,
        'rho_m': polar[:, 0], 'alpha_rad': polar[:, 1], 'beta_rad': polar[:, 2],
        'heading_error_rad': wrap_angle(poses[:, 2] - goal[2]),
        'v_m_s': measured[:, 0], 'omega_rad_s': measured[:, 1],
        'v_cmd_m_s': commanded[:, 0], 'omega_cmd_rad_s': commanded[:, 1],
    }


def reversed_robot_note(reverse):
    """Return what the angles panel says of the reversed robot (empty: it never reverses)."""
    if not len(reverse) or not reverse.any():
        return ''
    if reverse.all():
        return ('alpha, beta of the reversed robot (heading theta + pi): the robot drives '
                'backwards all the way')
    return ('alpha, beta of the reversed robot (heading theta + pi) while it drives '
            'backwards (shaded blue)')


def controller_figure(recording):
    """Return the controller Figure of ``recording`` (a RunRecording with a goal)."""
    figure = Figure(figsize=CONTROLLER_FIGURE_SIZE_IN, dpi=FIGURE_DPI, layout='constrained')
    axes = figure.subplots(5, 1, sharex=True, gridspec_kw={'height_ratios': [3, 3, 2, 2, 1.4]})
    times = recording.sim.times_s
    series = controller_series(recording)

    ax = axes[0]
    ax.semilogy(times, np.maximum(series['rho_m'], MIN_LOG_DISTANCE_M), color=GOAL_COLOUR,
                linewidth=1.6)
    ax.set_ylabel('distance to goal\nrho [m] (log)')
    if len(times):
        ax.annotate(f'final {series["rho_m"][-1]:.3f} m', (times[-1], series['rho_m'][-1]),
                    xytext=(-6, 8), textcoords='offset points', ha='right', fontsize=8)

    ax = axes[1]
    ax.plot(times, np.degrees(series['alpha_rad']), color='tab:purple', label='alpha')
    ax.plot(times, np.degrees(series['beta_rad']), color='tab:brown', label='beta')
    ax.plot(times, np.degrees(series['heading_error_rad']), color='0.3', linestyle='--',
            label='theta - theta_goal')
    ax.axhline(0.0, color='black', linewidth=0.7, alpha=0.6)
    ax.set_ylabel('angles [deg]')
    ax.legend(loc='best', fontsize=8, ncol=3, framealpha=0.85)
    note = reversed_robot_note(series['reverse'])
    if note:
        ax.set_title(note, fontsize=8, loc='left', color='0.2')

    for ax, measured, commanded, label in (
            (axes[2], 'v_m_s', 'v_cmd_m_s', 'v [m/s]'),
            (axes[3], 'omega_rad_s', 'omega_cmd_rad_s', 'omega [rad/s]')):
        ax.plot(times, series[measured], color=SIM_COLOUR, linewidth=2.0,
                label='measured (odom)')
        ax.plot(times, series[commanded], color='black', linestyle='--', linewidth=1.0,
                label='commanded', zorder=3)
        ax.axhline(0.0, color='black', linewidth=0.7, alpha=0.6)
        ax.set_ylabel(label)
        ax.legend(loc='best', fontsize=8, ncol=2, framealpha=0.85)

    ax = axes[4]
    gap, _ = recording.errors()
    ax.plot(times, gap, color=EXACT_COLOUR, linewidth=1.4)
    ax.set_ylabel('gap to the\nideal twin [m]')
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel('simulation time [s]')

    for ax in axes:
        ax.grid(True, alpha=0.4)
    _shade_phases(axes, recording, times)
    figure.suptitle(figure_title(recording, "the controller's view"), fontsize=11)
    return figure


def _shade_phases(axes, recording, times):
    """Shade each phase between its event and the next; number the events on top."""
    if not len(times):
        return
    events = recording.events
    used = {}
    for number, (start_s, label) in enumerate(events, start=1):
        end_s = events[number][0] if number < len(events) else times[-1]
        for words, colour, name in PHASE_SHADES:
            if words in label:
                for ax in axes:
                    ax.axvspan(start_s, end_s, color=colour, zorder=0, linewidth=0)
                used[name] = colour
                break
        for ax in axes:
            ax.axvline(start_s, color=EVENT_COLOUR, linewidth=0.9, linestyle=':', zorder=1)
        axes[0].annotate(str(number), (start_s, 1.0), xycoords=('data', 'axes fraction'),
                         xytext=(0, 2), textcoords='offset points', ha='center', va='bottom',
                         fontsize=8, color='white', weight='bold',
                         bbox={'boxstyle': 'circle,pad=0.2', 'facecolor': EVENT_COLOUR,
                               'edgecolor': 'none'})
    if used:
        handles = [Patch(color=colour, label=name) for name, colour in used.items()]
        if OUTSIDE_LEGEND_SUPPORTED:
            axes[-1].figure.legend(handles=handles, loc='outside lower center',
                                   ncol=len(used), fontsize=8, frameon=False)
        else:
            axes[-1].legend(handles=handles, loc='best', fontsize=8)
