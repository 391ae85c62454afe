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
from matplotlib.figure import Figure
from matplotlib.legend_handler import HandlerTuple
import numpy as np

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
SCENARIO_NAMES = {
    'teleop': 'Keyboard teleoperation',
    'profile': 'Wheel-speed profile',
    'go_to_pose': 'Go to pose (polar control law)',
}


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
                                    linestyle='none', label='goal', zorder=5)
        self.sim_pose, = ax.plot([], [], 'o', color=SIM_COLOUR, markersize=9,
                                 markeredgecolor='black', markeredgewidth=0.6,
                                 linestyle='none', label='simulated pose', zorder=7)
        self.exact_pose, = ax.plot([], [], 's', color=EXACT_COLOUR, markersize=6,
                                   markeredgecolor='black', markeredgewidth=0.6,
                                   linestyle='none', label='exact pose', zorder=7)
        # The exact arrow is narrower and on top, so both show when the poses coincide.
        self.sim_arrow = self._arrow(SIM_COLOUR, width=0.010, zorder=6)
        self.exact_arrow = self._arrow(EXACT_COLOUR, width=0.005, zorder=8)
        self.goal_arrow = self._arrow(GOAL_COLOUR, width=0.007, zorder=6)
        self._legend_key = None
        self._title = None

    def _arrow(self, colour, width, zorder):
        arrow = self.axes.quiver([0.0], [0.0], [1.0], [0.0], color=colour, angles='uv',
                                 scale_units='inches', scale=1.0 / ARROW_LENGTH_IN,
                                 width=width, headwidth=3.5, headlength=4.5,
                                 headaxislength=4.0, edgecolor='black', linewidth=0.4,
                                 zorder=zorder)
        arrow.set_visible(False)
        return arrow

    def update(self, recording, rescale=True):
        """
        Show ``recording`` (a RunRecording): paths, current poses, start, goal, title.

        With ``rescale`` false the view limits stay (the live window rescales itself).
        """
        sim = recording.sim.poses
        exact = recording.exact.poses
        self.sim_line.set_data(sim[:, 0], sim[:, 1])
        self.exact_line.set_data(exact[:, 0], exact[:, 1])
        _set_pose(self.sim_pose, self.sim_arrow, sim[-1] if len(sim) else None)
        _set_pose(self.exact_pose, self.exact_arrow, exact[-1] if len(exact) else None)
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
        self._update_legend()
        if rescale:
            self.rescale()

    @property
    def dynamic_artists(self):
        """Return the artists that change with every new sample (drawn on top when blitting)."""
        return [self.sim_line, self.exact_line, self.start_marker, self.goal_marker,
                self.sim_pose, self.exact_pose, self.sim_arrow, self.exact_arrow,
                self.goal_arrow]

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

    def _update_legend(self):
        entries = [((self.sim_line, self.sim_pose), 'simulated robot (odom), current pose'),
                   ((self.exact_line, self.exact_pose), 'exact model (ideal_odom), current pose'),
                   ((self.start_marker,), 'start'),
                   ((self.goal_marker,), 'goal')]
        shown = [(handles, label) for handles, label in entries if len(handles[0].get_xdata())]
        key = tuple(label for _, label in shown)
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

    def __init__(self, figure=None, with_goal=False):
        """Build the panels on ``figure`` (a new 8 x 6 in figure by default)."""
        self.figure = figure if figure is not None else new_figure()
        self.with_goal = bool(with_goal)
        rows = 3 if self.with_goal else 2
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
        for ax in self.axes:
            ax.grid(True, alpha=0.4)
        self.axes[-1].set_xlabel('simulation time [s]')
        self.summary = position_ax.text(
            0.01, 0.95, '', transform=position_ax.transAxes, va='top', ha='left', fontsize=9,
            bbox={'boxstyle': 'round', 'facecolor': 'white', 'alpha': 0.85,
                  'edgecolor': '0.7'})
        self._title = None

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
        valid = ~np.isnan(position)
        if valid.any():
            last = np.flatnonzero(valid)[-1]
            self.summary.set_text(
                f'final {position[last]:.3f} m   max {position[valid].max():.3f} m   '
                f'RMS {math.sqrt(np.mean(position[valid] ** 2)):.3f} m')
            self.summary.set_visible(True)
        else:
            self.summary.set_visible(False)
        title = figure_title(recording, 'error of the simulation against the exact model')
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
        return lines + [self.summary]

    @property
    def layout_key(self):
        """Return what needs a full redraw when it changes: the title."""
        return self._title

    def rescale(self, headroom=0.0):
        """Fit the views to the data, then widen them by ``headroom`` (time and up only)."""
        for ax in self.axes:
            ax.relim()
            ax.autoscale_view()
        # Errors start at zero: keep the baseline in view; and never zoom into rounding
        # noise (a 1e-13 deg heading error is zero).
        _floor_span(self.axes[0], MIN_POSITION_SPAN_M, from_zero=True)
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
    """Return a new error Figure of ``recording`` (a goal panel when it has a goal)."""
    plot = ErrorPlot(with_goal=recording.goal is not None)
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


class LiveWindow:
    """
    Qt windows (trajectory, and error unless teleop) redrawn by a timer from a snapshot.

    ``get_snapshot()`` returns the current RunRecording copy, or None when nothing changed;
    it is called in the Qt thread about ``redraw_rate_hz`` times a second. ``should_quit()``
    is polled at the same rate and closes the windows when true. Build and run it in the
    main thread.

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
                 redraw_rate_hz=10.0, title='path_plotter'):
        """Create the Qt application, the canvases and the timer (nothing shown yet)."""
        from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg
        from PyQt5 import QtCore, QtWidgets

        self._app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([title])
        self._get_snapshot = get_snapshot
        self._should_quit = should_quit
        self._period_ms = max(1, int(round(1000.0 / redraw_rate_hz)))
        self.plots = [TrajectoryPlot()]
        if with_error:
            self.plots.append(ErrorPlot(with_goal=with_goal))
        self.windows = []
        self.canvases = []
        self.toolbars = []
        for plot, name in zip(self.plots, ('trajectory', 'error')):
            window = QtWidgets.QMainWindow()
            window.setWindowTitle(f'{title}: {name}')
            canvas = FigureCanvasQTAgg(plot.figure)
            window.setCentralWidget(canvas)
            toolbar = _following_toolbar(canvas, window, self, len(self.windows))
            window.addToolBar(toolbar)
            self.toolbars.append(toolbar)
            window.resize(900, 720)
            self.windows.append(window)
            self.canvases.append(canvas)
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
        if self._should_quit():
            for window in self.windows:
                window.close()
            self._app.quit()
            return
        start = time.monotonic()
        snapshot = self._get_snapshot()
        if snapshot is not None:
            self._redraw(snapshot, start)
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
        """Show the windows and run the Qt event loop until they close or quit is asked."""
        for window in self.windows:
            window.show()
        self._timer.start(0)
        self._app.exec_()
        self._timer.stop()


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
