"""
What the report says about each saved run: task, parameters, equations, metrics, figures.

Every number comes from the run folder (the metrics JSON and the trajectory CSV that the
run wrote) or, for the step-by-step working of point 1, from the library that computed it
(``motion_sequence``, ``pose_calculator.format_steps``) fed with the motions saved in the
metrics. The equations are those of the modules that ran: ``wheel_model`` (wheel
kinematics), ``se2`` (the closed-form arc), ``polar_control`` (the polar law, its
saturation and its stability conditions). The gain sweep's table is read from
``docs/go_to_pose.md`` in a source checkout (``bench/sweep_gains.py`` prints it; the sweep
takes minutes, so the report never reruns it). No rclpy.
"""

import math
from pathlib import Path
import re

from p3dx_kinematics.control.polar_control import PolarGains
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.report_blocks import (Equation, Figure, Heading, Link, Paragraph,
                                                  Preformatted, Table)
from p3dx_kinematics.handin.report_tasks import TASKS
from p3dx_kinematics.kinematics.motion_sequence import METHODS, Motion, solve_motions
from p3dx_kinematics.package_paths import source_checkout_root

# The order of the workshop's points; other scenarios follow in name order.
SCENARIO_ORDER = ('pose_calculator', 'teleop', 'profile', 'go_to_pose')
VIDEO_NAME = 'run.mp4'
SWEEP_SOURCE = Path('docs') / 'go_to_pose.md'
SWEEP_HEADING = '## How the default gains were chosen'

# Metrics shown in the table, in this order: name, label, unit, format.
METRIC_ROWS = (
    ('outcome', 'outcome', '', 's'),
    ('sim_duration_s', 'simulation time', 's', '.2f'),
    ('time_to_goal_s', 'time to goal', 's', '.2f'),
    ('straight_line_bound_s', 'straight-line bound (distance / max speed)', 's', '.2f'),
    ('time_to_goal_ratio', 'time to goal / bound', '', '.3f'),
    ('goal_reached', 'goal reached', '', 's'),
    ('final_distance_to_goal_m', 'final distance to the goal', 'm', '.4f'),
    ('final_heading_error_to_goal_deg', 'final heading error to the goal (θ − θ_g)', '°', '.2f'),
    ('twin_time_to_goal_s', 'ideal twin: time to goal', 's', '.2f'),
    ('twin_final_distance_to_goal_m', 'ideal twin: final distance to the goal', 'm', '.4f'),
    ('profile_duration_s', 'profile duration', 's', '.2f'),
    ('profile_completed', 'profile completed', '', 's'),
    ('max_switch_delay_s', 'largest segment switch delay', 's', '.3f'),
    ('path_length_sim_m', 'path length, simulated robot', 'm', '.3f'),
    ('path_length_exact_m', 'path length, exact model', 'm', '.3f'),
    ('final_position_error_m', 'final position error (simulated − exact)', 'm', '.4f'),
    ('max_position_error_m', 'largest position error', 'm', '.4f'),
    ('rms_position_error_m', 'RMS position error', 'm', '.4f'),
    ('final_heading_error_deg', 'final heading error (simulated − exact)', '°', '.2f'),
    ('max_abs_heading_error_deg', 'largest |heading error|', '°', '.2f'),
    ('samples', 'odom samples', '', 'd'),
    ('euler_minus_exact_position_m', 'Euler − exact, final position', 'm', '.4f'),
)

SIMULATOR_ROWS = (
    ('motor_model', 'motor model (preset)', ''),
    ('step_size_s', 'physics step', 's'),
    ('publish_rate_hz', 'odom rate', 'Hz'),
    ('wheel_radius_m', 'wheel radius r', 'm'),
    ('wheel_separation_m', 'wheel separation 2l', 'm'),
    ('max_wheel_speed_rad_s', 'wheel speed limit', 'rad/s'),
)

LIMIT_ROWS = (
    ('max_linear_speed_m_s', 'limit of |v|', 'm/s'),
    ('max_angular_speed_rad_s', 'limit of |ω|', 'rad/s'),
    ('max_wheel_speed_rad_s', 'limit of each wheel speed', 'rad/s'),
    ('wheel_radius_m', 'wheel radius r', 'm'),
    ('wheel_separation_m', 'wheel separation 2l', 'm'),
    ('position_tolerance_m', 'position tolerance (then turn in place)', 'm'),
    ('heading_tolerance_rad', 'heading tolerance', 'rad'),
    ('turn_gain_1_s', 'turn-in-place gain k_turn', '1/s'),
    ('allow_reverse', 'drive backwards when the goal is behind', ''),
    ('control_rate_hz', 'control rate (sim time)', 'Hz'),
    ('timeout_s', 'timeout (sim time)', 's'),
)

FIGURE_CAPTIONS = {
    'trajectory': 'Paths in the global frame I',
    'error': 'Position error over simulation time',
    'controller': 'Controller state: ρ, α, β, heading error, v and ω',
}


def number(value):
    """Return a parameter as typed: ``2.0`` → ``2``, ``-3.5`` → ``-3.5`` (6 digits)."""
    if isinstance(value, bool):
        return 'yes' if value else 'no'
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return format(value, 'g') if math.isfinite(value) else str(value)
    return str(value)


def pose_text(pose):
    """Return ``[x, y, θ]`` [m, m, rad] as text with θ also in degrees (and as a part of π)."""
    x, y, theta = (float(v) for v in pose)
    if abs(abs(theta) - math.pi) < 1e-9:  # wrapped into (-π, π], -π reads as π
        return f'[{x:.4f} m, {y:.4f} m, ±π rad] (θ = ±180°, facing −x)'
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


def metrics_table(metrics):
    """Return a Table of the known scalar metrics present in ``metrics`` (None skipped)."""
    rows = []
    for name, label, unit, spec in METRIC_ROWS:
        value = metrics.get(name)
        if value is None or isinstance(value, (dict, list)):
            continue
        if isinstance(value, bool) or spec == 's':
            text = number(value)
        else:
            text = format(value, spec) if spec != 'd' else str(int(value))
        rows.append((label, text, unit))
    return Table(('metric', 'value', 'unit'), tuple(rows))


def simulator_blocks(metrics):
    """Return the blocks of the simulator preset and its physical parameters."""
    simulator = metrics.get('simulator')
    if not isinstance(simulator, dict):
        return [Paragraph('The run records no simulator (the exact model alone).')]
    rows = [(label, number(simulator[name]), unit) for name, label, unit in SIMULATOR_ROWS
            if simulator.get(name) is not None]
    physical = simulator.get('physical_parameters') or {}
    rows.extend((name, number(value), '') for name, value in physical.items()
                if value is not None)
    return [Paragraph(f'Simulator p3dx_sim, motor model “{simulator.get("motor_model")}”; '
                      'its physical parameters as the run recorded them (the names carry '
                      'the units; unset parameters of other presets are omitted):'),
            Table(('parameter', 'value', 'unit'), tuple(rows))]


def figure_blocks(run):
    """Return a Figure per PNG of the run folder and a link to ``run.mp4`` when present."""
    blocks = []
    kinds = list(FIGURE_CAPTIONS)
    figures = []
    for path in run.figure_paths():
        kind = path.stem[len(run.scenario) + 1:] if path.stem.startswith(run.scenario) \
            else path.stem
        figures.append((kinds.index(kind) if kind in kinds else len(kinds), kind, path))
    for _order, kind, path in sorted(figures):  # paths first, then errors, then the rest
        caption = FIGURE_CAPTIONS.get(kind, kind.replace('_', ' '))
        blocks.append(Figure(path, f'{caption} ({run.name}/{path.name})'))
    video = run.folder / VIDEO_NAME
    if video.is_file():
        blocks.append(Link(f'Video of the run ({run.name}/{VIDEO_NAME})', video))
    return blocks


def wheel_kinematics_blocks(r_m, separation_m):
    """Return the wheel kinematics of the differential drive with r and l filled in."""
    half = separation_m / 2.0
    return [
        Paragraph('Wheel kinematics of the differential drive '
                  '(p3dx_kinematics/kinematics/wheel_model.py; φ̇ wheel speeds [rad/s], '
                  'positive forwards; v, ω the twist of the point P midway between the wheels, '
                  'in the robot frame R):'),
        Equation(r'r\,\dot{\varphi}_R = v + l\,\omega,\qquad r\,\dot{\varphi}_L = v - l\,\omega'),
        Equation(r'v = \dfrac{r\,(\dot{\varphi}_R + \dot{\varphi}_L)}{2},\qquad '
                 r'\omega = \dfrac{r\,(\dot{\varphi}_R - \dot{\varphi}_L)}{2\,l}'),
        Paragraph(f'with r = {number(r_m)} m and l = {number(half)} m (half the wheel '
                  f'separation 2l = {number(separation_m)} m).'),
    ]


def arc_blocks():
    """Return the closed-form SE(2) arc (p3dx_kinematics/kinematics/se2.py) as equations."""
    return [
        Paragraph('A twist [ẋ_R, ẏ_R, θ̇] held constant for t seconds moves the robot along '
                  'a circular arc; p3dx_kinematics/kinematics/se2.py integrates it in closed '
                  'form (the SE(2) exponential, the straight line as its limit Δθ → 0), not by '
                  'Euler steps. With Δθ = θ̇ t, the chord in the start robot frame is:'),
        Equation(r'\Delta x_R = t\left(\dfrac{\sin\Delta\theta}{\Delta\theta}\,\dot{x}_R'
                 r' - \dfrac{1-\cos\Delta\theta}{\Delta\theta}\,\dot{y}_R\right),\qquad '
                 r'\Delta y_R = t\left(\dfrac{1-\cos\Delta\theta}{\Delta\theta}\,\dot{x}_R'
                 r' + \dfrac{\sin\Delta\theta}{\Delta\theta}\,\dot{y}_R\right)'),
        Paragraph('and the new pose in the global frame I, R(θ)⁻¹ turning robot-frame vectors '
                  'into frame I:'),
        Equation(r'x_1 = x_0 + \cos\theta_0\,\Delta x_R - \sin\theta_0\,\Delta y_R,\quad '
                 r'y_1 = y_0 + \sin\theta_0\,\Delta x_R + \cos\theta_0\,\Delta y_R,\quad '
                 r'\theta_1 = \theta_0 + \Delta\theta'),
        Paragraph('For the differential drive (ẏ_R = 0, ẋ_R = v, θ̇ = ω ≠ 0) this is the '
                  'familiar arc of radius v/ω:'),
        Equation(r'x_1 = x_0 + \dfrac{v}{\omega}\left(\sin(\theta_0 + \omega t) - \sin\theta_0'
                 r'\right),\qquad y_1 = y_0 - \dfrac{v}{\omega}\left(\cos(\theta_0 + \omega t)'
                 r' - \cos\theta_0\right)'),
    ]


def _simulator_geometry(metrics):
    simulator = metrics.get('simulator') or {}
    limits = metrics.get('limits') or {}
    r_m = limits.get('wheel_radius_m', simulator.get('wheel_radius_m'))
    separation_m = limits.get('wheel_separation_m', simulator.get('wheel_separation_m'))
    return r_m, separation_m


def run_header(run):
    """Return the paragraph that names the run folder and how the run ended."""
    title = run.metrics.get('title')
    return Paragraph(f'Run folder: {run.folder}' + (f' — {title}.' if title else '.'))


def task_blocks(scenario):
    """Return the task of the scenario's point: the original wording and a summary."""
    task = TASKS.get(scenario)
    if task is None:
        return [Paragraph(f'Scenario {scenario}: not one of the workshop points.')]
    return [Heading(3, 'Task'),
            Paragraph(f'Point {task.point} of the workshop, as the assignment states it:'),
            Paragraph(f'“{task.original}”'),
            Paragraph(f'In short: {task.summary}')]


# -- point 1 ------------------------------------------------------------------------------

def saved_motions(metrics, where):
    """Return ``(initial_pose, [Motion])`` saved in a pose_calculator run's metrics."""
    try:
        initial = tuple(float(v) for v in metrics['initial_pose'])
        motions = [Motion(str(m['frame']), tuple(float(v) for v in m['velocity']),
                          float(m['duration_s'])) for m in metrics['motions']]
    except (KeyError, TypeError, ValueError, InputError) as error:
        raise InputError(f'{where}: expected initial_pose and motions (frame, velocity, '
                         f'duration_s) as pose_calculator --results-dir writes them '
                         f'({error})') from None
    if len(initial) != 3:
        raise InputError(f'{where}: initial_pose must be 3 numbers, got {len(initial)}')
    return initial, motions


def pose_calculator_blocks(run):
    """Return the body of point 1: parameters, equations, the working step by step."""
    from p3dx_kinematics.apps.pose_calculator import format_steps, SEED_NOTE

    initial, motions = saved_motions(run.metrics, run.folder / 'pose_calculator_metrics.json')
    results = {method: solve_motions(initial, motions, method) for method in METHODS}
    rows = tuple((str(i), 'robot R' if m.frame == 'R' else 'global I',
                  ', '.join(f'{v:g}' for v in m.velocity), f'{m.duration_s:g}')
                 for i, m in enumerate(motions, start=1))
    exact, euler = (results[method][-1].end_pose for method in METHODS)
    blocks = [
        Heading(3, 'Parameters'),
        Paragraph(f'Start pose ξ_I0 = {pose_text(initial)}; the motions, each velocity held '
                  'constant:'),
        Table(('motion', 'frame', 'velocity [ẋ, ẏ, θ̇] [m/s, m/s, rad/s]', 'duration [s]'),
              rows),
        Heading(3, 'Equations'),
        Paragraph('R(θ) maps vectors of the global frame I into the robot frame R (Siegwart); '
                  'a robot-frame velocity seen in I is ξ̇_I = R(θ)⁻¹ ξ̇_R:'),
        Equation(r'\dot{x}_I = \cos\theta\,\dot{x}_R - \sin\theta\,\dot{y}_R,\qquad '
                 r'\dot{y}_I = \sin\theta\,\dot{x}_R + \cos\theta\,\dot{y}_R,\qquad '
                 r'\dot{\theta}_I = \dot{\theta}_R'),
        *arc_blocks(),
        Paragraph('A velocity constant in frame I moves the robot on a straight line: '
                  'ξ_1 = ξ_0 + ξ̇_I t. The course’s original solution (the seed) took one '
                  'Euler step per motion with R(θ_0)⁻¹ '
                  'frozen at the motion’s start, which is wrong as soon as θ̇ ≠ 0:'),
        Equation(r'\xi_1 = \xi_0 + R(\theta_0)^{-1}\,\dot{\xi}_R\,t'
                 r'\qquad\mathrm{(Euler,\ kept\ for\ comparison)}'),
        Heading(3, 'Working, step by step'),
        Paragraph('Printed by pose_calculator (p3dx_kinematics/apps/pose_calculator.py, the same '
                  'library call as `pose_calculator --method both`):'),
    ]
    for method in METHODS:
        blocks.append(Preformatted(format_steps(initial, results[method], method)))
    blocks += [
        Heading(3, 'Result'),
        Table(('method', 'x [m]', 'y [m]', 'θ [rad]', 'θ [°]'),
              tuple((method, f'{p[0]:.4f}', f'{p[1]:.4f}', f'{p[2]:.4f}',
                     f'{math.degrees(p[2]):.2f}')
                    for method, p in (('exact (arcs)', exact),
                                      ('one Euler step per motion (the seed)', euler)))),
        Paragraph(f'Answer: after {sum(m.duration_s for m in motions):g} s the robot is at '
                  f'x = {exact[0]:.4f} m, y = {exact[1]:.4f} m, θ = {angle_as_pi(exact[2])}'
                  f'{exact[2]:.4f} rad ({math.degrees(exact[2]):.2f}°), in the global frame I '
                  '(the exact motion along the arcs).'),
        Paragraph(f'The Euler result is {math.hypot(*(euler - exact)[:2]):.4f} m from the exact '
                  'one. ' + ' '.join(SEED_NOTE.split())),
    ]
    return blocks


# -- point 3 ------------------------------------------------------------------------------

def profile_segments(metrics):
    """Return the profile's segments as dicts (line, right, left, duration) or None."""
    segments = metrics.get('profile_segments')
    if isinstance(segments, list) and segments:
        return segments
    path = metrics.get('profile_path')
    if path and Path(path).is_file():
        from p3dx_kinematics.control.profiles import load_profile
        return [{'line': s.line_number, 'right_rad_s': s.right_rad_s,
                 'left_rad_s': s.left_rad_s, 'duration_s': s.duration_s}
                for s in load_profile(path)]
    return None


def profile_blocks(run):
    """Return the body of point 3: the profile table, the simulator, the equations."""
    metrics = run.metrics
    r_m, separation_m = _simulator_geometry(metrics)
    blocks = [Heading(3, 'Parameters'),
              Paragraph(f'Profile file: {metrics.get("profile_file", "not recorded")} '
                        f'({metrics.get("segments", "?")} segments, '
                        f'{number(metrics.get("profile_duration_s", math.nan))} s).')]
    segments = profile_segments(metrics)
    if segments is None:
        blocks.append(Paragraph('The run does not record the profile’s lines (neither '
                                'profile_segments in its metrics nor a readable profile_path).'))
    else:
        rows = []
        start = 0.0
        for segment in segments:
            right, left = segment['right_rad_s'], segment['left_rad_s']
            duration = segment['duration_s']
            v = r_m * (right + left) / 2.0 if r_m else math.nan
            omega = r_m * (right - left) / separation_m if r_m and separation_m else math.nan
            radius = f'{v / omega:.3f}' if omega else '∞ (straight)'
            rows.append((str(segment['line']), number(right), number(left), number(duration),
                         f'{start:g}–{start + duration:g}', f'{v:.4f}', f'{omega:.4f}', radius))
            start += duration
        blocks += [Paragraph('The profile’s lines and the twist each one commands (v, ω from '
                             'the wheel kinematics below, with the r and l of the run):'),
                   Table(('line', 'φ̇_R [rad/s]', 'φ̇_L [rad/s]', 'duration [s]', 'time [s]',
                          'v [m/s]', 'ω [rad/s]', 'radius v/ω [m]'), tuple(rows))]
    blocks += simulator_blocks(metrics)
    blocks.append(Heading(3, 'Equations'))
    if r_m and separation_m:
        blocks += wheel_kinematics_blocks(r_m, separation_m)
    blocks += arc_blocks()
    blocks.append(Paragraph('The exact model (ideal_odom) holds each wheel-speed command along '
                            'its exact arc from the instant it acts; the position error is the '
                            'distance between the simulated robot and the exact model at each '
                            'odom sample.'))
    return blocks


# -- point 4 ------------------------------------------------------------------------------

def stability_rows(k_rho, k_alpha, k_beta):
    """Return the stability conditions for these gains: (condition, value, holds) rows."""
    strong = PolarGains(k_rho, k_alpha, k_beta).strong_stability_margin()
    return (
        ('k_ρ > 0', f'k_ρ = {number(k_rho)}', k_rho > 0.0),
        ('k_β < 0', f'k_β = {number(k_beta)}', k_beta < 0.0),
        ('k_α − k_ρ > 0', f'{number(k_alpha)} − {number(k_rho)} = {k_alpha - k_rho:g}',
         k_alpha - k_rho > 0.0),
        ('k_α + 5/3 k_β − 2/π k_ρ > 0 (strong)',
         f'{number(k_alpha)} + 5/3·({number(k_beta)}) − 2/π·{number(k_rho)} = {strong:.3f}',
         strong > 0.0),
    )


def sweep_source_path():
    """Return docs/go_to_pose.md of the source checkout, or None (installed package)."""
    root = source_checkout_root()
    return None if root is None else root / SWEEP_SOURCE


def _plain(text):
    return re.sub(r'\*\*|`', '', text)


def read_sweep(path):
    """
    Return ``(paragraphs, header, rows)`` of the gain sweep section of ``path``.

    The section is the one under ``SWEEP_HEADING``; the paragraphs are those that start with
    "Grid:", "Rule:" and "Chosen:"; the table is the section's first Markdown table.
    Raises InputError naming the file when the section or its table is missing.
    """
    try:
        text = Path(path).read_text(encoding='utf-8')
    except OSError as error:
        raise InputError(f'{path}: cannot read ({error.strerror or error})') from None
    if SWEEP_HEADING not in text:
        raise InputError(f'{path}: no section "{SWEEP_HEADING[3:]}"')
    section = text.split(SWEEP_HEADING, 1)[1].split('\n## ', 1)[0]
    chunks = [chunk.strip() for chunk in section.split('\n\n') if chunk.strip()]
    paragraphs = [_plain(' '.join(chunk.split())) for chunk in chunks
                  if chunk.startswith(('Grid:', 'Rule:', 'Chosen:'))]
    table_lines = [line for line in section.splitlines() if line.startswith('|')]
    if len(table_lines) < 3:
        raise InputError(f'{path}: the section "{SWEEP_HEADING[3:]}" has no table')

    def cells(line):
        return tuple(_plain(cell.strip()) for cell in line.strip().strip('|').split('|'))

    return paragraphs, cells(table_lines[0]), tuple(cells(line) for line in table_lines[2:])


def gain_choice_blocks(sweep_path):
    """Return how the default gains were chosen, from the sweep table in ``sweep_path``."""
    blocks = [Heading(3, 'How the default gains were chosen')]
    if sweep_path is None or not Path(sweep_path).is_file():
        return blocks + [Paragraph(
            'The gains were chosen by the sweep bench/sweep_gains.py; its table and rule are '
            'in docs/go_to_pose.md of the source tree, which this installation does not '
            'have.')]
    paragraphs, header, rows = read_sweep(sweep_path)
    blocks.append(Paragraph(f'From {SWEEP_SOURCE} (the sweep bench/sweep_gains.py, about 8 '
                            'minutes, is not rerun for the report; its top rows are quoted):'))
    blocks += [Paragraph(text) for text in paragraphs if not text.startswith('Chosen:')]
    blocks.append(Table(header, rows))
    blocks += [Paragraph(text) for text in paragraphs if text.startswith('Chosen:')]
    return blocks


def go_to_pose_blocks(run):
    """Return the body of point 4: goal, gains, limits, the polar law with its numbers."""
    metrics = run.metrics
    where = run.folder / 'go_to_pose_metrics.json'
    try:
        k_rho, k_alpha, k_beta = (float(metrics[name]) for name in ('k_rho', 'k_alpha', 'k_beta'))
    except (KeyError, TypeError, ValueError):
        raise InputError(f'{where}: expected the gains k_rho, k_alpha, k_beta (numbers) that '
                         'go_to_pose records') from None
    goal = metrics.get('goal')
    limits = metrics.get('limits') or {}
    r_m, separation_m = _simulator_geometry(metrics)
    blocks = [Heading(3, 'Parameters')]
    start = run.robot_poses[0]
    blocks.append(Paragraph(f'Start ξ_I0 = {pose_text(start)} (the first sample); goal '
                            f'ξ_If = {pose_text(goal) if goal else "not recorded"}.'))
    blocks.append(Table(('gain', 'value', 'unit'),
                        (('k_ρ', number(metrics['k_rho']), '1/s'),
                         ('k_α', number(metrics['k_alpha']), '1/s'),
                         ('k_β', number(metrics['k_beta']), '1/s'))))
    if limits:
        blocks.append(Table(('limit or tolerance', 'value', 'unit'),
                            tuple((label, number(limits[name]), unit)
                                  for name, label, unit in LIMIT_ROWS if name in limits)))
    else:
        blocks.append(Paragraph('This run does not record its limits and tolerances (a run '
                                'saved before go_to_pose wrote them).'))
    blocks += simulator_blocks(metrics)
    blocks += [
        Heading(3, 'Equations'),
        Paragraph('The polar coordinates of the goal seen from the robot '
                  '(p3dx_kinematics/control/polar_control.py; Siegwart, Nourbakhsh, Scaramuzza, '
                  'Introduction to Autonomous Mobile Robots, 2nd ed., 3.6.2.4): ρ the distance '
                  'to the goal [m], α the bearing of the goal in the robot frame [rad], β the '
                  'goal heading minus the bearing line [rad]:'),
        Equation(r'\rho = \sqrt{\Delta x^2 + \Delta y^2},\quad '
                 r'\alpha = \mathrm{wrap}(\mathrm{atan2}(\Delta y, \Delta x) - \theta),\quad '
                 r'\beta = \mathrm{wrap}(\theta_g - \theta - \alpha)'),
        Paragraph('with Δx = x_g − x, Δy = y_g − y and wrap to (−π, π]. The control law, with '
                  'this run’s gains:'),
        Equation(r'v = k_\rho\,\rho = %s\,\rho,\qquad \omega = k_\alpha\,\alpha + k_\beta\,\beta'
                 r' = %s\,\alpha %s %s\,\beta'
                 % (number(k_rho), number(k_alpha), '-' if k_beta < 0 else '+',
                    number(abs(k_beta)))),
        Paragraph('The closed loop, in the goal frame:'),
        Equation(r'\dot{\rho} = -k_\rho\,\rho\cos\alpha,\quad '
                 r'\dot{\alpha} = k_\rho\sin\alpha - k_\alpha\,\alpha - k_\beta\,\beta,\quad '
                 r'\dot{\beta} = -k_\rho\sin\alpha'),
        Paragraph('Linearised about the goal its characteristic polynomial is '
                  '(s + k_ρ)(s² + (k_α − k_ρ) s − k_ρ k_β), hence local exponential stability '
                  'for k_ρ > 0, k_β < 0, k_α − k_ρ > 0; Siegwart’s strong stability condition '
                  'also keeps α in its starting interval for the whole motion. For these '
                  'gains:'),
        Table(('condition', 'for this run', 'holds'),
              tuple((c, v, 'yes' if ok else 'NO')
                    for c, v, ok in stability_rows(k_rho, k_alpha, k_beta))),
        Paragraph('Goal behind the robot (α outside (−π/2, π/2]): the law drives a virtual '
                  'robot of heading θ + π to the goal heading θ_g + π and v is negated. '
                  'Saturation scales v and ω by one common factor s ≤ 1 so that every limit '
                  'holds and the curvature ω/v of the commanded arc is kept:'),
        Equation(r's = \min\left(1,\ \dfrac{v_{\mathrm{max}}}{|v|},\ '
                 r'\dfrac{\omega_{\mathrm{max}}}{|\omega|},\ '
                 r'\dfrac{\dot{\varphi}_{\mathrm{max}}}{|\dot{\varphi}_R|},\ '
                 r'\dfrac{\dot{\varphi}_{\mathrm{max}}}{|\dot{\varphi}_L|}\right),\qquad '
                 r'(v, \omega) \leftarrow (s\,v,\ s\,\omega)'),
    ]
    if limits:
        tolerance_rad = limits.get('heading_tolerance_rad', math.nan)
        blocks.append(Paragraph(
            f'Here v_max = {number(limits.get("max_linear_speed_m_s"))} m/s, ω_max = '
            f'{number(limits.get("max_angular_speed_rad_s"))} rad/s, φ̇_max = '
            f'{number(limits.get("max_wheel_speed_rad_s"))} rad/s. Within ρ < '
            f'{number(limits.get("position_tolerance_m"))} m the robot turns in place, '
            f'ω = {number(limits.get("turn_gain_1_s"))}·wrap(θ_g − θ), until |θ_g − θ| < '
            f'{math.degrees(tolerance_rad) / 2:.1f}°, half the heading tolerance; the goal '
            f'counts as reached once it has stopped within {number(tolerance_rad)} rad '
            f'({math.degrees(tolerance_rad):.1f}°).'))
    if r_m and separation_m:
        blocks += wheel_kinematics_blocks(r_m, separation_m)
    blocks.append(Paragraph(f'The exact model: {metrics.get("exact_model", "not recorded")}; '
                            'each command is held along its exact arc (se2.py) to the next '
                            'control instant.'))
    return blocks


def teleop_blocks(run):
    """Return the body of point 2: the simulator and the wheel kinematics."""
    r_m, separation_m = _simulator_geometry(run.metrics)
    blocks = [Heading(3, 'Parameters')] + simulator_blocks(run.metrics)
    if r_m and separation_m:
        blocks += [Heading(3, 'Equations')] + wheel_kinematics_blocks(r_m, separation_m)
    return blocks


def scenario_blocks(scenario, sweep_path=None):
    """Return what a scenario's section says once after its runs (go_to_pose: the gains)."""
    return gain_choice_blocks(sweep_path) if scenario == 'go_to_pose' else []


def run_blocks(run):
    """Return the blocks of one run's section (without its heading)."""
    blocks = [run_header(run)]
    if run.scenario == 'pose_calculator':
        blocks += pose_calculator_blocks(run)
    elif run.scenario == 'profile':
        blocks += profile_blocks(run)
    elif run.scenario == 'go_to_pose':
        blocks += go_to_pose_blocks(run)
    elif run.has_simulation:
        blocks += teleop_blocks(run)
    if run.scenario != 'pose_calculator':
        blocks += [Heading(3, 'Metrics'), metrics_table(run.metrics)]
        events = run.metrics.get('events') or []
        if events:
            blocks.append(Table(('t [s]', 'event'),
                                tuple((f'{e.get("t_s", math.nan):.2f}', str(e.get('label', '')))
                                      for e in events)))
    figures = figure_blocks(run)
    if figures:
        blocks += [Heading(3, 'Figures')] + figures
    return blocks
