"""
The video of a saved run: the robot driving its path, frame by frame, into an MP4.

``render_video(run, out_path)`` draws a SavedRun (``run_folder.load_run``) at ``fps`` frames
per second of video, ``speed`` seconds of simulation time per second of video, and pipes
the raw RGBA frames into ffmpeg (libx264, yuv420p: every player opens it). The ffmpeg is
the one of the ``imageio-ffmpeg`` wheel (or ``IMAGEIO_FFMPEG_EXE``, or one on the PATH);
when none can be found an animated GIF is written with Pillow instead, at most
``GIF_MAX_FPS`` frames per second and ``GIF_MAX_WIDTH_PX`` wide, and the result says so
in its ``warning``.

A frame (``ReplayFrames``): on the left the whole run in the global frame I (x, y in
metres, equal aspect) with the start, the goal, the trail of the robot so far, the robot
to scale with a heading arrow, and the exact model (the ideal twin of go_to_pose) as an
outline; on the right the same scene zoomed on the robot and following it (a third of
the overview wide, 1.2 to 3 m), the legend, and the sim time, v and omega of the sample
shown, the distance to the goal, then the scenario's current event on one line of its own
(shortened with an ellipsis, never wrapped over the numbers) above the progress bar. A
teleop run shows instead the speed setting in the numbers and, large, the key in force
("key w: forward", from the run's events). A run of the exact model alone (no ``sim_*``
columns) shows the exact robot as the robot. Each frame shows the last recorded sample at
or before its time (no interpolation): the robot is where the CSV says.

Stretches of more than ``REST_MIN_S`` with the robot at rest (neither moving nor turning)
are compressed: the video shows ``REST_SHOWN_S`` of each, with a banner that says how long
the robot stood still, then goes on where it moves again (the sim time shown jumps).

Fast enough for a 53 s run at 20 fps and 1280 x 720 in well under 20 s on two cores
(``bench/bench_replay.py``): everything that does not move (axes, ticks, grid, labels,
legend, start, goal) is drawn once into a background; a frame restores it and draws the
moving artists over it (``draw_artist``) on the Agg canvas, whose buffer goes to ffmpeg as
it is. The file appears whole or not at all: it is written to a temporary file in the
target's folder and renamed (``os.replace``) once ffmpeg has finished. No rclpy.
"""

from dataclasses import dataclass
from fractions import Fraction
import math
import os
from pathlib import Path
import shutil
import subprocess
import tempfile
import textwrap

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.robot_footprint import footprint_in_robot_frame, place
from p3dx_kinematics.plots.figure_style import (
    EXACT_COLOUR, GOAL_COLOUR, RENDER_LOCK, SCENARIO_NAMES, SIM_COLOUR, START_COLOUR)
from p3dx_kinematics.runs.run_folder import load_run
from p3dx_kinematics.teleop.commands import is_speed_event, parse_speed_event

VIDEO_SIZE_PX = (1280, 720)
DEFAULT_FPS = 20.0
VALUES_RATE_HZ = 5.0
"""How often [1/s of sim time] the numbers under the legend change: readable, and cheaper."""
END_HOLD_S = 2.0
"""How long [s of video] the last frame stays, so that the end of the run can be read."""
FPS_RANGE = (1.0, 60.0)
SPEED_RANGE = (0.05, 100.0)
WIDTH_RANGE_PX = (320, 3840)
HEIGHT_RANGE_PX = (180, 2160)
DEFAULT_NAME = 'run.mp4'
# The layout is designed at 1280 px = 12.8 in at 100 dpi; other sizes scale the dpi, so
# text and lines keep their proportions.
DESIGN_WIDTH_IN = 12.8
# The zoom view is a third of the overview wide, from 1.2 m (the robot and a margin) to 3 m;
# its grid 0.5 m, or 0.25 m in a view narrower than 2 m.
ZOOM_WIDTH_RANGE_M = (1.2, 3.0)
GIF_MAX_FPS = 10.0
GIF_MAX_WIDTH_PX = 640
# libx264 settings: 'ultrafast' leaves the renderer most of two cores (about 7 s of CPU for
# a 53 s run, 'veryfast' 10 s); flat colours and thin lines stay sharp at crf 20, about
# 8 MB a minute of video.
X264_PRESET = 'ultrafast'
X264_CRF = 20
TITLE_WIDTH_CHARS = 110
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


class VideoError(RuntimeError):
    """ffmpeg failed (not a user mistake): the message has its exit code and last lines."""


class VideoAborted(Exception):
    """The caller's ``should_abort()`` said stop (a third Ctrl-C): no video was written."""


@dataclass
class VideoResult:
    """What ``render_video`` wrote: path, 'mp4' or 'gif', frames, fps, size, a warning."""

    path: Path
    video_format: str
    frames: int
    fps: float
    size_px: tuple
    warning: str = None

    @property
    def duration_s(self):
        """Return the length of the video [s] (frames / fps)."""
        return self.frames / self.fps


def find_ffmpeg():
    """
    Return the path of an ffmpeg executable, or None when there is none.

    imageio-ffmpeg's lookup: ``IMAGEIO_FFMPEG_EXE``, the binary inside the wheel, then an
    ffmpeg on the PATH; without the wheel, only the PATH.
    """
    try:
        import imageio_ffmpeg
    except ImportError:
        return shutil.which('ffmpeg')
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


def check_options(fps, speed, size_px):
    """Raise InputError naming the option when fps, speed or size cannot make a video."""
    fps, speed = float(fps), float(speed)
    if not (math.isfinite(fps) and FPS_RANGE[0] <= fps <= FPS_RANGE[1]):
        raise InputError(f'--fps {fps:g}: expected frames per second from {FPS_RANGE[0]:g} '
                         f'to {FPS_RANGE[1]:g}, e.g. --fps 20')
    if not (math.isfinite(speed) and SPEED_RANGE[0] <= speed <= SPEED_RANGE[1]):
        raise InputError(f'--speed {speed:g}: expected seconds of simulation per second of '
                         f'video from {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g}, e.g. --speed 2')
    width, height = size_px
    if not (WIDTH_RANGE_PX[0] <= width <= WIDTH_RANGE_PX[1]
            and HEIGHT_RANGE_PX[0] <= height <= HEIGHT_RANGE_PX[1]
            and width % 2 == 0 and height % 2 == 0):
        raise InputError(f'--size {width}x{height}: expected an even width from '
                         f'{WIDTH_RANGE_PX[0]} to {WIDTH_RANGE_PX[1]} and an even height '
                         f'from {HEIGHT_RANGE_PX[0]} to {HEIGHT_RANGE_PX[1]} pixels '
                         '(yuv420p), e.g. --size 1280x720')


def frame_times_s(start_s, duration_s, fps, speed, rests=()):
    """
    Return the simulation time [s] of every frame.

    Frame k shows ``start_s + k * speed / fps``; the last frame shows the end of the run,
    so a run of D seconds gives ceil(D * fps / speed) + 1 frames. Of each ``rests``
    stretch ``(begin, end)`` [s] only the first REST_SHOWN_S are shown: the frames after
    it and before ``end`` are left out.
    """
    step_s = speed / fps
    count = int(math.ceil(duration_s / step_s - 1e-9)) + 1 if duration_s > 0.0 else 1
    times = np.minimum(start_s + step_s * np.arange(count), start_s + duration_s)
    keep = np.ones(len(times), dtype=bool)
    for begin, end in rests:
        keep &= ~((times > begin + REST_SHOWN_S + 1e-9) & (times < end - 1e-9))
    return times[keep]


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
        events = sorted((float(e['t_s']), str(e['label']))
                        for e in run.metrics.get('events') or []
                        if isinstance(e, dict) and 't_s' in e and 'label' in e)
        self.teleop = run.scenario == 'teleop'
        # A teleop run: its keys in the event line, its speed settings among the numbers.
        self._events = [e for e in events if not (self.teleop and is_speed_event(e[1]))]
        self._speeds = [(t, parse_speed_event(label)[0]) for t, label in events
                        if self.teleop and is_speed_event(label)
                        and parse_speed_event(label) is not None]
        initial = run.metrics.get('initial_speed_m_s', run.metrics.get('speed_m_s'))
        self._initial_speed = float(initial) if isinstance(initial, (int, float)) else None
        self.rests = rest_stretches(self.times_s, run.robot_poses)
        goal = run.metrics.get('goal')
        self.goal = (tuple(float(v) for v in goal)
                     if isinstance(goal, (list, tuple)) and len(goal) == 3 else None)
        self._twist, self._twist_label = self._twist_columns()
        self._build()
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(self.figure.bbox)
        shape = np.asarray(self.canvas.buffer_rgba()).shape
        if shape[:2] != (height, width):
            raise RuntimeError(f'canvas is {shape[1]}x{shape[0]}, expected {width}x{height}')

    def _twist_columns(self):
        """Return (v [m/s], omega [rad/s]) per sample and what they are, or (None, '')."""
        for v_name, omega_name, label in (('sim_v_m_s', 'sim_omega_rad_s', 'measured'),
                                          ('v_cmd_m_s', 'omega_cmd_rad_s', 'commanded')):
            v, omega = self.run.column(v_name), self.run.column(omega_name)
            if np.isfinite(v).any():
                return np.column_stack((v, omega)), label
        return None, ''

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
        duration_s = float(self.times_s[-1]) - self.start_s
        labels = [('t', f's of {duration_s:.2f} s sim time'), ('x, y', 'm (frame I)'),
                  ('theta', 'deg')]
        if self._twist is not None:
            labels += [('v', f'm/s ({self._twist_label})'), ('omega', 'rad/s')]
        if self.teleop and self._initial_speed is not None:
            labels.append(('speed set', 'm/s (keys + -, window)'))
        if self.goal is not None:
            labels.append(('to goal', 'm'))
        self._error = self.run.column('position_error_m') if simulated else None
        if self._error is not None and not np.isfinite(self._error).any():
            self._error = None
        if self._error is not None:
            labels.append(('error', 'm (robot to exact model)'))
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
        """
        Return the line of the last event at or before ``time_s``, or ''.

        A teleop run's keys read as they were recorded ("key w: forward"), before the
        first one "no key pressed yet". One line, shortened with an ellipsis to fit.
        """
        current = [label for event_s, label in self._events if event_s <= time_s]
        if not current:
            return 'no key pressed yet' if self.teleop else ''
        return self._one_line(current[-1])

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

    def speed_setting(self, time_s):
        """Return the teleop speed setting [m/s] in force at ``time_s`` (None: unknown)."""
        current = [speed for event_s, speed in self._speeds if event_s <= time_s]
        return current[-1] if current else self._initial_speed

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
        values = self._values(shown_s, self.sample_index(shown_s))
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

    def _values(self, time_s, index):
        """Return the numbers of the info panel, one a line (as its labels)."""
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


def _grid_segments(centre, half_w, half_h, step_m):
    """Return the zoom view's grid lines, every ``step_m`` metres, around ``centre``."""
    x_low, x_high = centre[0] - half_w, centre[0] + half_w
    y_low, y_high = centre[1] - half_h, centre[1] + half_h
    xs = np.arange(math.ceil(x_low / step_m), math.floor(x_high / step_m) + 1)
    ys = np.arange(math.ceil(y_low / step_m), math.floor(y_high / step_m) + 1)
    return ([((x * step_m, y_low), (x * step_m, y_high)) for x in xs]
            + [((x_low, y * step_m), (x_high, y * step_m)) for y in ys])


# ---- writing -------------------------------------------------------------------------------


class _Mp4Encoder:
    """An ffmpeg process that encodes raw RGBA frames from its stdin to H.264 in an MP4."""

    def __init__(self, ffmpeg, path, size_px, fps):
        width, height = size_px
        rate = str(Fraction(fps).limit_denominator(1001))
        command = [
            ffmpeg, '-hide_banner', '-loglevel', 'error', '-y',
            '-f', 'rawvideo', '-pix_fmt', 'rgba', '-s', f'{width}x{height}',
            '-framerate', rate, '-i', 'pipe:0', '-an',
            '-c:v', 'libx264', '-preset', X264_PRESET, '-crf', str(X264_CRF),
            '-pix_fmt', 'yuv420p', '-movflags', '+faststart', '-f', 'mp4', str(path)]
        self._stderr = tempfile.TemporaryFile()
        try:
            # A session of its own: Ctrl-C reaches this process only, which ends ffmpeg.
            self._process = subprocess.Popen(command, stdin=subprocess.PIPE,
                                             stdout=subprocess.DEVNULL, stderr=self._stderr,
                                             start_new_session=True)
        except OSError as error:
            self._stderr.close()
            raise VideoError(f'cannot start ffmpeg {ffmpeg!r} ({error})') from error

    def write(self, frame):
        try:
            self._process.stdin.write(frame)
        except (BrokenPipeError, OSError):
            self._process.wait()
            raise VideoError(self._failure()) from None

    def close(self):
        """Finish the file; raise VideoError if ffmpeg failed."""
        try:
            self._process.stdin.close()
        except OSError:
            pass
        try:
            if self._process.wait() != 0:
                raise VideoError(self._failure())
        finally:
            self._stderr.close()

    def kill(self):
        """End ffmpeg at once (an error or an interruption while frames were written)."""
        if self._process.poll() is None:
            self._process.kill()
        self._process.wait()
        self._stderr.close()

    def _failure(self):
        self._stderr.seek(0)
        lines = self._stderr.read().decode('utf-8', 'replace').strip().splitlines()
        return (f'ffmpeg exited with code {self._process.returncode}'
                + (f': {" / ".join(lines[-3:])}' if lines else ''))


class _GifEncoder:
    """Frames kept as palette images, saved as one animated GIF by Pillow at the end."""

    def __init__(self, path, fps):
        self._path = path
        self._duration_ms = int(round(1000.0 / fps))
        self._frames = []
        self._palette = None

    def write(self, frame):
        from PIL import Image

        image = Image.fromarray(np.ascontiguousarray(frame[:, :, :3]))
        if self._palette is None:
            # One palette, from the first frame (the plot's colours), for every frame.
            self._palette = image.quantize(colors=256)
        self._frames.append(image.quantize(palette=self._palette, dither=Image.Dither.NONE))

    def close(self):
        self._frames[0].save(self._path, format='GIF', save_all=True,
                             append_images=self._frames[1:], duration=self._duration_ms,
                             loop=0)
        self._frames = []

    def kill(self):
        self._frames = []


def default_output(run_folder):
    """Return the default video path of a run folder: ``<run folder>/run.mp4``."""
    return Path(run_folder) / DEFAULT_NAME


def render_video(run, out_path, fps=DEFAULT_FPS, speed=1.0, size_px=VIDEO_SIZE_PX,
                 should_abort=None, ffmpeg_finder=None):
    """
    Render ``run`` (a SavedRun) into ``out_path`` (.mp4, or .gif); return a VideoResult.

    ``fps`` frames per second of video, ``speed`` seconds of simulation per second of
    video, ``size_px`` (width, height); the last frame is held for END_HOLD_S more.
    ``should_abort()``, if given, is asked before each frame; True raises VideoAborted.
    Without an ffmpeg (``ffmpeg_finder()`` returns None; default ``find_ffmpeg``) an .mp4
    target becomes a GIF beside it (``run.gif``), with a warning in the result.
    Raises InputError for bad options or an unwritable target, VideoError when ffmpeg
    fails; in every failure the target is left as it was and no temporary file remains.
    """
    check_options(fps, speed, size_px)
    fps, speed, size_px = float(fps), float(speed), tuple(int(v) for v in size_px)
    out_path = Path(out_path).expanduser()
    suffix = out_path.suffix.lower()
    if suffix not in ('.mp4', '.gif'):
        raise InputError(f'--out {str(out_path)!r}: expected a file name ending in .mp4 '
                         '(or .gif)')
    warning = None
    ffmpeg = (ffmpeg_finder or find_ffmpeg)() if suffix == '.mp4' else None
    if suffix == '.mp4' and ffmpeg is None:
        out_path = out_path.with_suffix('.gif')
        suffix = '.gif'
        warning = 'no ffmpeg found (pip install imageio-ffmpeg): wrote an animated GIF'
    if suffix == '.gif':
        fps = min(fps, GIF_MAX_FPS)
        if size_px[0] > GIF_MAX_WIDTH_PX:
            scale = GIF_MAX_WIDTH_PX / size_px[0]
            size_px = (GIF_MAX_WIDTH_PX, 2 * int(round(size_px[1] * scale / 2.0)))
        if warning:
            warning += f' at {size_px[0]}x{size_px[1]}, {fps:g} fps instead: {out_path}'
    temp_path = _temporary_file(out_path)
    encoder = None
    try:
        # Frame by frame under the lock that matplotlib's shared fonts need, so that a live
        # window in another thread goes on drawing between two frames.
        with RENDER_LOCK:
            frames = ReplayFrames(run, size_px)
        times = frame_times_s(frames.start_s, float(run.times_s[-1]) - frames.start_s,
                              fps, speed, frames.rests)
        encoder = (_Mp4Encoder(ffmpeg, temp_path, size_px, fps) if suffix == '.mp4'
                   else _GifEncoder(temp_path, fps))
        for time_s in times:
            if should_abort is not None and should_abort():
                raise VideoAborted(f'{out_path}: video aborted, not written')
            with RENDER_LOCK:
                frame = frames.frame_rgba(time_s)
            encoder.write(frame)
        hold_frames = int(round(END_HOLD_S * fps))
        for _ in range(hold_frames):
            encoder.write(frame)
        finished, encoder = encoder, None
        finished.close()
        with open(temp_path, 'rb') as stream:
            os.fsync(stream.fileno())
        os.chmod(temp_path, 0o644)
        try:
            os.replace(temp_path, out_path)
        except OSError as error:
            raise InputError(f'cannot write {str(out_path)!r} ({error.strerror or error})') \
                from None
        temp_path = None
    finally:
        if encoder is not None:
            encoder.kill()
        if temp_path is not None:
            try:
                os.unlink(temp_path)
            except OSError:
                pass
    return VideoResult(path=out_path, video_format=suffix[1:], frames=len(times) + hold_frames,
                       fps=fps, size_px=size_px, warning=warning)


def _temporary_file(out_path):
    """Create the temporary file beside ``out_path``; raise InputError if it cannot be."""
    folder = out_path.parent
    if not folder.is_dir():
        raise InputError(f'{str(out_path)!r}: no folder {str(folder)!r} to write the video '
                         'into')
    try:
        descriptor, temp_path = tempfile.mkstemp(dir=folder, prefix=f'.{out_path.name}.',
                                                 suffix='.tmp')
    except OSError as error:
        raise InputError(f'cannot write {str(out_path)!r} ({error.strerror or error}); '
                         'expected a writable folder') from error
    os.close(descriptor)
    return temp_path


def render_run_folder(folder, out_path=None, **options):
    """Load the run folder ``folder`` and render it (default ``<folder>/run.mp4``)."""
    run = load_run(folder)
    return render_video(run, out_path or default_output(run.folder), **options)
