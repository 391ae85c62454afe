"""
What the report says about each saved run: the parts every point shares.

Every number comes from the run folder (the metrics JSON and the trajectory CSV that the
run wrote) or from the library that computed it. The points have a module each
(``report_point1`` ... ``report_point4``); this one holds what they share: numbers and
poses as text, the metrics table, the simulator's parameters, the wheel kinematics and the
closed-form arc, the figures of a run folder, the task of a point, and ``run_blocks``
which puts a run's section together. Every text is a message of ``language`` (English in
the code, translated by the catalogue in force). No rclpy.
"""

from dataclasses import dataclass, field
import math
from pathlib import Path
import re

from p3dx_kinematics.handin.language import _, N_
from p3dx_kinematics.handin.report_blocks import (Equation, Figure, Heading, Link, Paragraph,
                                                  relative_path, Table)
from p3dx_kinematics.handin.report_tasks import TASKS
from p3dx_kinematics.runs.run_folder import VIDEO_NAME

# The order of the workshop's points; other scenarios follow in name order.
SCENARIO_ORDER = ('pose_calculator', 'teleop', 'profile', 'go_to_pose')
RUN_FOLDER_TIME = re.compile(r'(\d{4})(\d{2})(\d{2})-(\d{2})(\d{2})(\d{2})(?:-\d+)?(?:_(.+))?$')

# Metrics shown in the table, in this order: name, label, unit, format.
METRIC_ROWS = (
    ('outcome', N_('outcome'), '', 's'),
    ('sim_duration_s', N_('simulation time'), 's', '.2f'),
    ('time_to_goal_s', N_('time to goal'), 's', '.2f'),
    ('straight_line_bound_s', N_('straight-line bound (distance / max speed)'), 's', '.2f'),
    ('time_to_goal_ratio', N_('time to goal / bound'), '', '.3f'),
    ('goal_reached', N_('goal reached'), '', 's'),
    ('final_distance_to_goal_m', N_('final distance to the goal'), 'm', '.4f'),
    ('final_heading_error_to_goal_deg', N_('final heading error to the goal (θ − θ_g)'), '°',
     '.2f'),
    ('twin_time_to_goal_s', N_('ideal twin: time to goal'), 's', '.2f'),
    ('twin_final_distance_to_goal_m', N_('ideal twin: final distance to the goal'), 'm',
     '.4f'),
    ('profile_duration_s', N_('profile duration'), 's', '.2f'),
    ('profile_completed', N_('profile completed'), '', 's'),
    ('max_switch_delay_s', N_('largest segment switch delay'), 's', '.3f'),
    ('path_length_sim_m', N_('path length, simulated robot'), 'm', '.3f'),
    ('path_length_exact_m', N_('path length, exact model'), 'm', '.3f'),
    ('final_position_error_m', N_('final position error (simulated − exact)'), 'm', '.4f'),
    ('max_position_error_m', N_('largest position error'), 'm', '.4f'),
    ('rms_position_error_m', N_('RMS position error'), 'm', '.4f'),
    ('final_heading_error_deg', N_('final heading error (simulated − exact)'), '°', '.2f'),
    ('max_abs_heading_error_deg', N_('largest |heading error|'), '°', '.2f'),
    ('samples', N_('odom samples'), '', 'd'),
)

SIMULATOR_ROWS = (
    ('motor_model', N_('motor model (preset)'), ''),
    ('step_size_s', N_('physics step'), 's'),
    ('publish_rate_hz', N_('odom rate'), 'Hz'),
    ('wheel_radius_m', N_('wheel radius r'), 'm'),
    ('wheel_separation_m', N_('wheel separation 2l'), 'm'),
    ('max_wheel_speed_rad_s', N_('wheel speed limit'), 'rad/s'),
)

FIGURE_CAPTIONS = {
    'trajectory': N_('Paths in the global frame I'),
    'error': N_('Position error over simulation time'),
    'controller': N_('Controller state: ρ, α, β, heading error, v and ω'),
}
"""The figures of a run folder, in the order shown (the PDF may float one: report_pdf)."""

SHORT_OUTCOMES = {
    'completed': N_('completed'), 'interrupted': N_('interrupted'), 'aborted': N_('aborted'),
    'ended_by_user': N_('ended by the user'), 'unfinished': N_('unfinished'),
}
"""The outcomes in a word or two, for the list of runs on page 1."""
OUTCOMES = {
    'completed': N_('completed'),
    'interrupted': N_('interrupted by a signal ({detail})'),
    'aborted': N_('aborted: {detail}'),
    'ended_by_user': N_('ended by the user ({detail})'),
    'unfinished': N_('unfinished (the scenario node gave no final word)'),
}
"""How the report writes each outcome of a run (``RunRecording.outcome``)."""

USER_ENDINGS = (N_('the simulation was stopped'), N_('the driver quit teleop_keyboard'))
"""The reasons of ``runs.recording.ENDED_BY_USER_REASONS``, as messages of the catalogue."""


@dataclass
class ReportContext:
    """
    What the sections of one report share while it is put together.

    ``out_dir`` is the report's folder (paths are shown relative to it); ``sweep_path`` the
    page with the sweep of the default gains (or None); ``figures`` collects the figures
    the report draws itself, file name in ``out_dir`` -> matplotlib Figure or PNG bytes;
    ``shown`` remembers what is said once per report (the default gains' sweep).
    """

    out_dir: Path
    sweep_path: Path = None
    figures: dict = field(default_factory=dict)
    shown: set = field(default_factory=set)

    def shown_path(self, path):
        """Return ``path`` as the report shows it: relative to the report's folder."""
        return relative_path(path, self.out_dir)


def number(value):
    """Return a parameter as typed: ``2.0`` → ``2``, ``-3.5`` → ``-3.5`` (6 digits)."""
    if isinstance(value, bool):
        return _('yes') if value else _('no')
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return format(value, 'g') if math.isfinite(value) else str(value)
    return str(value)


def yes_no(holds):
    """Return the report's word for a condition that holds or not."""
    return _('yes') if holds else _('NO')


def pose_text(pose):
    """Return ``[x, y, θ]`` [m, m, rad] as text with θ also in degrees (and as a part of π)."""
    x, y, theta = (float(v) for v in pose)
    if abs(abs(theta) - math.pi) < 1e-9:  # wrapped into (-π, π], -π reads as π
        return _('[{x} m, {y} m, ±π rad] (θ = ±180°, facing −x)').format(
            x=f'{x:.4f}', y=f'{y:.4f}')
    return (f'[{x:.4f} m, {y:.4f} m, {theta:.4f} rad] (θ = {angle_as_pi(theta)}'
            f'{math.degrees(theta):.2f}°)')


def angle_as_pi(theta_rad, denominator=8):
    """Return ``'7π/8 = '`` when ``theta_rad`` is a multiple of π/``denominator``, else ''."""
    multiple = theta_rad * denominator / math.pi
    if abs(multiple - round(multiple)) > 1e-6 or round(multiple) == 0:
        return ''
    numerator = int(round(multiple))
    common = math.gcd(abs(numerator), denominator)
    numerator, below = numerator // common, denominator // common
    text = {1: 'π', -1: '−π'}.get(numerator, f'{numerator}π'.replace('-', '−'))
    return (text if below == 1 else f'{text}/{below}') + ' = '


def scenario_sort_key(scenario):
    """Return the sort key that puts scenarios in the workshop's order."""
    if scenario in SCENARIO_ORDER:
        return (SCENARIO_ORDER.index(scenario), scenario)
    return (len(SCENARIO_ORDER), scenario)


def outcome_text(metrics, detail=True):
    """Return how the run ended, in words: its outcome and (``detail``) the reason."""
    outcome = str(metrics.get('outcome', 'unfinished'))
    if not detail:
        return _(SHORT_OUTCOMES[outcome]) if outcome in SHORT_OUTCOMES else outcome
    reason = metrics.get(outcome) if outcome in ('interrupted', 'aborted', 'ended_by_user') \
        else None
    template = OUTCOMES.get(outcome)
    if template is None:
        return outcome
    return _(template).format(detail=_(str(reason)) if reason else '–')


def run_date(run):
    """Return when the run was saved, ``YYYY-MM-DD HH:MM:SS``, from its folder's name."""
    match = RUN_FOLDER_TIME.match(run.name)
    if match:
        year, month, day, hour, minute, second = match.groups()[:6]
        return f'{year}-{month}-{day} {hour}:{minute}:{second}'
    return '–'


def run_label(run):
    """Return the run's own name (``run_name:=``), or a dash when it has none."""
    match = RUN_FOLDER_TIME.match(run.name)
    return match.group(7) if match and match.group(7) else '–'


def metrics_table(metrics):
    """Return a Table of the known scalar metrics present in ``metrics`` (None skipped)."""
    rows = []
    for name, label, unit, spec in METRIC_ROWS:
        value = metrics.get(name)
        if value is None or isinstance(value, (dict, list)):
            continue
        if name == 'outcome':
            text = outcome_text(metrics)
        elif isinstance(value, bool) or spec == 's':
            text = number(value)
        else:
            text = format(value, spec) if spec != 'd' else str(int(value))
        rows.append((_(label), text, unit))
    return Table((_('metric'), _('value'), _('unit')), tuple(rows))


def simulator_blocks(metrics):
    """Return the blocks of the simulator preset and its physical parameters."""
    simulator = metrics.get('simulator')
    if not isinstance(simulator, dict):
        return [Paragraph(_('The run records no simulator (the exact model alone).'))]
    rows = [(_(label), number(simulator[name]), unit) for name, label, unit in SIMULATOR_ROWS
            if simulator.get(name) is not None]
    physical = simulator.get('physical_parameters') or {}
    rows.extend((name, number(value), '') for name, value in physical.items()
                if value is not None)
    return [Paragraph(_('Simulator p3dx_sim, motor model “{model}”; its physical parameters '
                        'as the run recorded them (the names carry the units; unset '
                        'parameters of other presets are omitted):').format(
                            model=simulator.get('motor_model'))),
            Table((_('parameter'), _('value'), _('unit')), tuple(rows))]


def figure_blocks(run):
    """Return a Figure per PNG of the run folder and a link to ``run.mp4`` when present."""
    blocks = []
    kinds = list(FIGURE_CAPTIONS)
    figures = []
    for path in run.figure_paths():
        kind = path.stem[len(run.scenario) + 1:] if path.stem.startswith(run.scenario) \
            else path.stem
        figures.append((kinds.index(kind) if kind in kinds else len(kinds), kind, path))
    for _order, kind, path in sorted(figures):  # in the order of FIGURE_CAPTIONS
        caption = _(FIGURE_CAPTIONS[kind]) if kind in FIGURE_CAPTIONS \
            else kind.replace('_', ' ')
        blocks.append(Figure(path, f'{caption} ({run.name}/{path.name})'))
    video = run.folder / VIDEO_NAME
    if video.is_file():
        blocks.append(Link(_('Video of the run ({name})').format(
            name=f'{run.name}/{VIDEO_NAME}'), video))
    return blocks


def wheel_kinematics_blocks(r_m, separation_m):
    """Return the wheel kinematics of the differential drive with r and l filled in."""
    half = separation_m / 2.0
    return [
        Paragraph(_('Wheel kinematics of the differential drive '
                    '(p3dx_kinematics/kinematics/wheel_model.py; φ̇ wheel speeds [rad/s], '
                    'positive forwards; v, ω the twist of the point P midway between the '
                    'wheels, in the robot frame R):')),
        Equation(r'r\,\dot{\varphi}_R = v + l\,\omega,\qquad r\,\dot{\varphi}_L = v - l\,\omega'),
        Equation(r'v = \dfrac{r\,(\dot{\varphi}_R + \dot{\varphi}_L)}{2},\qquad '
                 r'\omega = \dfrac{r\,(\dot{\varphi}_R - \dot{\varphi}_L)}{2\,l}'),
        Paragraph(_('with r = {r} m and l = {l} m (half the wheel separation 2l = {two_l} '
                    'm).').format(r=number(r_m), l=number(half), two_l=number(separation_m))),
    ]


def arc_blocks():
    """Return the closed-form SE(2) arc (p3dx_kinematics/kinematics/se2.py) as equations."""
    return [
        Paragraph(_('A twist [ẋ_R, ẏ_R, θ̇] held constant for t seconds moves the robot '
                    'along a circular arc; p3dx_kinematics/kinematics/se2.py integrates it in '
                    'closed form (the SE(2) exponential, the straight line as its limit '
                    'Δθ → 0), not by Euler steps. With Δθ = θ̇ t, the chord in the start '
                    'robot frame is:')),
        Equation(r'\Delta x_R = t\left(\dfrac{\sin\Delta\theta}{\Delta\theta}\,\dot{x}_R'
                 r' - \dfrac{1-\cos\Delta\theta}{\Delta\theta}\,\dot{y}_R\right),\qquad '
                 r'\Delta y_R = t\left(\dfrac{1-\cos\Delta\theta}{\Delta\theta}\,\dot{x}_R'
                 r' + \dfrac{\sin\Delta\theta}{\Delta\theta}\,\dot{y}_R\right)'),
        Paragraph(_('and the new pose in the global frame I, R(θ)⁻¹ turning robot-frame '
                    'vectors into frame I:')),
        Equation(r'x_1 = x_0 + \cos\theta_0\,\Delta x_R - \sin\theta_0\,\Delta y_R,\quad '
                 r'y_1 = y_0 + \sin\theta_0\,\Delta x_R + \cos\theta_0\,\Delta y_R,\quad '
                 r'\theta_1 = \theta_0 + \Delta\theta'),
        Paragraph(_('For the differential drive (ẏ_R = 0, ẋ_R = v, θ̇ = ω ≠ 0) this is the '
                    'familiar arc of radius v/ω:')),
        Equation(r'x_1 = x_0 + \dfrac{v}{\omega}\left(\sin(\theta_0 + \omega t) - \sin\theta_0'
                 r'\right),\qquad y_1 = y_0 - \dfrac{v}{\omega}\left(\cos(\theta_0 + \omega t)'
                 r' - \cos\theta_0\right)'),
    ]


def simulator_geometry(metrics):
    """Return ``(r [m], 2l [m])`` the run used (its limits, else its simulator), or None."""
    simulator = metrics.get('simulator') or {}
    limits = metrics.get('limits') or {}
    r_m = limits.get('wheel_radius_m', simulator.get('wheel_radius_m'))
    separation_m = limits.get('wheel_separation_m', simulator.get('wheel_separation_m'))
    return r_m, separation_m


def run_header(run, context):
    """Return the paragraph that names the run folder (relative) and how the run ended."""
    return Paragraph(_('Run folder: {folder} (saved {date}); outcome: {outcome}.').format(
        folder=context.shown_path(run.folder), date=run_date(run),
        outcome=outcome_text(run.metrics)))


def point_title(scenario):
    """Return the heading of a scenario's section: its point, title and scenario name."""
    task = TASKS.get(scenario)
    if task is None:
        return _('Scenario {scenario}').format(scenario=scenario)
    return _('Point {point}: {title} ({scenario})').format(
        point=task.point, title=_(task.title), scenario=scenario)


def task_blocks(scenario):
    """Return the task of the scenario's point: the original wording and a summary."""
    task = TASKS.get(scenario)
    if task is None:
        return [Paragraph(_('Scenario {scenario}: not one of the workshop points.').format(
            scenario=scenario))]
    return [Heading(3, _('Task')),
            Paragraph(_('Point {point} of the workshop, as the assignment states it:').format(
                point=task.point)),
            Paragraph(f'“{task.original}”'),
            Paragraph(_('In short: {summary}').format(summary=_(task.summary)))]


def events_table(events):
    """Return the table of a run's events (their labels as the run recorded them)."""
    return Table((_('t [s]'), _('event (as the run recorded it)')),
                 tuple((f'{e.get("t_s", math.nan):.2f}', str(e.get('label', '')))
                       for e in events))
