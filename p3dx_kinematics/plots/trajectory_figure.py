"""
The trajectory figure of a run: both paths in the global frame I, robots drawn to scale.

``TrajectoryPlot`` is built once with empty artists and updated with ``set_data`` from a
``RunRecording`` (``update(recording)``), so the same object serves the final PNG and the
live window, which redraws it many times a second with tens of thousands of points.
No rclpy here.
"""

import math

from matplotlib.collections import PolyCollection
from matplotlib.legend_handler import HandlerTuple
from matplotlib.patches import Polygon
import numpy as np
from p3dx_kinematics.kinematics.robot_footprint import footprint_in_robot_frame, place
from p3dx_kinematics.plots.figure_style import (
    ARROW_LENGTH_IN, EVENT_COLOUR, EVENT_CROWD_M, event_key, EXACT_COLOUR, figure_title,
    GOAL_COLOUR, marked_events, MAX_GHOSTS, new_figure, OUTSIDE_LEGEND_SUPPORTED,
    outside_view, SIM_COLOUR, START_COLOUR, time_label_groups, time_mark_interval_s,
    widen_axis)
from p3dx_kinematics.runs.recording import interpolate_poses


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
            widen_axis(self.axes, 'x', headroom, from_left=False)
            widen_axis(self.axes, 'y', headroom, from_left=False)

    def data_outside_view(self):
        """Return whether some data lies outside the current view limits."""
        lines = (self.sim_line, self.exact_line, self.goal_marker)
        points = [line.get_xydata() for line in lines if len(line.get_xdata())]
        if not points:
            return False
        return outside_view(self.axes, np.concatenate(points))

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


def trajectory_figure(recording):
    """Return a new trajectory Figure of ``recording``."""
    plot = TrajectoryPlot()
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
