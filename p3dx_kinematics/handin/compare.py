"""
Several saved runs of one scenario side by side: overlaid paths and errors, a metrics table.

The figure has the paths in the global frame I (equal aspect, each run's start and, for
go_to_pose, its goal marked), the position error (simulated robot against its exact model)
over simulation time and, for go_to_pose, the distance to the goal over time. The table
lists per run what differs between such runs (gains, motor model) and the figures that
judge them. Runs of different scenarios are refused: their curves mean different things.
Reads SavedRun objects only; no rclpy.
"""

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.report_blocks import Figure, Heading, Paragraph, Table
from p3dx_kinematics.handin.report_sections import number

# (metric name, column title, format) of the comparison table, when some run has it.
TABLE_COLUMNS = (
    ('k_rho', 'k_ρ', 'g'),
    ('k_alpha', 'k_α', 'g'),
    ('k_beta', 'k_β', 'g'),
    ('motor_model', 'motor model', 's'),
    ('sim_duration_s', 'sim time [s]', '.2f'),
    ('time_to_goal_s', 'time to goal [s]', '.2f'),
    ('time_to_goal_ratio', 'ratio to bound', '.3f'),
    ('final_distance_to_goal_m', 'final distance to goal [m]', '.4f'),
    ('path_length_sim_m', 'path [m]', '.2f'),
    ('final_position_error_m', 'final error [m]', '.4f'),
    ('max_position_error_m', 'max error [m]', '.4f'),
    ('rms_position_error_m', 'RMS error [m]', '.4f'),
)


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
    return Table(('run',) + tuple(title for _n, title, _s in columns), tuple(rows))


def comparison_figure(runs):
    """Return a matplotlib Figure overlaying the runs' paths and error curves."""
    from matplotlib.figure import Figure as MplFigure  # only when a figure is asked for

    scenario = check_same_scenario(runs)
    with_goal = any(run.metrics.get('goal') for run in runs)
    curves = [('position_error_m', 'position error [m]',
               'Position error: simulated robot − its exact model')]
    if with_goal:
        curves.append(('distance_to_goal_m', 'distance to the goal [m]',
                       'Distance to the goal'))
    figure = MplFigure(figsize=(12.0, 6.0), layout='constrained')
    grid = figure.add_gridspec(len(curves), 2, width_ratios=(1.1, 1.0))
    paths = figure.add_subplot(grid[:, 0])
    panels = [figure.add_subplot(grid[index, 1]) for index in range(len(curves))]
    colors = [f'C{index % 10}' for index in range(len(runs))]
    for run, color in zip(runs, colors):
        poses = run.robot_poses
        label = run_label(run)
        paths.plot(poses[:, 0], poses[:, 1], color=color, linewidth=1.6, label=label)
        paths.plot(poses[0, 0], poses[0, 1], marker='o', color=color, markersize=7,
                   markeredgecolor='black', linestyle='none')
        goal = run.metrics.get('goal')
        if goal:
            paths.plot(goal[0], goal[1], marker='*', color=color, markersize=14,
                       markeredgecolor='black', linestyle='none')
        for axes, (column, _ylabel, _title) in zip(panels, curves):
            axes.plot(run.times_s, run.column(column), color=color, linewidth=1.3,
                      label=label)
    paths.plot([], [], marker='o', color='grey', markeredgecolor='black', linestyle='none',
               label='start')
    if with_goal:
        paths.plot([], [], marker='*', color='grey', markeredgecolor='black', markersize=12,
                   linestyle='none', label='goal')
    paths.set_aspect('equal', adjustable='datalim')
    paths.set_xlabel('x [m] (global frame I)')
    paths.set_ylabel('y [m] (global frame I)')
    paths.set_title('Paths of the robot')
    paths.grid(True, alpha=0.3)
    paths.legend(loc='best', fontsize=8)
    for axes, (_column, ylabel, title) in zip(panels, curves):
        axes.set_xlabel('simulation time t [s]')
        axes.set_ylabel(ylabel)
        axes.set_title(title)
        axes.grid(True, alpha=0.3)
        axes.set_ylim(bottom=0.0)
    panels[0].legend(loc='best', fontsize=8)
    figure.suptitle(f'{scenario}: {len(runs)} runs compared')
    return figure


def comparison_blocks(runs, figure_path):
    """Return the report section of a comparison whose figure was saved at ``figure_path``."""
    scenario = check_same_scenario(runs)
    with_goal = any(run.metrics.get('goal') for run in runs)
    text = ('The runs side by side: paths in frame I (circles: starts; stars: goals), the '
            'position error against each run’s exact model and the distance to the goal '
            'over simulation time.' if with_goal else
            'The runs side by side: paths in frame I (circles: starts) and the position '
            'error against each run’s exact model over simulation time.')
    return [Heading(3, f'Comparison of the {len(runs)} {scenario} runs'), Paragraph(text),
            comparison_table(runs),
            Figure(figure_path, f'{scenario}: the runs compared ({figure_path.name})')]
