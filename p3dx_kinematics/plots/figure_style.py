"""
What the figures of a run share: colours, sizes, titles, time marks, event marks, axes.

The trajectory figure (``trajectory_figure``), the error figure (``error_figure``), the
controller figure, the live window and the video all draw with these, so that a run looks
the same in each. No rclpy, no pyplot: plain ``matplotlib.figure.Figure`` objects.
"""

import math
import textwrap
import threading

import matplotlib
from matplotlib.figure import Figure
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


def widen_axis(ax, axis, headroom, from_left):
    """Widen one axis' limits by ``headroom`` of their span: to the right/top or both ways."""
    get, set_ = (ax.get_xlim, ax.set_xlim) if axis == 'x' else (ax.get_ylim, ax.set_ylim)
    low, high = get()
    extra = headroom * (high - low)
    if from_left:
        set_(low, high + extra, auto=True)
    else:
        set_(low - 0.5 * extra, high + 0.5 * extra, auto=True)


def outside_view(ax, xy):
    """Return whether any finite point of the (N, 2) array ``xy`` is outside ``ax``'s view."""
    xy = xy[np.isfinite(xy).all(axis=1)]
    if not len(xy):
        return False
    (x_low, x_high), (y_low, y_high) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    return bool(xy[:, 0].min() < x_low or xy[:, 0].max() > x_high
                or xy[:, 1].min() < y_low or xy[:, 1].max() > y_high)


def keep_band_free(ax, line, band):
    """Raise the top of ``ax`` so that ``line`` stays below the top ``band`` of its height."""
    values = np.asarray(line.get_ydata(), dtype=float)
    values = values[np.isfinite(values)]
    if not len(values):
        return
    bottom, top = ax.get_ylim()
    needed = bottom + (values.max() - bottom) / (1.0 - band)
    if needed > top:
        ax.set_ylim(bottom, needed, auto=True)


def floor_span(ax, min_span, from_zero):
    """Set the y limits to at least ``min_span``; from zero, or centred on the data."""
    bottom, top = ax.get_ylim()
    if from_zero:
        ax.set_ylim(0.0, max(top, min_span), auto=True)
    elif top - bottom < min_span:
        middle = 0.5 * (top + bottom)
        ax.set_ylim(middle - 0.5 * min_span, middle + 0.5 * min_span, auto=True)
