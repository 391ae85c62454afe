"""
The figures of a run: trajectory in the global frame and error over simulation time.

Both figures are built once with empty artists and then updated with ``set_data`` from a
``RunRecording`` (``update(recording)``), so the same objects serve the final PNGs and a
live window that redraws many times a second with tens of thousands of points. Figures
are plain ``matplotlib.figure.Figure`` objects (no pyplot, no global backend state): they
render with Agg for files, or sit inside a Qt canvas in the live window (``LiveWindow``).
No rclpy here.
"""

import math
import textwrap
import threading
import time

import matplotlib
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.legend_handler import HandlerTuple
from matplotlib.patches import Polygon
import numpy as np
from p3dx_kinematics.kinematics.robot_footprint import footprint_in_robot_frame, place
from p3dx_kinematics.runs.recording import interpolate_poses

# Held while a figure renders: matplotlib shares its FreeType font objects between figures,
# so the live window (Qt thread) and a save (ROS thread) must not render at the same time.
RENDER_LOCK = threading.RLock()
FIGURE_SIZE_IN = (8.0, 6.0)
FIGURE_DPI = 130
SIM_COLOUR = 'tab:blue'
EXACT_COLOUR = 'tab:orange'
START_COLOUR = 'tab:green'
GOAL_COLOUR = 'tab:red'
ARROW_LENGTH_IN = 0.4
TITLE_WIDTH_CHARS = 80
OUTSIDE_LEGEND_SUPPORTED = tuple(
    int(part) for part in matplotlib.__version__.split('.')[:2]) >= (3, 7)
"""Whether figure legends can be placed 'outside' the axes (matplotlib 3.7 and later)."""
MIN_POSITION_SPAN_M = 0.01
MIN_HEADING_SPAN_DEG = 1.0
MIN_DISTANCE_SPAN_M = 0.1
# Time marks along the paths and ghost footprints: the first of these intervals [s] that
# gives at most MAX_TIME_MARKS of them over the run.
TIME_MARK_INTERVALS_S = (1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0)
MAX_TIME_MARKS = 12
MAX_GHOSTS = 6
MAX_MARKED_EVENTS = 20
"""A run with more events than this (a long profile) marks none; its key says how many."""
EVENT_COLOUR = '0.25'
EVENT_CROWD_M = 0.05
LABEL_CROWD_FRACTION = 0.04
"""Time labels closer than this fraction of the path's extent share one label."""
MIN_LABEL_EXTENT_M = 0.5
"""The smallest path extent [m] that labels are spaced against (a robot that barely moved)."""
SUMMARY_BAND = 0.24
"""The top share of the position-error panel kept for its final/max/RMS box: the curve
stays below it, so the box never hides the largest error."""
SCENARIO_NAMES = {
    'teleop': 'Keyboard teleoperation',
    'profile': 'Wheel-speed profile',
    'go_to_pose': 'Go to pose (polar control law)',
}


def time_mark_interval_s(duration_s):
    """Return the spacing [s] of the time marks for a run of ``duration_s`` seconds."""
    for interval in TIME_MARK_INTERVALS_S:
        if duration_s / interval <= MAX_TIME_MARKS:
            return interval
    return duration_s / MAX_TIME_MARKS


def time_label_groups(marks_s, indices, poses, crowd_fraction=LABEL_CROWD_FRACTION):
    """
    Return ``(first [s], last [s], index)`` per time label: marks at one place share one.

    ``marks_s`` are the marks' times since the start, ``indices`` their samples in
    ``poses`` (N, 3). A mark closer than ``crowd_fraction`` of the path's extent to the
    first mark of the label before it (the robot stood or turned on the spot) joins that
    label, which then reads as a span ("10-20 s") instead of unreadable text on text.
    """
    if not len(indices):
        return []
    extent = max(float(np.ptp(poses[:, 0])), float(np.ptp(poses[:, 1])), MIN_LABEL_EXTENT_M)
    groups = []
    for mark_s, i in zip(marks_s, indices):
        if groups and math.hypot(*(poses[i, :2] - poses[groups[-1][2], :2])) \
                < crowd_fraction * extent:
            groups[-1][1] = mark_s
        else:
            groups.append([mark_s, mark_s, i])
    return [tuple(group) for group in groups]


def marked_events(events):
    """
    Return the events a figure numbers: all of them, or none when there are too many.

    Numbers on the path and lines over time stay readable up to ``MAX_MARKED_EVENTS``;
    a thousand would be a smear (and cost a thousand artists per redraw).
    """
    return events if len(events) <= MAX_MARKED_EVENTS else []


def event_key(events, start_s):
    """Return the key of ``events`` ((time [s], label) pairs) for a figure."""
    if len(events) > MAX_MARKED_EVENTS:
        return (f'{len(events)} events: too many to mark\n'
                '(metrics JSON "events", CSV column phase)')
    return '\n'.join(f'{number}  {label} (t = {time_s - start_s:g} s)'
                     for number, (time_s, label) in enumerate(events, start=1))


def new_figure():
    """Return an empty report-sized figure (8 x 6 in) with constrained layout."""
    return Figure(figsize=FIGURE_SIZE_IN, dpi=FIGURE_DPI, layout='constrained')


def figure_title(recording, subject):
    """
    Return the wrapped title: the scenario's name and ``subject``, then its parameters.

    The scenario's own title (profile file, goal, gains, speed) starts a new line, which
    ends with the simulator's motor model when the recording knows it.
    """
    name = SCENARIO_NAMES.get(recording.scenario, recording.scenario)
    lines = textwrap.wrap(f'{name}: {subject}', TITLE_WIDTH_CHARS)
    details = [recording.title] if recording.title else []
    if recording.motor_model:
        details.append(f'simulator motor model {recording.motor_model}')
    if details:
        lines += textwrap.wrap(', '.join(details), TITLE_WIDTH_CHARS)
    return '\n'.join(lines)


class TrajectoryPlot:
    """
    The paths in the global frame I: simulated (solid) and exact (dashed), with poses.

    The current pose of each robot is a dot with a heading arrow of fixed on-screen length;
    the start is an open circle, the goal a star with its heading arrow. Axes in metres,
    equal aspect, grid; the legend sits below the axes so it never hides the path.
    """

    def __init__(self, figure=None):
        """Build the artists on ``figure`` (a new 8 x 6 in figure by default)."""
        self.figure = figure if figure is not None else new_figure()
        ax = self.figure.add_subplot()
        self.axes = ax
        ax.set_xlabel('x [m]')
        ax.set_ylabel('y [m]')
        ax.set_aspect('equal', adjustable='datalim')
        ax.grid(True, alpha=0.4)
        # Room around the data for the fixed-length heading arrows at the edges.
        ax.margins(0.12)
        self.sim_line, = ax.plot([], [], '-', color=SIM_COLOUR, linewidth=2.2,
                                 label='simulated robot (odom)', zorder=3)
        self.exact_line, = ax.plot([], [], '--', color=EXACT_COLOUR, linewidth=1.6,
                                   dashes=(5, 3), label='exact model (ideal_odom)', zorder=4)
        self.start_marker, = ax.plot([], [], 'o', markersize=10, markerfacecolor='white',
                                     markeredgecolor=START_COLOUR, markeredgewidth=2.2,
                                     linestyle='none', label='start', zorder=5)
        self.goal_marker, = ax.plot([], [], '*', markersize=17, color=GOAL_COLOUR,
                                    markeredgecolor='black', markeredgewidth=0.6,
                                    linestyle='none', label='goal', zorder=8.5)
        self.sim_pose, = ax.plot([], [], 'o', color=SIM_COLOUR, markersize=9,
                                 markeredgecolor='black', markeredgewidth=0.6,
                                 linestyle='none', label='simulated pose', zorder=7)
        self.exact_pose, = ax.plot([], [], 's', color=EXACT_COLOUR, markersize=6,
                                   markeredgecolor='black', markeredgewidth=0.6,
                                   linestyle='none', label='exact pose', zorder=7)
        # The exact arrow is narrower and on top, so both show when the poses coincide.
        self.sim_arrow = self._arrow(SIM_COLOUR, width=0.010, zorder=6)
        self.exact_arrow = self._arrow(EXACT_COLOUR, width=0.005, zorder=8)
        self.goal_arrow = self._arrow(GOAL_COLOUR, width=0.007, zorder=8.4)
        # The robots drawn to scale: the simulated one filled, the exact one in outline,
        # and faint ghosts of the simulated one at the time marks.
        self._footprint = footprint_in_robot_frame()
        self.sim_body = self._body(SIM_COLOUR, filled=True, zorder=5.5)
        self.exact_body = self._body(EXACT_COLOUR, filled=False, zorder=5.6)
        self.ghosts = PolyCollection([], facecolors='none', edgecolors=SIM_COLOUR,
                                     alpha=0.45, linewidths=0.7, zorder=2.5)
        ax.add_collection(self.ghosts)
        self.time_marks, = ax.plot([], [], '|', color='black', markersize=7,
                                   markeredgewidth=1.2, linestyle='none', zorder=4.5)
        self.exact_time_marks, = ax.plot([], [], '|', color=EXACT_COLOUR, markersize=7,
                                         markeredgewidth=1.2, linestyle='none', zorder=4.6)
        self._labels = []
        self._legend_key = None
        self._title = None

    def _arrow(self, colour, width, zorder):
        arrow = self.axes.quiver([0.0], [0.0], [1.0], [0.0], color=colour, angles='uv',
                                 scale_units='inches', scale=1.0 / ARROW_LENGTH_IN,
                                 width=width, headwidth=3.5, headlength=4.5,
                                 headaxislength=4.0, edgecolor='black', linewidth=0.4,
                                 zorder=zorder)
        arrow.set_visible(False)
        arrow.set_clip_on(False)  # a pose at the edge keeps its whole arrow
        return arrow

    def _body(self, colour, filled, zorder):
        """Return the chassis, wheel and nose patches of one robot (hidden until placed)."""
        patches = {}
        for name, corners in self._footprint.items():
            if name.endswith('wheel'):
                style = {'facecolor': '0.15', 'edgecolor': '0.15'}
            elif filled:
                style = {'facecolor': colour, 'edgecolor': 'black', 'alpha': 0.35,
                         'linewidth': 0.8}
            else:
                style = {'facecolor': 'none', 'edgecolor': colour, 'linewidth': 1.4,
                         'linestyle': '--'}
            if name.endswith('wheel') and not filled:
                style = {'facecolor': 'none', 'edgecolor': colour, 'linewidth': 0.8}
            patch = Polygon(corners, closed=True, zorder=zorder, visible=False, **style)
            self.axes.add_patch(patch)
            patches[name] = patch
        return patches

    def _place_body(self, patches, pose):
        placed = None if pose is None else place(self._footprint, pose)
        for name, patch in patches.items():
            patch.set_visible(placed is not None)
            if placed is not None:
                patch.set_xy(placed[name])

    def _update_marks(self, recording):
        """Time marks, ghosts and numbered events along the simulated path."""
        for label in self._labels:
            label.remove()
        self._labels = []
        times, poses = recording.sim.times_s, recording.sim.poses
        if len(times) < 2:
            self.time_marks.set_data([], [])
            self.exact_time_marks.set_data([], [])
            self.ghosts.set_verts([])
            return
        interval = time_mark_interval_s(times[-1] - times[0])
        marks = np.arange(times[0] + interval, times[-1], interval)
        indices = np.searchsorted(times, marks)
        self.time_marks.set_data(poses[indices, 0], poses[indices, 1])
        # The same instants on the exact path: the gap between two marks of one time is
        # the lag of the simulated robot.
        exact = interpolate_poses(recording.exact.times_s, recording.exact.poses, marks)
        self.exact_time_marks.set_data(exact[:, 0], exact[:, 1])
        # At most half a dozen ghosts (every other mark on a long run): outlines with the
        # nose, so each shows where the robot was and which way it faced.
        every = max(1, int(math.ceil(len(indices) / MAX_GHOSTS)))
        ghosts = [place(self._footprint, poses[i]) for i in indices[every - 1::every]]
        self.ghosts.set_verts([ghost[name] for ghost in ghosts for name in ('chassis', 'nose')])
        for first_s, last_s, i in time_label_groups(marks - times[0], indices, poses):
            text = f'{first_s:g} s' if first_s == last_s else f'{first_s:g}-{last_s:g} s'
            self._labels.append(self.axes.annotate(
                text, (poses[i, 0], poses[i, 1]), xytext=(4, 4),
                textcoords='offset points', fontsize=7, color='0.2', zorder=9))
        placed = []
        for number, (event_s, _) in enumerate(marked_events(recording.events), start=1):
            i = min(int(np.searchsorted(times, event_s)), len(times) - 1)
            # Events at (nearly) one place, as at a pivot: side by side, not on top.
            here = poses[i, :2]
            crowd = sum(np.hypot(*(here - other)) < EVENT_CROWD_M for other in placed)
            placed.append(here)
            self._labels.append(self.axes.annotate(
                str(number), (poses[i, 0], poses[i, 1]), xytext=(-10 + 15 * crowd, -12),
                textcoords='offset points', fontsize=8, color='white', weight='bold',
                ha='center', va='center', zorder=10,
                bbox={'boxstyle': 'circle,pad=0.2', 'facecolor': EVENT_COLOUR,
                      'edgecolor': 'none'}))
        if recording.events:
            self._labels.append(self.axes.text(
                0.01, 0.99, event_key(recording.events, times[0]),
                transform=self.axes.transAxes, va='top', ha='left', fontsize=7, zorder=11,
                bbox={'boxstyle': 'round', 'facecolor': 'white', 'alpha': 0.85,
                      'edgecolor': '0.7'}))

    def update(self, recording, rescale=True):
        """
        Show ``recording`` (a RunRecording): paths, robots, start, goal, marks, title.

        With ``rescale`` false the view limits stay (the live window rescales itself).
        """
        sim = recording.sim.poses
        exact = recording.exact.poses
        self.sim_line.set_data(sim[:, 0], sim[:, 1])
        self.exact_line.set_data(exact[:, 0], exact[:, 1])
        _set_pose(self.sim_pose, self.sim_arrow, sim[-1] if len(sim) else None)
        _set_pose(self.exact_pose, self.exact_arrow, exact[-1] if len(exact) else None)
        self._place_body(self.sim_body, sim[-1] if len(sim) else None)
        self._place_body(self.exact_body, exact[-1] if len(exact) else None)
        self._update_marks(recording)
        if len(sim):
            self.start_marker.set_data([sim[0, 0]], [sim[0, 1]])
        elif len(exact):
            self.start_marker.set_data([exact[0, 0]], [exact[0, 1]])
        else:
            self.start_marker.set_data([], [])
        goal = recording.goal
        if goal is None:
            self.goal_marker.set_data([], [])
        else:
            self.goal_marker.set_data([goal[0]], [goal[1]])
        _set_pose(None, self.goal_arrow, goal)
        title = figure_title(recording, 'trajectory in the global frame')
        if title != self._title:
            self.axes.set_title(title, fontsize=11)
            self._title = title
        self._update_legend(recording.exact_label, len(marked_events(recording.events)))
        if rescale:
            self.rescale()

    @property
    def dynamic_artists(self):
        """Return the artists that change with every new sample (drawn on top when blitting)."""
        return [self.ghosts, self.sim_line, self.exact_line, self.time_marks,
                self.exact_time_marks,
                *self.sim_body.values(), *self.exact_body.values(), self.start_marker,
                self.goal_marker, self.sim_pose, self.exact_pose, self.sim_arrow,
                self.exact_arrow, self.goal_arrow, *self._labels]

    @property
    def layout_key(self):
        """Return what needs a full redraw when it changes: the title and legend entries."""
        return (self._title, self._legend_key)

    def rescale(self, headroom=0.0):
        """Fit the view to the data, then widen it by ``headroom`` (0.3: 30 % more room)."""
        # The arrows are left out: their size is fixed in inches, so their extent in metres
        # grows with the view, and the view would grow with them at every rescale.
        arrows = (self.sim_arrow, self.exact_arrow, self.goal_arrow)
        shown = [arrow.get_visible() for arrow in arrows]
        for arrow in arrows:
            arrow.set_visible(False)
        self.axes.relim(visible_only=True)
        for arrow, visible in zip(arrows, shown):
            arrow.set_visible(visible)
        self.axes.autoscale_view()
        if headroom > 0.0:
            _widen(self.axes, 'x', headroom, from_left=False)
            _widen(self.axes, 'y', headroom, from_left=False)

    def data_outside_view(self):
        """Return whether some data lies outside the current view limits."""
        lines = (self.sim_line, self.exact_line, self.goal_marker)
        points = [line.get_xydata() for line in lines if len(line.get_xdata())]
        if not points:
            return False
        return _outside(self.axes, np.concatenate(points))

    def _update_legend(self, exact_label, event_count):
        entries = [((self.sim_line, self.sim_pose), 'simulated robot (odom), drawn to scale'),
                   ((self.exact_line, self.exact_pose), exact_label),
                   ((self.start_marker,), 'start'),
                   ((self.goal_marker,), 'goal'),
                   ((self.time_marks,), 'time since start (marks, ghosts)')]
        shown = [(handles, label) for handles, label in entries if len(handles[0].get_xdata())]
        key = (tuple(label for _, label in shown), event_count)
        if key == self._legend_key:
            return
        self._legend_key = key
        for legend in list(self.figure.legends):
            legend.remove()
        for legend in [self.axes.get_legend()] if self.axes.get_legend() else []:
            legend.remove()
        if not shown:
            return
        options = {'handles': [h if len(h) > 1 else h[0] for h, _ in shown],
                   'labels': [label for _, label in shown],
                   'handler_map': {tuple: HandlerTuple(ndivide=None)}, 'fontsize': 9,
                   'handlelength': 3.0}
        if OUTSIDE_LEGEND_SUPPORTED:
            self.figure.legend(loc='outside lower center', ncol=min(len(shown), 2),
                               frameon=False, **options)
        else:
            # matplotlib < 3.7 (Ubuntu 24.04's python3-matplotlib is 3.6) has no 'outside'
            # placement under constrained layout: the legend goes inside the axes.
            self.axes.legend(loc='best', framealpha=0.85, **options)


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
        _floor_span(self.axes[0], MIN_POSITION_SPAN_M, from_zero=True)
        _keep_band_free(self.axes[0], self.position_line, SUMMARY_BAND)
        _floor_span(self.axes[1], MIN_HEADING_SPAN_DEG, from_zero=False)
        if self.goal_line is not None:
            _floor_span(self.axes[2], MIN_DISTANCE_SPAN_M, from_zero=True)
        if headroom > 0.0:
            _widen(self.axes[-1], 'x', headroom, from_left=True)
            _widen(self.axes[0], 'y', headroom, from_left=True)
            _widen(self.axes[1], 'y', headroom, from_left=False)
            if self.goal_line is not None:
                _widen(self.axes[2], 'y', headroom, from_left=True)

    def data_outside_view(self):
        """Return whether some data lies outside the current view limits."""
        lines = [line for line in self.dynamic_artists if hasattr(line, 'get_xydata')]
        return any(_outside(line.axes, line.get_xydata()) for line in lines
                   if len(line.get_xdata()))


def _widen(ax, axis, headroom, from_left):
    """Widen one axis' limits by ``headroom`` of their span: to the right/top or both ways."""
    get, set_ = (ax.get_xlim, ax.set_xlim) if axis == 'x' else (ax.get_ylim, ax.set_ylim)
    low, high = get()
    extra = headroom * (high - low)
    if from_left:
        set_(low, high + extra, auto=True)
    else:
        set_(low - 0.5 * extra, high + 0.5 * extra, auto=True)


def _outside(ax, xy):
    """Return whether any finite point of the (N, 2) array ``xy`` is outside ``ax``'s view."""
    xy = xy[np.isfinite(xy).all(axis=1)]
    if not len(xy):
        return False
    (x_low, x_high), (y_low, y_high) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    return bool(xy[:, 0].min() < x_low or xy[:, 0].max() > x_high
                or xy[:, 1].min() < y_low or xy[:, 1].max() > y_high)


def _keep_band_free(ax, line, band):
    """Raise the top of ``ax`` so that ``line`` stays below the top ``band`` of its height."""
    values = np.asarray(line.get_ydata(), dtype=float)
    values = values[np.isfinite(values)]
    if not len(values):
        return
    bottom, top = ax.get_ylim()
    needed = bottom + (values.max() - bottom) / (1.0 - band)
    if needed > top:
        ax.set_ylim(bottom, needed, auto=True)


def _floor_span(ax, min_span, from_zero):
    """Set the y limits to at least ``min_span``; from zero, or centred on the data."""
    bottom, top = ax.get_ylim()
    if from_zero:
        ax.set_ylim(0.0, max(top, min_span), auto=True)
    elif top - bottom < min_span:
        middle = 0.5 * (top + bottom)
        ax.set_ylim(middle - 0.5 * min_span, middle + 0.5 * min_span, auto=True)


def trajectory_figure(recording):
    """Return a new trajectory Figure of ``recording``."""
    plot = TrajectoryPlot()
    plot.update(recording)
    return plot.figure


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


def _set_pose(marker, arrow, pose):
    if pose is None:
        if marker is not None:
            marker.set_data([], [])
        arrow.set_visible(False)
        return
    if marker is not None:
        marker.set_data([pose[0]], [pose[1]])
    arrow.set_offsets([[pose[0], pose[1]]])
    arrow.set_UVC([math.cos(pose[2])], [math.sin(pose[2])])
    arrow.set_visible(True)


LIVE_PANE_SIZE_PX = (900, 760)
"""Size a live pane asks for (width, height); the window shrinks it to fit the screen."""
WINDOW_DECORATION_PX = (16, 48)
LIVE_CHROME_PX = 70
"""Height [px] of a live window's toolbar and status line, beside the figures."""
"""Room left on the screen for a window manager's frame and title bar (width, height)."""


def fitted_window_size(panes, available):
    """
    Return the (width, height) [px] of a live window of ``panes`` panes on the screen.

    ``available`` is the screen's free area (a QRect: without panels and docks) or None.
    The window asks for ``LIVE_PANE_SIZE_PX`` per pane, and takes less where the screen is
    smaller, decorations included: two panes on a 1366 x 768 laptop fit.
    """
    width, height = LIVE_PANE_SIZE_PX[0] * panes, LIVE_PANE_SIZE_PX[1]
    if available is None:
        return width, height
    return (min(width, available.width() - WINDOW_DECORATION_PX[0]),
            min(height, available.height() - WINDOW_DECORATION_PX[1]))


def live_figure_dpi(pane_width_px, pane_height_px):
    """
    Return the dpi at which a figure fills a live pane as the report-sized figure its page.

    The canvas keeps the figure's dpi and gives it the pane's pixels, so at a fixed dpi a
    smaller pane would cut the titles and crowd the labels: at this dpi the pane holds the
    8 x 6 in figure whole, with its text in proportion (60 dpi at the least).
    """
    return max(60.0, min(FIGURE_DPI, pane_width_px / FIGURE_SIZE_IN[0],
                         pane_height_px / FIGURE_SIZE_IN[1]))


class LiveWindow:
    """
    One Qt window of the run: trajectory and errors side by side, and a status line.

    The error pane is left out for teleop; the status line gives sim time, v and omega. The
    panes are redrawn by a timer from a snapshot.

    ``get_snapshot()`` returns the current RunRecording copy, or None when nothing changed;
    it is called in the Qt thread about ``redraw_rate_hz`` times a second. ``should_quit()``
    is polled at the same rate and closes the window when true (a signal, the end of the
    node). ``run_over()``, if given, says the run has ended: with ``hold`` the window then
    stays open (the status line says so) until the user closes it, else it closes. Build and
    run it in the main thread.

    Keeping it smooth with tens of thousands of points, without starving the ROS thread
    (both share the GIL): the artists are updated with ``set_data`` and blitted over a saved
    background, so ticks, labels and legend are drawn again only when the view has to grow
    (it grows with ``HEADROOM`` to spare), the title or legend changes, or every
    ``LAYOUT_PERIOD_S`` (when the constrained layout is recomputed too); and the next redraw
    waits at least as long as the last one took, so drawing takes at most about half of the
    time.
    """

    LAYOUT_PERIOD_S = 2.0
    HEADROOM = 0.3

    def __init__(self, get_snapshot, should_quit, with_error=True, with_goal=False,
                 redraw_rate_hz=10.0, title='path_plotter', run_over=None, hold=False,
                 on_hold=None):
        """
        Create the Qt application, the window, its canvases and the timer (not shown).

        ``on_hold()`` (optional) is called once when a finished run's window starts to hold,
        so that the terminal can say so too.
        """
        from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg
        from PyQt5 import QtCore, QtWidgets

        self._app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([title])
        self._get_snapshot = get_snapshot
        self._should_quit = should_quit
        self._run_over = run_over or (lambda: False)
        self.hold = bool(hold)
        self.holding = False
        self._on_hold = on_hold or (lambda: None)
        self._period_ms = max(1, int(round(1000.0 / redraw_rate_hz)))
        self.plots = [TrajectoryPlot()]
        if with_error:
            self.plots.append(ErrorPlot(with_goal=with_goal))
        self.window = QtWidgets.QMainWindow()
        self.window.setWindowTitle(title)
        panes = QtWidgets.QSplitter(QtCore.Qt.Horizontal)
        self.canvases = []
        self.toolbars = []
        for index, plot in enumerate(self.plots):
            canvas = FigureCanvasQTAgg(plot.figure)
            pane = QtWidgets.QWidget()
            column = QtWidgets.QVBoxLayout(pane)
            column.setContentsMargins(0, 0, 0, 0)
            toolbar = _following_toolbar(canvas, pane, self, index)
            column.addWidget(toolbar)
            column.addWidget(canvas)
            panes.addWidget(pane)
            self.toolbars.append(toolbar)
            self.canvases.append(canvas)
        self.window.setCentralWidget(panes)
        self.status = QtWidgets.QLabel('waiting for the first odom sample')
        self.window.statusBar().addWidget(self.status)
        screen = self._app.primaryScreen()
        available = screen.availableGeometry() if screen is not None else None
        width, height = fitted_window_size(len(self.plots), available)
        self.window.resize(width, height)
        if available is not None:
            self.window.move(available.topLeft())
        # The toolbar and the status line take about LIVE_CHROME_PX of the height.
        dpi = live_figure_dpi(width / len(self.plots), height - LIVE_CHROME_PX)
        for plot in self.plots:
            plot.figure.set_dpi(dpi)
        # Blitting: a full draw (ticks, labels, legend) only when the layout or the view
        # limits change; otherwise the saved background plus the dynamic artists.
        self._backgrounds = [None] * len(self.plots)
        for index, (plot, canvas) in enumerate(zip(self.plots, self.canvases)):
            for artist in plot.dynamic_artists:
                artist.set_animated(True)
            canvas.mpl_connect('draw_event', lambda _event, i=index: self._on_draw(i))
        self.redraw_count = 0
        self.full_redraw_count = 0
        self._last_layout = -math.inf
        self._layout_keys = None
        # After a zoom or pan with the toolbar the view stays where the user put it;
        # the toolbar's Home button makes it follow the data again.
        self.following = [True] * len(self.plots)
        self._timer = QtCore.QTimer()
        self._timer.setSingleShot(True)
        self._timer.timeout.connect(self._tick)

    def _tick(self):
        if self._should_quit() or (not self.hold and self._run_over()):
            self.window.close()
            self._app.quit()
            return
        if not self.holding and self._run_over():
            self.holding = True
            self.status.setText(self.status.text() + '   |   run over, results saved: '
                                'close this window to go on')
            self._on_hold()
        start = time.monotonic()
        snapshot = self._get_snapshot()
        if snapshot is not None:
            self._redraw(snapshot, start)
            if not self.holding:
                self.status.setText(status_line(snapshot))
        elapsed_ms = 1000.0 * (time.monotonic() - start)
        # Drawing holds the GIL: leave the ROS thread at least as much time as it took.
        self._timer.start(int(max(self._period_ms - elapsed_ms, elapsed_ms)))

    def _redraw(self, snapshot, start):
        with RENDER_LOCK:
            for plot in self.plots:
                plot.update(snapshot, rescale=False)
            layout_keys = tuple(plot.layout_key for plot in self.plots)
            relayout = (layout_keys != self._layout_keys
                        or start - self._last_layout > self.LAYOUT_PERIOD_S)
            full = (relayout or any(background is None for background in self._backgrounds)
                    or any(follow and plot.data_outside_view()
                           for plot, follow in zip(self.plots, self.following)))
            if full:
                for plot, canvas, follow in zip(self.plots, self.canvases, self.following):
                    if follow:
                        plot.rescale(headroom=self.HEADROOM)
                    plot.figure.set_layout_engine('constrained' if relayout else 'none')
                    canvas.draw()  # the draw_event handler keeps the new background
                self.full_redraw_count += 1
            else:
                for index, (plot, canvas) in enumerate(zip(self.plots, self.canvases)):
                    canvas.restore_region(self._backgrounds[index])
                    self._draw_dynamic(plot)
                    canvas.blit(plot.figure.bbox)
        if relayout:
            self._layout_keys = layout_keys
            self._last_layout = start
        self.redraw_count += 1

    def set_following(self, index, follow):
        """Let window ``index`` follow the data (True) or keep the user's view (False)."""
        self.following[index] = bool(follow)
        if follow:
            self._backgrounds[index] = None  # a full redraw, rescaled, on the next tick

    def _on_draw(self, index):
        """Keep the background of a full draw (any cause: ours, resize, toolbar zoom)."""
        plot, canvas = self.plots[index], self.canvases[index]
        self._backgrounds[index] = canvas.copy_from_bbox(plot.figure.bbox)
        self._draw_dynamic(plot)

    @staticmethod
    def _draw_dynamic(plot):
        for artist in plot.dynamic_artists:
            if artist.get_visible():
                plot.figure.draw_artist(artist)

    def run(self):
        """Show the window and run the Qt event loop until it closes or quit is asked."""
        self.window.show()
        self._timer.start(0)
        self._app.exec_()
        self._timer.stop()


def status_line(recording):
    """Return the live window's status text: sim time, v and omega of the last sample."""
    times = recording.sim.times_s
    if not len(times):
        return 'waiting for the first odom sample'
    v, omega = recording.sim_twists.at(times[-1:])[0]
    text = f'sim time {times[-1]:8.2f} s'
    if math.isfinite(v):
        text += f'    v {v:+.3f} m/s    omega {omega:+.3f} rad/s'
    return text


def _following_toolbar(canvas, window, live_window, index):
    """Return a matplotlib Qt toolbar whose zoom/pan freeze the view and Home follows again."""
    from matplotlib.backends.backend_qtagg import NavigationToolbar2QT

    class FollowingToolbar(NavigationToolbar2QT):
        def home(self, *args):
            live_window.set_following(index, True)

        def release_zoom(self, event):
            super().release_zoom(event)
            live_window.set_following(index, False)

        def release_pan(self, event):
            super().release_pan(event)
            live_window.set_following(index, False)

        def back(self, *args):
            super().back(*args)
            live_window.set_following(index, False)

        def forward(self, *args):
            super().forward(*args)
            live_window.set_following(index, False)

    return FollowingToolbar(canvas, window)
