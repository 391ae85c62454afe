"""
Point 4 of the report: the polar law with the run's numbers, and why the run's gains.

Per go_to_pose run: the goal, the gains and limits, the equations with the run's numbers,
the stability conditions checked for its gains, and how those gains are justified:

* the default gains: the rule of the sweep that chose them (``control.gain_sweep``) and
  the top of its table, quoted from ``docs/go_to_pose.md`` (``bench/sweep_gains.py``
  takes minutes on two models and is not rerun); said once per report;
* any other gains: a sweep computed now around the run's own gains on the kinematic
  model (``gain_sweep.sweep_around``: each gain scaled, driven on the run's own start and
  goal with the run's limits), the run's row highlighted, a figure of the paths with one
  gain changed at a time and a paragraph of what each gain did in it.

A "chosen" line names the run's own gains only. No rclpy.
"""

import math
from pathlib import Path
import re

from p3dx_kinematics.control.gain_sweep import (CONTROL_RATE_HZ, grid, K_ALPHA, K_BETA, K_RHO,
                                                NEIGHBOURHOOD_FACTORS, NO_OVERSHOOT_M,
                                                sweep_around, TARGET_RATIO, TASKS,
                                                TIE_FRACTION)
from p3dx_kinematics.control.polar_control import (DEFAULT_GAINS, DEFAULT_MAX_LINEAR_SPEED_M_S,
                                                   PolarGains, TwistLimits)
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.language import _, N_
from p3dx_kinematics.handin.report_blocks import Equation, Figure, Heading, Paragraph, Table
from p3dx_kinematics.handin.report_sections import (number, pose_text, simulator_blocks,
                                                    simulator_geometry,
                                                    wheel_kinematics_blocks, yes_no)
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics
from p3dx_kinematics.package_paths import source_checkout_root

SWEEP_SOURCE = Path('docs') / 'go_to_pose.md'
SWEEP_HEADING = '## How the default gains were chosen'
GAIN_NAMES = ('k_rho', 'k_alpha', 'k_beta')
GAIN_SYMBOLS = {'k_rho': 'k_ρ', 'k_alpha': 'k_α', 'k_beta': 'k_β'}
DEFAULTS_SHOWN = 'default gains'
FASTEST_ROWS = 8

LIMIT_ROWS = (
    ('max_linear_speed_m_s', N_('limit of |v|'), 'm/s'),
    ('max_angular_speed_rad_s', N_('limit of |ω|'), 'rad/s'),
    ('max_wheel_speed_rad_s', N_('limit of each wheel speed'), 'rad/s'),
    ('wheel_radius_m', N_('wheel radius r'), 'm'),
    ('wheel_separation_m', N_('wheel separation 2l'), 'm'),
    ('position_tolerance_m', N_('position tolerance (then turn in place)'), 'm'),
    ('heading_tolerance_rad', N_('heading tolerance'), 'rad'),
    ('turn_gain_1_s', N_('turn-in-place gain k_turn'), '1/s'),
    ('allow_reverse', N_('drive backwards when the goal is behind'), ''),
    ('control_rate_hz', N_('control rate (sim time)'), 'Hz'),
    ('timeout_s', N_('timeout (sim time)'), 's'),
)

# The columns of the sweep table in docs/go_to_pose.md, as the report titles them.
SWEEP_COLUMNS = {
    'k_rho': 'k_ρ', 'k_alpha': 'k_α', 'k_beta': 'k_β',
    'strong': N_('strongly stable'),
    'default ratio': N_('ratio, assignment task'),
    'physics default ratio': N_('ratio, assignment task, physics'),
    'mean ratio': N_('mean ratio'),
    'worst ratio': N_('worst ratio'),
    'default path ratio': N_('path ratio, assignment task'),
    'physics overshoot [m]': N_('overshoot, physics [m]'),
    'qualifies': N_('qualifies'),
}
EXACT_MODELS = (N_('ideal twin: the same controller on the exact model'),
                N_('open-loop replay of the commands, ideal kinematics'))
"""The exact models go_to_pose records (its IDEAL_MODEL_LABELS), as messages."""
TRUE_CELLS = ('yes', 'true')
FALSE_CELLS = ('no', 'false')


# -- the stability conditions ----------------------------------------------------------------

def stability_rows(k_rho, k_alpha, k_beta):
    """Return the stability conditions for these gains: (condition, value, holds) rows."""
    strong = PolarGains(k_rho, k_alpha, k_beta).strong_stability_margin()
    return (
        ('k_ρ > 0', f'k_ρ = {number(k_rho)}', k_rho > 0.0),
        ('k_β < 0', f'k_β = {number(k_beta)}', k_beta < 0.0),
        ('k_α − k_ρ > 0', f'{number(k_alpha)} − {number(k_rho)} = {k_alpha - k_rho:g}',
         k_alpha - k_rho > 0.0),
        (_('k_α + 5/3 k_β − 2/π k_ρ > 0 (strong)'),
         f'{number(k_alpha)} + 5/3·({number(k_beta)}) − 2/π·{number(k_rho)} = {strong:.3f}',
         strong > 0.0),
    )


def run_gains(run):
    """Return the run's PolarGains; raise InputError naming its metrics file if missing."""
    try:
        return PolarGains(*(float(run.metrics[name]) for name in GAIN_NAMES))
    except (KeyError, TypeError, ValueError):
        raise InputError(f'{run.metrics_path}: expected the gains '
                         'k_rho, k_alpha, k_beta (numbers) that go_to_pose records') from None


def are_default_gains(gains):
    """Return whether ``gains`` are the defaults that the full sweep chose."""
    return all(math.isclose(getattr(gains, name), getattr(DEFAULT_GAINS, name))
               for name in GAIN_NAMES)


# -- the sweep of the default gains, quoted from the docs ---------------------------------

def sweep_source_path():
    """Return docs/go_to_pose.md of the source checkout, or None (installed package)."""
    root = source_checkout_root()
    return None if root is None else root / SWEEP_SOURCE


def _plain(text):
    return re.sub(r'\*\*|`', '', text)


def read_sweep(path):
    """
    Return ``(header, rows)`` of the gain sweep's table in ``path`` (docs/go_to_pose.md).

    The table is the first Markdown table of the section under ``SWEEP_HEADING``, cells as
    plain text. Raises InputError naming the file when the section or its table is missing.
    """
    try:
        text = Path(path).read_text(encoding='utf-8')
    except OSError as error:
        raise InputError(f'{path}: cannot read ({error.strerror or error})') from None
    if SWEEP_HEADING not in text:
        raise InputError(f'{path}: no section "{SWEEP_HEADING[3:]}"')
    section = text.split(SWEEP_HEADING, 1)[1].split('\n## ', 1)[0]
    table_lines = []
    for line in section.splitlines():
        if line.startswith('|'):
            table_lines.append(line)
        elif table_lines:
            break
    if len(table_lines) < 3:
        raise InputError(f'{path}: the section "{SWEEP_HEADING[3:]}" has no table')

    def cells(line):
        return tuple(_plain(cell.strip()) for cell in line.strip().strip('|').split('|'))

    return cells(table_lines[0]), tuple(cells(line) for line in table_lines[2:])


def _sweep_cell(text):
    if text.lower() in TRUE_CELLS:
        return _('yes')
    if text.lower() in FALSE_CELLS:
        return _('no')
    return text


def _row_has_gains(header, row, gains):
    try:
        values = [float(row[header.index(name)]) for name in GAIN_NAMES]
    except (ValueError, IndexError):
        return False
    return all(math.isclose(value, getattr(gains, name))
               for value, name in zip(values, GAIN_NAMES))


def default_gains_blocks(sweep_path):
    """Return how the default gains were chosen: the rule, the table, the chosen set."""
    total = len(K_RHO) * len(K_ALPHA) * len(K_BETA)
    blocks = [
        Paragraph(_('This run has the default gains. They were chosen by a sweep '
                    '(bench/sweep_gains.py, with p3dx_kinematics/control/gain_sweep.py): '
                    'k_ρ ∈ {{{k_rho}}}, k_α ∈ {{{k_alpha}}}, k_β ∈ {{{k_beta}}}; the {stable} '
                    'locally stable sets of the {total} each drive {tasks} tasks (the '
                    'assignment’s [0, 0, −π] → [40, 40, π/2] first, then goals ahead, behind, '
                    'beside and diagonal, with heading changes) with control at {rate} Hz '
                    'and the default limits, on two models: the exact kinematic model and '
                    'the simulator’s physics core with its slowest motors (motor model '
                    'custom), where a fast approach coasts past the goal.').format(
                        k_rho=', '.join(f'{v:g}' for v in K_RHO),
                        k_alpha=', '.join(f'{v:g}' for v in K_ALPHA),
                        k_beta=', '.join(f'{v:g}' for v in K_BETA),
                        stable=len(grid()), total=total, tasks=len(TASKS),
                        rate=f'{CONTROL_RATE_HZ:g}')),
        Paragraph(_('The rule: a set qualifies if it reaches every goal on both models without '
                    'overshoot (the distance to the goal never rises more than {overshoot} mm '
                    'above its running minimum). Among the qualifying, strongly stable sets '
                    'with a ratio ≤ {target} on the assignment’s task (ratio = time to goal / '
                    '(distance / v_max)), those whose mean ratio over the tasks is within '
                    '{tie} % of the best; of these the smallest k_α, then the smallest k_ρ '
                    '(lower gains tolerate more delay), then the largest |k_β| (more of the '
                    'heading corrected while driving, less left for the final '
                    'turn).').format(overshoot=f'{NO_OVERSHOOT_M * 1000:g}',
                                     target=f'{TARGET_RATIO:g}',
                                     tie=f'{TIE_FRACTION * 100:g}')),
    ]
    chosen = Paragraph(_('Chosen: k_ρ = {k_rho}, k_α = {k_alpha}, k_β = {k_beta}, the gains of '
                         'this run.').format(k_rho=number(DEFAULT_GAINS.k_rho),
                                             k_alpha=number(DEFAULT_GAINS.k_alpha),
                                             k_beta=number(DEFAULT_GAINS.k_beta)))
    if sweep_path is None or not Path(sweep_path).is_file():
        return blocks + [chosen, Paragraph(_(
            'The sweep’s table is in docs/go_to_pose.md of the source tree, which this '
            'installation does not have.'))]
    header, rows = read_sweep(sweep_path)
    highlight = tuple(index for index, row in enumerate(rows)
                      if _row_has_gains(header, row, DEFAULT_GAINS))
    blocks += [
        Paragraph(_('The top of the sweep’s table ({source}; the sweep takes minutes and is '
                    'not rerun for the report):').format(source=SWEEP_SOURCE.as_posix())),
        Table(tuple(_(SWEEP_COLUMNS[name]) if name in SWEEP_COLUMNS else name
                    for name in header),
              tuple(tuple(_sweep_cell(cell) for cell in row) for row in rows), highlight),
        chosen,
    ]
    return blocks


# -- the sweep around a run's own gains ------------------------------------------------------

def controller_options(limits):
    """Return the PolarController options of a run's recorded limits and tolerances."""
    if not limits:
        return {}
    geometry = DifferentialDriveGeometry(
        *(float(limits[name]) for name in ('wheel_radius_m', 'wheel_separation_m',
                                           'max_wheel_speed_rad_s')))
    return {
        'limits': TwistLimits(float(limits['max_linear_speed_m_s']),
                              float(limits['max_angular_speed_rad_s']),
                              DifferentialDriveKinematics(geometry)),
        'position_tolerance_m': float(limits['position_tolerance_m']),
        'heading_tolerance_rad': float(limits['heading_tolerance_rad']),
        'allow_reverse': bool(limits['allow_reverse']),
        'turn_gain': float(limits['turn_gain_1_s']),
    }


def _sweep_row_cells(row):
    gains = row.gains
    reached = row.reached
    return (number(gains.k_rho), number(gains.k_alpha), number(gains.k_beta),
            yes_no(row.strong), yes_no(reached),
            f'{row.time_to_goal_s:.2f}' if reached else '–',
            f'{row.ratio:.3f}' if reached and math.isfinite(row.ratio) else '–',
            f'{row.path_ratio:.3f}' if math.isfinite(row.path_ratio) else '–',
            f'{row.overshoot_m * 1000:.1f}',
            f'{abs(row.turn_left_deg):.1f}' if math.isfinite(row.turn_left_deg) else '–')


def _sweep_header():
    return ('k_ρ', 'k_α', 'k_β', _('strongly stable'), _('goal reached'),
            _('time to goal [s]'), _('ratio'), _('path ratio'), _('overshoot [mm]'),
            _('heading left for the final turn [°]'))


def one_gain_changed(rows, gains):
    """Return the rows whose gains differ from ``gains`` in one gain at most, by gain."""
    variants = {name: [] for name in GAIN_NAMES}
    for row in rows[1:]:
        differing = [name for name in GAIN_NAMES
                     if not math.isclose(getattr(row.gains, name), getattr(gains, name))]
        if len(differing) == 1:
            variants[differing[0]].append(row)
    for name in GAIN_NAMES:
        variants[name].sort(key=lambda row, n=name: getattr(row.gains, n))
    return variants


def _time_text(row):
    return (_('{time} s').format(time=f'{row.time_to_goal_s:.1f}') if row.reached
            else _('goal not reached'))


def gain_effect_paragraphs(rows, gains):
    """Return one paragraph per gain: what it does, and what changing it did in the sweep."""
    base = rows[0]
    variants = one_gain_changed(rows, gains)
    effects = {
        'k_rho': (_('k_ρ sets the approach speed, v = k_ρ ρ until v_max holds: the larger k_ρ, '
                    'the later the robot slows down near the goal; on a robot with inertia a '
                    'fast arrival coasts past the goal. Time to goal in the sweep:'),
                  _time_text),
        'k_alpha': (_('k_α is the turn-in rate, how fast the robot turns to face the goal '
                      '(ω = k_α α + k_β β): too small and it drives a wide detour, large and '
                      'it turns on the spot first. Path length / straight line in the '
                      'sweep:'),
                    lambda row: f'{row.path_ratio:.3f}'),
        'k_beta': (_('k_β (negative) turns the robot so that it arrives with the goal '
                     'heading: the larger |k_β|, the more the path bends to line up with '
                     'θ_g, and the less heading is left for the turn in place at the goal. '
                     'Heading left for the final turn in the sweep:'),
                   lambda row: (f'{abs(row.turn_left_deg):.1f}°'
                                if math.isfinite(row.turn_left_deg) else '–')),
    }
    paragraphs = []
    for name in GAIN_NAMES:
        intro, figure = effects[name]
        items = [f'{GAIN_SYMBOLS[name]} = {number(getattr(row.gains, name))}: {figure(row)}'
                 for row in variants[name]]
        items.append(_('{symbol} = {value} (this run’s gains): {figure}').format(
            symbol=GAIN_SYMBOLS[name], value=number(getattr(gains, name)), figure=figure(base)))
        paragraphs.append(Paragraph(f'{intro} ' + '; '.join(items) + '.'))
    return paragraphs


def sweep_figure(rows, gains, start, goal):
    """Return a Figure: the paths with one gain changed at a time, a panel per gain."""
    from matplotlib.figure import Figure as MplFigure

    variants = one_gain_changed(rows, gains)
    figure = MplFigure(figsize=(11.0, 4.0), dpi=130, layout='constrained')
    axes = figure.subplots(1, 3, sharex=True, sharey=True)
    for ax, name in zip(axes, GAIN_NAMES):
        for index, row in enumerate(variants[name]):
            poses = row.run.poses
            ax.plot([p[0] for p in poses], [p[1] for p in poses], linewidth=1.3,
                    color=f'C{index}', label=f'{GAIN_SYMBOLS[name]} = '
                                             f'{number(getattr(row.gains, name))}')
        poses = rows[0].run.poses
        ax.plot([p[0] for p in poses], [p[1] for p in poses], color='black', linewidth=2.0,
                linestyle='--', label=_('{symbol} = {value} (this run)').format(
                    symbol=GAIN_SYMBOLS[name], value=number(getattr(gains, name))), zorder=5)
        ax.plot(start[0], start[1], 'o', color='tab:green', markersize=7)
        ax.plot(goal[0], goal[1], '*', color='tab:red', markersize=12,
                markeredgecolor='black')
        ax.set_title(_('{symbol} changed alone').format(symbol=GAIN_SYMBOLS[name]))
        ax.set_xlabel(_('x [m] (global frame I)'))
        ax.set_aspect('equal', adjustable='box')
        ax.grid(True, alpha=0.3)
        ax.legend(loc='best', fontsize=7)
    axes[0].set_ylabel(_('y [m] (global frame I)'))
    figure.suptitle(_('Kinematic model, the run’s start and goal: what each gain does to '
                      'the path'), fontsize=11)
    return figure


def own_gains_blocks(run, gains, context):
    """Return the sweep around the run's own gains: tables, figure, what each gain does."""
    limits = run.metrics.get('limits') or {}
    start = tuple(float(v) for v in run.robot_poses[0])
    goal = tuple(float(v) for v in run.metrics['goal'])
    rate_hz = float(limits.get('control_rate_hz', CONTROL_RATE_HZ))
    max_speed = float(limits.get('max_linear_speed_m_s', DEFAULT_MAX_LINEAR_SPEED_M_S))
    rows = sweep_around(gains, start, goal, controller_options(limits), rate_hz, max_speed,
                        timeout_s=float(limits.get('timeout_s', 600.0)))
    variants = one_gain_changed(rows, gains)
    changed = [rows[0]] + [row for name in GAIN_NAMES for row in variants[name]]
    clean = sorted((row for row in rows if row.clean), key=lambda row: row.ratio)
    rank = next((index for index, row in enumerate(clean, start=1) if row is rows[0]), None)
    fastest = clean[:FASTEST_ROWS]
    name = f'sweep_{run.name}.png'
    context.figures[name] = sweep_figure(rows, gains, start, goal)
    factors = '; '.join(f'{GAIN_SYMBOLS[gain]} × {{{", ".join(f"{f:g}" for f in values)}}}'
                        for gain, values in NEIGHBOURHOOD_FACTORS.items())
    blocks = [
        Paragraph(_('This run’s gains are not the defaults, so the report sweeps around them '
                    'now: each gain scaled ({factors}), the {count} locally stable sets driven '
                    'from this run’s start to its goal with its limits and tolerances, control '
                    'at {rate} Hz, on the exact kinematic model (the commands held along exact '
                    'arcs). Overshoot is how far the distance to the goal rises above its '
                    'running minimum; the sweep of the defaults counts a set only without '
                    'overshoot ({overshoot} mm).').format(
                        factors=factors, count=len(rows), rate=f'{rate_hz:g}',
                        overshoot=f'{NO_OVERSHOOT_M * 1000:g}')),
        Paragraph(_('One gain changed at a time (this run’s gains highlighted):')),
        Table(_sweep_header(), tuple(_sweep_row_cells(row) for row in changed), (0,)),
        *gain_effect_paragraphs(rows, gains),
        Figure(context.out_dir / name, _('Paths on the kinematic model with one gain changed '
                                         'at a time ({name})').format(name=name)),
    ]
    if rank is None:
        blocks.append(Paragraph(_('With these gains the kinematic model does not reach the '
                                  'goal without overshoot. The fastest sets of the sweep that '
                                  'do:')))
    else:
        blocks.append(Paragraph(_('With these gains the kinematic model reaches the goal '
                                  'without overshoot; they rank {rank} of {count} such sets by '
                                  'time. The fastest:').format(rank=rank, count=len(clean))))
    blocks.append(Table(_sweep_header(), tuple(_sweep_row_cells(row) for row in fastest),
                        tuple(index for index, row in enumerate(fastest) if row is rows[0])))
    blocks.append(Paragraph(_(
        'The simulated robot of this run, with its motors and inertia, took {time} to reach '
        'the goal; the kinematic model with the same gains {model}. The defaults were chosen '
        'by the full sweep, which adds the simulator’s physics: there a fast arrival coasts '
        'past the goal (docs/go_to_pose.md).').format(
            time=(_('{time} s').format(time=f'{run.metrics["time_to_goal_s"]:.2f}')
                  if run.metrics.get('time_to_goal_s') is not None else _('(not recorded)')),
            model=_time_text(rows[0]))))
    return blocks


# -- the section of a run ---------------------------------------------------------------------

def gains_justification_blocks(run, gains, context):
    """Return why this run has its gains: the default sweep once, else its own sweep."""
    blocks = [Heading(3, _('How this run’s gains are justified'))]
    if are_default_gains(gains):
        if DEFAULTS_SHOWN in context.shown:
            return blocks + [Paragraph(_('This run has the default gains; how they were chosen '
                                         'is shown above, with the first run that has '
                                         'them.'))]
        context.shown.add(DEFAULTS_SHOWN)
        return blocks + default_gains_blocks(context.sweep_path)
    if not run.metrics.get('goal'):
        return blocks + [Paragraph(_('The run does not record its goal, so no sweep around its '
                                     'gains can be driven.'))]
    return blocks + own_gains_blocks(run, gains, context)


def go_to_pose_blocks(run, context):
    """Return the body of point 4: goal, gains, limits, the polar law, the gains' reasons."""
    metrics = run.metrics
    gains = run_gains(run)
    k_rho, k_alpha, k_beta = gains.k_rho, gains.k_alpha, gains.k_beta
    goal = metrics.get('goal')
    limits = metrics.get('limits') or {}
    r_m, separation_m = simulator_geometry(metrics)
    blocks = [Heading(3, _('Parameters'))]
    blocks.append(Paragraph(_('Start ξ_I0 = {start} (the first sample); goal ξ_If = '
                              '{goal}.').format(start=pose_text(run.robot_poses[0]),
                                                goal=pose_text(goal) if goal
                                                else _('not recorded'))))
    blocks.append(Table((_('gain'), _('value'), _('unit')),
                        (('k_ρ', number(metrics['k_rho']), '1/s'),
                         ('k_α', number(metrics['k_alpha']), '1/s'),
                         ('k_β', number(metrics['k_beta']), '1/s'))))
    if limits:
        blocks.append(Table((_('limit or tolerance'), _('value'), _('unit')),
                            tuple((_(label), number(limits[name]), unit)
                                  for name, label, unit in LIMIT_ROWS if name in limits)))
    else:
        blocks.append(Paragraph(_('This run does not record its limits and tolerances (a run '
                                  'saved before go_to_pose wrote them).')))
    blocks += simulator_blocks(metrics)
    blocks += [
        Heading(3, _('Equations')),
        Paragraph(_('The polar coordinates of the goal seen from the robot '
                    '(p3dx_kinematics/control/polar_control.py; Siegwart, Nourbakhsh, '
                    'Scaramuzza, Introduction to Autonomous Mobile Robots, 2nd ed., 3.6.2.4): '
                    'ρ the distance to the goal [m], α the bearing of the goal in the robot '
                    'frame [rad], β the goal heading minus the bearing line [rad]:')),
        Equation(r'\rho = \sqrt{\Delta x^2 + \Delta y^2},\quad '
                 r'\alpha = \mathrm{wrap}(\mathrm{atan2}(\Delta y, \Delta x) - \theta),\quad '
                 r'\beta = \mathrm{wrap}(\theta_g - \theta - \alpha)'),
        Paragraph(_('with Δx = x_g − x, Δy = y_g − y and wrap to (−π, π]. The control law, '
                    'with this run’s gains:')),
        Equation(r'v = k_\rho\,\rho = %s\,\rho,\qquad \omega = k_\alpha\,\alpha + k_\beta\,\beta'
                 r' = %s\,\alpha %s %s\,\beta'
                 % (number(k_rho), number(k_alpha), '-' if k_beta < 0 else '+',
                    number(abs(k_beta)))),
        Paragraph(_('The closed loop, in the goal frame:')),
        Equation(r'\dot{\rho} = -k_\rho\,\rho\cos\alpha,\quad '
                 r'\dot{\alpha} = k_\rho\sin\alpha - k_\alpha\,\alpha - k_\beta\,\beta,\quad '
                 r'\dot{\beta} = -k_\rho\sin\alpha'),
        Paragraph(_('Linearised about the goal its characteristic polynomial is '
                    '(s + k_ρ)(s² + (k_α − k_ρ) s − k_ρ k_β), hence local exponential '
                    'stability for k_ρ > 0, k_β < 0, k_α − k_ρ > 0; Siegwart’s strong '
                    'stability condition also keeps α in its starting interval for the whole '
                    'motion. For these gains:')),
        Table((_('condition'), _('for this run'), _('holds')),
              tuple((c, v, yes_no(ok)) for c, v, ok in stability_rows(k_rho, k_alpha, k_beta))),
        Paragraph(_('Goal behind the robot (α outside (−π/2, π/2]): the law drives a virtual '
                    'robot of heading θ + π, the reversed robot, to the goal heading θ_g + π, '
                    'and v is negated; α and β are then those of the reversed robot. '
                    'Saturation scales v and ω by one common factor s ≤ 1 so that every limit '
                    'holds and the curvature ω/v of the commanded arc is kept:')),
        Equation(r's = \min\left(1,\ \dfrac{v_{\mathrm{max}}}{|v|},\ '
                 r'\dfrac{\omega_{\mathrm{max}}}{|\omega|},\ '
                 r'\dfrac{\dot{\varphi}_{\mathrm{max}}}{|\dot{\varphi}_R|},\ '
                 r'\dfrac{\dot{\varphi}_{\mathrm{max}}}{|\dot{\varphi}_L|}\right),\qquad '
                 r'(v, \omega) \leftarrow (s\,v,\ s\,\omega)'),
    ]
    if limits:
        tolerance_rad = limits.get('heading_tolerance_rad', math.nan)
        blocks.append(Paragraph(_(
            'Here v_max = {v_max} m/s, ω_max = {w_max} rad/s, φ̇_max = {wheel_max} rad/s. '
            'Within ρ < {tolerance} m the robot turns in place, ω = {k_turn}·wrap(θ_g − θ), '
            'until |θ_g − θ| < {half_degrees}°, half the heading tolerance; the goal counts '
            'as reached once it has stopped within {heading} rad ({degrees}°).').format(
                v_max=number(limits.get('max_linear_speed_m_s')),
                w_max=number(limits.get('max_angular_speed_rad_s')),
                wheel_max=number(limits.get('max_wheel_speed_rad_s')),
                tolerance=number(limits.get('position_tolerance_m')),
                k_turn=number(limits.get('turn_gain_1_s')),
                half_degrees=f'{math.degrees(tolerance_rad) / 2:.1f}',
                heading=number(tolerance_rad),
                degrees=f'{math.degrees(tolerance_rad):.1f}')))
    if r_m and separation_m:
        blocks += wheel_kinematics_blocks(r_m, separation_m)
    blocks.append(Paragraph(_('The exact model: {model}; each command is held along its exact '
                              'arc (se2.py) to the next control instant.').format(
                                  model=_(str(metrics.get('exact_model', 'not recorded'))))))
    blocks += gains_justification_blocks(run, gains, context)
    return blocks
