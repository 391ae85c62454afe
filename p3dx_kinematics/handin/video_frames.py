"""
The frames of a run's video: the figure, its layout, and the drawing of each frame (Agg).

A frame (``ReplayFrames``): on the left the whole run in the global frame I (x, y in
metres, equal aspect) with the start, the goal, the trail of the robot so far, the robot
to scale with a heading arrow, and the exact model (the ideal twin of go_to_pose) as an
outline; on the right the same scene zoomed on the robot and following it (a third of
the overview wide, 1.2 to 3 m), the legend, and the numbers of the sample shown
(``handin.video_readout``), then the scenario's current event on one line of its own
(shortened with an ellipsis, never wrapped over the numbers) above the progress bar. A
teleop run shows, large, the key in force. A run of the exact model alone (no ``sim_*``
columns) shows the exact robot as the robot. Each frame shows the last recorded sample at
or before its time (no interpolation): the robot is where the CSV says.

Stretches of more than ``REST_MIN_S`` with the robot at rest (neither moving nor turning,
``rest_stretches``) are compressed: the frames show ``REST_SHOWN_S`` of each, with a
banner that says how long the robot stood still.

Everything that does not move (axes, ticks, grid, labels, legend, start, goal) is drawn
once into a background; a frame restores it and draws the moving artists over it
(``draw_artist``) on the Agg canvas, whose buffer is the frame. No rclpy.
"""

import math

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
import numpy as np
from p3dx_kinematics.handin.video_readout import Readout, video_title
from p3dx_kinematics.kinematics.robot_footprint import footprint_in_robot_frame, place
from p3dx_kinematics.plots.figure_style import EXACT_COLOUR, GOAL_COLOUR, SIM_COLOUR, \
    START_COLOUR

VIDEO_SIZE_PX = (1280, 720)
VALUES_RATE_HZ = 5.0
"""How often [1/s of sim time] the numbers under the legend change: readable, and cheaper."""
# The layout is designed at 1280 px = 12.8 in at 100 dpi; other sizes scale the dpi, so
# text and lines keep their proportions.
DESIGN_WIDTH_IN = 12.8
# The zoom view is a third of the overview wide, from 1.2 m (the robot and a margin) to 3 m;
# its grid 0.5 m, or 0.25 m in a view narrower than 2 m.
ZOOM_WIDTH_RANGE_M = (1.2, 3.0)
ARROW_LENGTH_IN = 0.35
REST_MIN_S = 2.0
"""A stretch of sim time [s] longer than this with the robot at rest is compressed."""
REST_SHOWN_S = 1.0
"""How much of a compressed rest [s of sim time] the video shows, with its banner."""
REST_SPEED_M_S = 1e-3
REST_TURN_RAD_S = 1e-3
# The panel under the legend, in figure fractions: the numbers from the top down, the
# event on one line of its own above the progress bar.
INFO_LEFT, INFO_WIDTH = 0.655, 0.325
INFO_TOP = 0.292
INFO_GAP = 0.012
EVENT_BASELINE = 0.048
PROGRESS_BOX = (0.02, 0.016)
READOUT_SIZE_PT = 9.5
EVENT_SIZE_PT = 10
KEY_SIZE_PT = 12


def rest_stretches(times_s, poses, min_s=REST_MIN_S):
    """
    Return the ``(begin, end)`` [s] stretches longer than ``min_s`` with the robot at rest.

    At rest between two samples: it moved less than REST_SPEED_M_S and turned less than
    REST_TURN_RAD_S (per second of sim time); unknown poses (NaN) are not rest.
    """
    times_s = np.asarray(times_s, dtype=float)
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    if len(times_s) < 2:
        return []
    dt = np.diff(times_s)
    moved = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    turned = np.abs(np.angle(np.exp(1j * np.diff(poses[:, 2]))))
    still = (moved <= REST_SPEED_M_S * dt) & (turned <= REST_TURN_RAD_S * dt)
    stretches, begin = [], None
    for index, at_rest in enumerate(still):
        if at_rest and begin is None:
            begin = times_s[index]
        elif not at_rest and begin is not None:
            stretches.append((float(begin), float(times_s[index])))
            begin = None
    if begin is not None:
        stretches.append((float(begin), float(times_s[-1])))
    return [(begin, end) for begin, end in stretches if end - begin > min_s]


class _Robot:
    """
    The moving artists of one robot on one axes: its trail and its body.

    The body is one PolyCollection (chassis, wheels, nose and, on the overview, a heading
    arrow ``arrow_length_m`` long), so a frame draws it in one call; ``marker`` adds a dot
    that shows the robot where it is a few pixels small.
    """

    def __init__(self, axes, poses, colour, filled, trail_style, label, arrow_length_m=None,
                 marker=False):
        self.poses = poses
        self.trail = Line2D([], [], color=colour, label=label, zorder=3, animated=True,
                            **trail_style)
        axes.add_line(self.trail)
        self.footprint = footprint_in_robot_frame()
        if arrow_length_m is not None:
            self.footprint['arrow'] = _arrow_polygon(arrow_length_m)
        faces, edges, widths, styles = [], [], [], []
        for name in self.footprint:
            if name == 'arrow':
                face, edge, width, style = colour, 'black', 0.5, '-'
            elif name.endswith('wheel'):
                face, edge, width, style = (('0.15', '0.15', 0.6, '-') if filled
                                            else ('none', colour, 1.0, '-'))
            elif name == 'nose':
                face, edge, width, style = (('white', 'black', 0.6, '-') if filled
                                            else ('none', colour, 1.2, '-'))
            else:
                face, edge, width, style = ((to_rgba(colour, 0.75), 'black', 0.8, '-')
                                            if filled else ('none', colour, 1.6, '--'))
            faces.append(face)
            edges.append(edge)
            widths.append(width)
            styles.append(style)
        self.body = PolyCollection([], facecolors=faces, edgecolors=edges, linewidths=widths,
                                   linestyles=styles, zorder=6 if filled else 6.5,
                                   animated=True)
        axes.add_collection(self.body, autolim=False)
        self.marker = None
        if marker:
            self.marker = Line2D([], [], marker='o', linestyle='none', markersize=7,
                                 color=colour, markeredgecolor='black', markeredgewidth=0.6,
                                 zorder=7, animated=True)
            axes.add_line(self.marker)

    @property
    def artists(self):
        """Return the artists in drawing order."""
        return [self.trail, self.body] + ([self.marker] if self.marker is not None else [])

    def update(self, index):
        """Show the trail up to sample ``index`` and the robot at it (hidden if NaN)."""
        self.trail.set_data(self.poses[:index + 1, 0], self.poses[:index + 1, 1])
        pose = self.poses[index]
        visible = bool(np.all(np.isfinite(pose)))
        if visible:
            self.body.set_verts(list(place(self.footprint, pose).values()))
            if self.marker is not None:
                self.marker.set_data([pose[0]], [pose[1]])
        self.body.set_visible(visible)
        if self.marker is not None:
            self.marker.set_visible(visible)


def _arrow_polygon(length_m):
    """Return a heading arrow from P along x_R, ``length_m`` long, as corners in frame R."""
    shaft, head_width, head_length = 0.07 * length_m, 0.3 * length_m, 0.3 * length_m
    neck = length_m - head_length
    return np.array([[0.0, shaft / 2], [neck, shaft / 2], [neck, head_width / 2],
                     [length_m, 0.0], [neck, -head_width / 2], [neck, -shaft / 2],
                     [0.0, -shaft / 2]])


class ReplayFrames:
    """
    The figure of a run's video and the drawing of its frames (Agg, no window).

    ``frame_rgba(time_s)`` returns the frame that shows simulation time ``time_s`` as an
    (height, width, 4) uint8 array that views the canvas buffer (valid until the next
    frame). ``pixel_of(x, y)`` gives the image column and row of a point of frame I in the
    overview panel.
    """

    def __init__(self, run, size_px=VIDEO_SIZE_PX):
        """Lay out the figure for ``run`` (a SavedRun) at ``size_px`` (width, height)."""
        self.run = run
        width, height = self.size_px = tuple(int(v) for v in size_px)
        dpi = width / DESIGN_WIDTH_IN
        # A quarter pixel more, so that rounding never makes the canvas a pixel short.
        self.figure = Figure(figsize=((width + 0.25) / dpi, (height + 0.25) / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.figure)
        self.times_s = run.times_s
        self.start_s = float(self.times_s[0])
        self.readout = Readout(run)
        self.teleop = self.readout.teleop
        self.goal = self.readout.goal
        self.rests = rest_stretches(self.times_s, run.robot_poses)
        self._build()
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(self.figure.bbox)
        shape = np.asarray(self.canvas.buffer_rgba()).shape
        if shape[:2] != (height, width):
            raise RuntimeError(f'canvas is {shape[1]}x{shape[0]}, expected {width}x{height}')

    # ---- layout -------------------------------------------------------------------------

    def _build(self):
        run, figure = self.run, self.figure
        figure.patch.set_facecolor('white')
        figure.suptitle(video_title(run), x=0.02, y=0.985, ha='left', va='top', fontsize=12)
        overview = self.overview = figure.add_axes((0.06, 0.08, 0.55, 0.78))
        zoom = self.zoom = figure.add_axes((0.655, 0.40, 0.325, 0.46))
        overview.set_xlabel('x [m]')
        overview.set_ylabel('y [m]')
        overview.grid(True, alpha=0.4)
        zoom.set_xticks([])
        zoom.set_yticks([])
        self._set_overview_limits()
        self.zoom_width_m = float(np.clip(np.ptp(overview.get_xlim()) / 3.0,
                                          *ZOOM_WIDTH_RANGE_M))
        self.zoom_grid_m = 0.5 if self.zoom_width_m >= 2.0 else 0.25
        zoom.set_title(f'following the robot ({self.zoom_width_m:.2g} m wide, grid '
                       f'{self.zoom_grid_m:g} m)', fontsize=10)
        # The overview's scale is fixed: its heading arrows are sized in metres.
        width_px = overview.get_position().width * self.size_px[0]
        arrow_m = ARROW_LENGTH_IN * figure.dpi * np.ptp(overview.get_xlim()) / width_px
        sim_label = 'simulated robot (odom)'
        exact_label = str(run.metrics.get('exact_model') or 'exact model')
        simulated = run.has_simulation
        has_exact = bool(np.isfinite(run.exact_poses[:, 0]).any())
        self.robots = []
        for axes, overview_panel in ((overview, True), (zoom, False)):
            arrow = arrow_m if overview_panel else None
            if simulated and has_exact:
                self.robots.append(_Robot(
                    axes, run.exact_poses, EXACT_COLOUR, False,
                    {'linestyle': '--', 'linewidth': 1.5, 'dashes': (5, 3)}, exact_label,
                    arrow))
            self.robots.append(_Robot(
                axes, run.robot_poses, SIM_COLOUR if simulated else EXACT_COLOUR, True,
                {'linestyle': '-', 'linewidth': 2.2}, sim_label if simulated else exact_label,
                arrow, marker=overview_panel))
        overview_markers = self._markers(overview, arrow=True)
        self._zoom_markers = self._markers(zoom, arrow=False)
        for artist in self._zoom_markers:
            artist.set_animated(True)  # the zoom view moves: drawn with every frame
        self.zoom_grid = LineCollection([], colors='0.82', linewidths=0.8, zorder=1,
                                        animated=True)
        zoom.add_collection(self.zoom_grid, autolim=False)
        self.zoom_frame = Rectangle((0.0, 0.0), 0.0, 0.0, fill=False, edgecolor='0.35',
                                    linewidth=0.9, linestyle=':', zorder=9, animated=True)
        overview.add_patch(self.zoom_frame)
        self._zoom_box_ratio = self._box_ratio(zoom)
        count = len(self.robots) // 2
        handles = [robot.trail for robot in self.robots[:count][::-1]]
        handles += [artist for artist in overview_markers if isinstance(artist, Line2D)]
        legend = figure.legend(handles=handles, loc='upper left', bbox_to_anchor=(0.65, 0.385),
                               ncol=1, fontsize=9, frameon=False, handlelength=2.4,
                               borderaxespad=0.0, labelspacing=0.3)
        # The numbers start under the legend, whatever its number of entries.
        legend_bottom = figure.transFigure.inverted().transform(
            legend.get_window_extent(self.canvas.get_renderer()).p0)[1]
        self._build_info(simulated, min(INFO_TOP, legend_bottom - INFO_GAP))

    def _build_info(self, simulated, top):
        """
        Lay out the numbers from ``top`` (figure fraction) down, then event and progress.

        Labels and units are drawn once, the values per frame; the event on a line of its
        own above the progress bar.
        """
        figure = self.figure
        labels = self.readout.labels()
        style = {'va': 'top', 'family': 'monospace', 'fontsize': READOUT_SIZE_PT,
                 'linespacing': 1.3}
        left = INFO_LEFT
        self.labels_text = figure.text(left, top, '\n'.join(name for name, _ in labels),
                                       ha='left', **style)
        figure.text(left + 0.50 * INFO_WIDTH, top, '\n'.join(unit for _, unit in labels),
                    ha='left', **style)
        self.values_text = figure.text(left + 0.47 * INFO_WIDTH, top, '', ha='right',
                                       multialignment='right', animated=True, **style)
        # The numbers are copied as pixels between changes: this region holds them.
        self.info = figure.add_axes((left, EVENT_BASELINE + 0.035, INFO_WIDTH,
                                     top - EVENT_BASELINE - 0.035))
        self.info.set_axis_off()
        self._values_pixels = None
        # The event (teleop: the key in force) on one line of its own, never wrapped.
        self.event_area = figure.add_axes((left, EVENT_BASELINE - 0.006, INFO_WIDTH, 0.036))
        self.event_area.set_axis_off()
        self.event_text = figure.text(
            left, EVENT_BASELINE, '', ha='left', va='baseline', animated=True,
            fontsize=KEY_SIZE_PT if self.teleop else EVENT_SIZE_PT,
            weight='bold' if self.teleop else 'normal',
            style='normal' if self.teleop else 'italic', color='0.15' if self.teleop else '0.25')
        self._event_pixels = None
        self._event_shown = None
        bar_bottom, bar_height = PROGRESS_BOX
        figure.add_artist(Rectangle((left, bar_bottom), INFO_WIDTH, bar_height,
                                    transform=figure.transFigure, facecolor='0.92',
                                    edgecolor='0.6', linewidth=0.6))
        self.progress = Rectangle((left, bar_bottom), 0.0, bar_height,
                                  transform=figure.transFigure,
                                  facecolor=SIM_COLOUR if simulated else EXACT_COLOUR,
                                  edgecolor='none', animated=True)
        figure.add_artist(self.progress)
        self.rest_text = self.overview.text(
            0.5, 0.97, '', transform=self.overview.transAxes, ha='center', va='top',
            fontsize=12, weight='bold', color='#5a4500', animated=True, zorder=20,
            bbox={'boxstyle': 'round,pad=0.4', 'facecolor': '#fff3c4', 'edgecolor': '#b38600'})

    def _markers(self, axes, arrow):
        """Start (open circle) and goal (star, its pose in outline) on ``axes``."""
        start = self.run.robot_poses[np.isfinite(self.run.robot_poses).all(axis=1)][0]
        start_marker, = axes.plot([start[0]], [start[1]], 'o', markersize=10,
                                  markerfacecolor='white', markeredgecolor=START_COLOUR,
                                  markeredgewidth=2.2, linestyle='none', label='start',
                                  zorder=4)
        if self.goal is None:
            return [start_marker]
        goal_marker, = axes.plot([self.goal[0]], [self.goal[1]], '*', markersize=16,
                                 color=GOAL_COLOUR, markeredgecolor='black',
                                 markeredgewidth=0.6, linestyle='none',
                                 label='goal (pose in outline)', zorder=5)
        footprint = footprint_in_robot_frame()
        outline = PolyCollection(
            list(place({name: footprint[name] for name in ('chassis', 'nose')},
                       self.goal).values()),
            facecolors='none', edgecolors=GOAL_COLOUR, linewidths=1.2, linestyles=':',
            zorder=4.5)
        axes.add_collection(outline, autolim=False)
        markers = [start_marker, goal_marker, outline]
        if arrow:
            markers.append(axes.quiver(
                [self.goal[0]], [self.goal[1]], [math.cos(self.goal[2])],
                [math.sin(self.goal[2])], color=GOAL_COLOUR, angles='uv', scale_units='inches',
                scale=1.0 / ARROW_LENGTH_IN, width=0.005, headwidth=3.5, headlength=4.5,
                headaxislength=4.0, edgecolor='black', linewidth=0.4, zorder=5.5))
        return markers

    def _box_ratio(self, axes):
        """Return the height / width ratio of ``axes`` on the canvas."""
        box = axes.get_position()
        return (box.height * self.size_px[1]) / (box.width * self.size_px[0])

    def _set_overview_limits(self):
        """Fit the whole run, the goal and a margin, at equal aspect (metres)."""
        points = [self.run.robot_poses[:, :2], self.run.exact_poses[:, :2]]
        if self.goal is not None:
            points.append(np.array([self.goal[:2]]))
        xy = np.concatenate(points)
        xy = xy[np.isfinite(xy).all(axis=1)]
        low, high = xy.min(axis=0), xy.max(axis=0)
        centre, span = (low + high) / 2.0, high - low
        margin = max(0.1 * float(span.max()), 0.5)
        half = span / 2.0 + margin
        ratio = self._box_ratio(self.overview)
        half = np.array([max(half[0], half[1] / ratio), max(half[1], half[0] * ratio)])
        self.overview.set_xlim(centre[0] - half[0], centre[0] + half[0])
        self.overview.set_ylim(centre[1] - half[1], centre[1] + half[1])

    # ---- frames -------------------------------------------------------------------------

    def sample_index(self, time_s):
        """Return the index of the last sample at or before ``time_s`` (the first if none)."""
        return max(int(np.searchsorted(self.times_s, time_s, side='right')) - 1, 0)

    def pixel_of(self, x_m, y_m):
        """Return the (column, row) of the point (x, y) of frame I in the overview panel."""
        column, from_bottom = self.overview.transData.transform((x_m, y_m))
        return float(column), float(self.size_px[1] - from_bottom)

    def current_event(self, time_s):
        """Return the event line at ``time_s`` (``Readout.event``), shortened to fit."""
        event = self.readout.event(time_s)
        return self._one_line(event) if event else event

    def _one_line(self, text):
        """Return ``text`` shortened (an ellipsis at its end) to fit the event line."""
        renderer = self.canvas.get_renderer()
        limit = self.event_area.get_window_extent(renderer).width
        shown = text
        while True:
            self.event_text.set_text(shown)
            if self.event_text.get_window_extent(renderer).width <= limit or len(shown) < 4:
                return shown
            shown = shown[:-2].rstrip() + '…'

    def rest_at(self, time_s):
        """Return the compressed rest stretch ``(begin, end)`` that ``time_s`` shows, or None."""
        for begin, end in self.rests:
            if begin <= time_s <= begin + REST_SHOWN_S + 1e-9:
                return begin, end
        return None

    def frame_rgba(self, time_s):
        """Draw the frame of simulation time ``time_s``; return it as (H, W, 4) uint8."""
        index = self.sample_index(time_s)
        self.canvas.restore_region(self._background)
        centre = self.run.robot_poses[index, :2]
        if not np.all(np.isfinite(centre)):
            centre = np.array([np.mean(self.zoom.get_xlim()), np.mean(self.zoom.get_ylim())])
        half_w = self.zoom_width_m / 2.0
        half_h = half_w * self._zoom_box_ratio
        self.zoom.set_xlim(centre[0] - half_w, centre[0] + half_w)
        self.zoom.set_ylim(centre[1] - half_h, centre[1] + half_h)
        self.zoom_grid.set_segments(_grid_segments(centre, half_w, half_h, self.zoom_grid_m))
        self.zoom_frame.set_bounds(centre[0] - half_w, centre[1] - half_h, 2 * half_w,
                                   2 * half_h)
        draw = self.figure.draw_artist
        draw(self.zoom_grid)
        for artist in self._zoom_markers:
            draw(artist)
        for robot in self.robots:
            robot.update(index)
            for artist in robot.artists:
                if artist.get_visible():
                    draw(artist)
        draw(self.zoom_frame)
        rest = self.rest_at(time_s)
        if rest is not None:
            begin, end = rest
            self.rest_text.set_text(f'robot at rest for {end - begin:.1f} s: '
                                    f'{REST_SHOWN_S:g} s of it shown')
            draw(self.rest_text)
        event = self.current_event(time_s)
        if event != self._event_shown or self._event_pixels is None:
            self._event_shown = event
            self.event_text.set_text(event)
            draw(self.event_text)
            self._event_pixels = self.canvas.copy_from_bbox(self.event_area.bbox)
        else:
            self.canvas.restore_region(self._event_pixels)
        # The numbers change VALUES_RATE_HZ times a second (readable, and text is the
        # costly part of a frame): between changes their pixels are copied, not drawn.
        shown_s = self.start_s + math.floor((time_s - self.start_s) * VALUES_RATE_HZ
                                            + 1e-9) / VALUES_RATE_HZ
        if index == len(self.times_s) - 1:
            shown_s = time_s  # the end of the run: its final numbers
        values = self.readout.values(shown_s, self.sample_index(shown_s))
        if values != self.values_text.get_text() or self._values_pixels is None:
            self.values_text.set_text(values)
            draw(self.values_text)
            self._values_pixels = self.canvas.copy_from_bbox(self.info.bbox)
        else:
            self.canvas.restore_region(self._values_pixels)
        duration_s = float(self.times_s[-1]) - self.start_s
        done = (time_s - self.start_s) / duration_s if duration_s > 0 else 1.0
        self.progress.set_width(INFO_WIDTH * done)
        draw(self.progress)
        return np.asarray(self.canvas.buffer_rgba())


def _grid_segments(centre, half_w, half_h, step_m):
    """Return the zoom view's grid lines, every ``step_m`` metres, around ``centre``."""
    x_low, x_high = centre[0] - half_w, centre[0] + half_w
    y_low, y_high = centre[1] - half_h, centre[1] + half_h
    xs = np.arange(math.ceil(x_low / step_m), math.floor(x_high / step_m) + 1)
    ys = np.arange(math.ceil(y_low / step_m), math.floor(y_high / step_m) + 1)
    return ([((x * step_m, y_low), (x * step_m, y_high)) for x in xs]
            + [((x_low, y * step_m), (x_high, y * step_m)) for y in ys])
