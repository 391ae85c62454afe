"""
Several saved runs of one scenario side by side: overlaid paths and errors, a metrics table.

The figure has the paths in the global frame I (equal aspect, each run's start and, for
go_to_pose, its goal marked), the position error (simulated robot against its exact model)
over simulation time and, for go_to_pose, the distance to the goal over time. The table
lists per run what differs between such runs (gains, motor model) and the figures that
judge them. Runs of different scenarios are refused: their curves mean different things.

Runs of the same path (two motor models on one profile, gains that drive alike) stay
distinguishable: each run has its own colour, dash pattern and marker, the first is drawn
widest and each later one narrower on top of it, half transparent. Texts are messages of
``language``. Reads SavedRun objects only; no rclpy.
"""

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.language import _, N_
from p3dx_kinematics.handin.report_blocks import Figure, Heading, Paragraph, Table
from p3dx_kinematics.handin.report_sections import number
from p3dx_kinematics.runs.run_folder import DISTANCE_TO_GOAL_COLUMN, POSITION_ERROR_COLUMN

# (metric name, column title, format) of the comparison table, when some run has it.
TABLE_COLUMNS = (
    ('k_rho', 'k_ρ', 'g'),
    ('k_alpha', 'k_α', 'g'),
    ('k_beta', 'k_β', 'g'),
    ('motor_model', N_('motor model'), 's'),
    ('sim_duration_s', N_('sim time [s]'), '.2f'),
    ('time_to_goal_s', N_('time to goal [s]'), '.2f'),
    ('time_to_goal_ratio', N_('ratio to bound'), '.3f'),
    ('final_distance_to_goal_m', N_('final distance to goal [m]'), '.4f'),
    ('path_length_sim_m', N_('path [m]'), '.2f'),
    ('final_position_error_m', N_('final error [m]'), '.4f'),
    ('max_position_error_m', N_('max error [m]'), '.4f'),
    ('rms_position_error_m', N_('RMS error [m]'), '.4f'),
)
DASHES = ('-', (0, (6, 2)), (0, (2, 1.5)), (0, (6, 2, 1.5, 2)), (0, (1, 1)))
MARKERS = ('o', 's', '^', 'D', 'v', 'P', 'X')
WIDEST_LINE = 3.4
NARROWER_BY = 0.6
NARROWEST_LINE = 1.0
LINE_ALPHA = 0.75
MARKS_PER_CURVE = 8


def run_style(index, samples):
    """
    Return the matplotlib line style of run ``index`` (0 first) of ``samples`` points.

    Colour, dash pattern and marker of its own; the first run widest and lowest, each
    later one narrower and on top, half transparent, its markers shifted along the curve,
    so that runs of the same path all stay visible.
    """
    spacing = max(samples // MARKS_PER_CURVE, 1)
    return {'color': f'C{index % 10}', 'linestyle': DASHES[index % len(DASHES)],
            'linewidth': max(WIDEST_LINE - NARROWER_BY * index, NARROWEST_LINE),
            'alpha': LINE_ALPHA, 'zorder': 2 + index, 'marker': MARKERS[index % len(MARKERS)],
            'markersize': 5, 'markevery': ((index * spacing) // 3 % spacing, spacing),
            'markeredgecolor': 'black', 'markeredgewidth': 0.5}


def check_same_scenario(runs):
    """Raise InputError unless there are at least two runs, all of one scenario."""
    if len(runs) < 2:
        raise InputError(f'a comparison needs at least two runs, got {len(runs)}')
    scenarios = sorted({run.scenario for run in runs})
    if len(scenarios) > 1:
        listing = '; '.join(f'{run.folder} is {run.scenario}' for run in runs)
        raise InputError(f'runs of different scenarios cannot be compared ({listing}); give '
                         'runs of one scenario')
    return scenarios[0]


def _metric(run, name):
    if name == 'motor_model':
        return (run.metrics.get('simulator') or {}).get('motor_model')
    return run.metrics.get(name)


def run_label(run):
    """Return a legend label: the folder name and the gains or motor model when recorded."""
    parts = [run.name]
    if all(run.metrics.get(k) is not None for k in ('k_rho', 'k_alpha', 'k_beta')):
        gains = (number(run.metrics[k]) for k in ('k_rho', 'k_alpha', 'k_beta'))
        parts.append('k = ' + ' / '.join(gains))
    motor = _metric(run, 'motor_model')
    if motor:
        parts.append(str(motor))
    return ', '.join(parts)


def comparison_table(runs):
    """Return a Table, one row per run, of the TABLE_COLUMNS that some run has."""
    columns = [(name, title, spec) for name, title, spec in TABLE_COLUMNS
               if any(_metric(run, name) is not None for run in runs)]
    rows = []
    for run in runs:
        row = [run.name]
        for name, _title, spec in columns:
            value = _metric(run, name)
            if value is None:
                row.append('–')
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                row.append(format(value, spec) if spec != 's' else number(value))
            else:
                row.append(number(value))
        rows.append(tuple(row))
    return Table((_('run'),) + tuple(_(title) for _n, title, _s in columns), tuple(rows))


def comparison_figure(runs):
    """Return a matplotlib Figure overlaying the runs' paths and error curves."""
    from matplotlib.figure import Figure as MplFigure  # only when a figure is asked for

    scenario = check_same_scenario(runs)
    with_goal = any(run.metrics.get('goal') for run in runs)
    curves = [(POSITION_ERROR_COLUMN, _('position error [m]'),
               _('Position error: simulated robot − its exact model'))]
    if with_goal:
        curves.append((DISTANCE_TO_GOAL_COLUMN, _('distance to the goal [m]'),
                       _('Distance to the goal')))
    figure = MplFigure(figsize=(12.0, 6.0), layout='constrained')
    grid = figure.add_gridspec(len(curves), 2, width_ratios=(1.1, 1.0))
    paths = figure.add_subplot(grid[:, 0])
    panels = [figure.add_subplot(grid[index, 1]) for index in range(len(curves))]
    for index, run in enumerate(runs):
        poses = run.robot_poses
        label = run_label(run)
        style = run_style(index, len(poses))
        paths.plot(poses[:, 0], poses[:, 1], label=label, **style)
        color, on_top = style['color'], 20 + index
        paths.plot(poses[0, 0], poses[0, 1], marker='o', color=color, markersize=7,
                   markeredgecolor='black', linestyle='none', zorder=on_top)
        goal = run.metrics.get('goal')
        if goal:
            paths.plot(goal[0], goal[1], marker='*', color=color, markersize=14,
                       markeredgecolor='black', linestyle='none', zorder=on_top)
        for axes, (column, _ylabel, _title) in zip(panels, curves):
            axes.plot(run.times_s, run.column(column), label=label,
                      **run_style(index, len(run.times_s)))
    paths.plot([], [], marker='o', color='grey', markeredgecolor='black', linestyle='none',
               label=_('start'))
    if with_goal:
        paths.plot([], [], marker='*', color='grey', markeredgecolor='black', markersize=12,
                   linestyle='none', label=_('goal'))
    paths.set_aspect('equal', adjustable='datalim')
    paths.set_xlabel(_('x [m] (global frame I)'))
    paths.set_ylabel(_('y [m] (global frame I)'))
    paths.set_title(_('Paths of the robot'))
    paths.grid(True, alpha=0.3)
    paths.legend(loc='best', fontsize=8)
    for axes, (_column, ylabel, title) in zip(panels, curves):
        axes.set_xlabel(_('simulation time t [s]'))
        axes.set_ylabel(ylabel)
        axes.set_title(title)
        axes.grid(True, alpha=0.3)
        axes.set_ylim(bottom=0.0)
    panels[0].legend(loc='best', fontsize=8)
    figure.suptitle(_('{scenario}: {count} runs compared').format(
        scenario=scenario, count=len(runs)))
    return figure


def comparison_blocks(runs, figure_path):
    """Return the report section of a comparison whose figure was saved at ``figure_path``."""
    scenario = check_same_scenario(runs)
    with_goal = any(run.metrics.get('goal') for run in runs)
    text = (_('The runs side by side: paths in frame I (circles: starts; stars: goals), the '
              'position error against each run’s exact model and the distance to the goal '
              'over simulation time; each run with its own colour, dashes and markers, the '
              'later ones narrower on top, so that runs of the same path stay visible.')
            if with_goal else
            _('The runs side by side: paths in frame I (circles: starts) and the position '
              'error against each run’s exact model over simulation time; each run with its '
              'own colour, dashes and markers, the later ones narrower on top, so that runs '
              'of the same path stay visible.'))
    return [Heading(3, _('Comparison of the {count} {scenario} runs').format(
                count=len(runs), scenario=scenario)),
            Paragraph(text), comparison_table(runs),
            Figure(figure_path, _('{scenario}: the runs compared ({name})').format(
                scenario=scenario, name=figure_path.name))]
