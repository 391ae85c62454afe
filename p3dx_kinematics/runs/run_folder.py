"""
A saved run, read back from its run folder: the trajectory table and the metrics.

A run folder (``results/<scenario>/<YYYYmmdd-HHMMSS>[_<run_name>]/`` or a scenario's
``latest`` link) holds ``<scenario>_trajectory.csv`` and ``<scenario>_metrics.json`` as
path_plotter writes them (see ``p3dx_kinematics.runs.recording.CSV_COLUMNS``): one row per
odom sample, poses in the global frame I [m, rad], simulation time [s], NaN where a value
is missing. A run of the exact model alone (point 1's motions, no simulator) has the
``exact_*`` pose columns and no ``sim_*`` ones. A run folder's bag (``<run folder>/bag``,
see ``runs.bag_writer``) stands for its run folder, so p3dx_replay and p3dx_report take
either; a bag without its run folder around it is refused (the figures of a run, its
metrics, are in the run folder's JSON, not in the bag). Anything that is not such a folder
is refused with an InputError that names the path and what was expected. No rclpy.
"""

import csv
import json
import math
from pathlib import Path

import numpy as np
from p3dx_kinematics.errors import InputError, quote_input
from p3dx_kinematics.runs.bag_writer import is_bag_folder

TRAJECTORY_SUFFIX = '_trajectory.csv'
METRICS_SUFFIX = '_metrics.json'
SIM_COLUMNS = ('sim_x_m', 'sim_y_m', 'sim_theta_rad')
EXACT_COLUMNS = ('exact_x_m', 'exact_y_m', 'exact_theta_rad')


class SavedRun:
    """
    One run read from disk.

    ``folder`` is the resolved run folder, ``scenario`` its scenario name, ``columns`` a
    dict of column name to a float array (one value per odom sample, in time order),
    ``metrics`` the metrics JSON as a dict.
    """

    def __init__(self, folder, scenario, columns, metrics):
        """Hold an already read run; use ``load_run`` to read one from disk."""
        self.folder = Path(folder)
        self.scenario = scenario
        self.columns = columns
        self.metrics = metrics

    @property
    def name(self):
        """Return the folder's name, such as ``20261215-150423_fast``, for legends and titles."""
        return self.folder.name

    @property
    def times_s(self):
        """Return the simulation time of every sample [s]."""
        return self.columns['t_s']

    @property
    def has_simulation(self):
        """Return True when the run has the simulated robot's poses (``sim_*`` columns)."""
        return all(name in self.columns for name in SIM_COLUMNS)

    @property
    def sim_poses(self):
        """Return the simulated robot's poses, (N, 3): x [m], y [m], theta [rad] in I (or NaN)."""
        return np.column_stack([self.column(name) for name in SIM_COLUMNS])

    @property
    def exact_poses(self):
        """Return the exact model's poses, (N, 3) in I; all NaN when the run had none."""
        return np.column_stack([self.column(name) for name in EXACT_COLUMNS])

    @property
    def robot_poses(self):
        """Return the poses of the robot to draw: the simulated one, else the exact model."""
        return self.sim_poses if self.has_simulation else self.exact_poses

    def column(self, name):
        """Return column ``name`` as a float array, all NaN when this run has no such column."""
        if name in self.columns:
            return self.columns[name]
        return np.full(len(self.times_s), math.nan)

    def figure_paths(self):
        """Return the PNG figures of the run folder, sorted by name."""
        return sorted(self.folder.glob('*.png'))


def load_run(path):
    """
    Read the run folder at ``path`` (or its bag folder) and return a SavedRun.

    Raises InputError naming the path when it is not a run folder, a file is missing,
    unreadable or malformed (the CSV line and column), or the samples are not in time order.
    """
    folder = Path(path).expanduser()
    if not folder.is_dir():
        raise InputError(f'{quote_input(path)}: no such run folder (expected a folder such '
                         'as results/go_to_pose/latest)')
    folder = folder.resolve()
    if is_bag_folder(folder):
        folder = _run_folder_of_bag(path, folder)
    csv_path = _single_file(folder, TRAJECTORY_SUFFIX)
    metrics_path = _single_file(folder, METRICS_SUFFIX)
    scenario = csv_path.name[:-len(TRAJECTORY_SUFFIX)]
    metrics = _read_metrics(metrics_path)
    columns = _read_trajectory(csv_path)
    return SavedRun(folder, metrics.get('scenario', scenario), columns, metrics)


def _run_folder_of_bag(path, bag):
    """Return the run folder that holds the bag folder ``bag``, or raise InputError."""
    run_folder = bag.parent
    if not any(run_folder.glob('*' + TRAJECTORY_SUFFIX)):
        raise InputError(
            f'{quote_input(path)}: a bag without its run folder (expected the bag/ of a run '
            f'folder, next to its *{TRAJECTORY_SUFFIX} and *{METRICS_SUFFIX}: the video and '
            "the report take the run's metrics from those, and a bag does not hold them)")
    return run_folder


def _single_file(folder, suffix):
    found = sorted(folder.glob('*' + suffix))
    if not found:
        raise InputError(f'{folder}: no *{suffix} in this folder (expected a run folder '
                         'written by path_plotter or p3dx_demo)')
    if len(found) > 1:
        names = ', '.join(path.name for path in found)
        raise InputError(f'{folder}: more than one *{suffix} ({names}); expected one run')
    return found[0]


def _read_metrics(path):
    try:
        text = path.read_text(encoding='utf-8')
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f'{path}: cannot read ({error})') from error
    try:
        metrics = json.loads(text)
    except json.JSONDecodeError as error:
        raise InputError(f'{path}: line {error.lineno}: not valid JSON ({error.msg})') from error
    if not isinstance(metrics, dict):
        raise InputError(f'{path}: expected a JSON object of metrics, '
                         f'found {type(metrics).__name__}')
    return metrics


def _read_trajectory(path):
    try:
        with open(path, newline='', encoding='utf-8') as stream:
            rows = list(csv.reader(stream))
    except (OSError, UnicodeDecodeError, csv.Error) as error:
        raise InputError(f'{path}: cannot read ({error})') from error
    if not rows:
        raise InputError(f'{path}: empty file (expected a header line and samples)')
    header = [name.strip() for name in rows[0]]
    if 't_s' not in header or not (set(SIM_COLUMNS) <= set(header)
                                   or set(EXACT_COLUMNS) <= set(header)):
        raise InputError(f'{path}: line 1: expected a header with t_s and the pose columns '
                         f'{", ".join(SIM_COLUMNS)} or {", ".join(EXACT_COLUMNS)}')
    values = np.empty((len(rows) - 1, len(header)))
    for line_number, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise InputError(f'{path}: line {line_number}: {len(row)} values, '
                             f'expected {len(header)} (one per header column)')
        for index, text in enumerate(row):
            try:
                values[line_number - 2, index] = float(text)
            except ValueError:
                raise InputError(f'{path}: line {line_number}: column {header[index]}: '
                                 f'{quote_input(text)} is not a number') from None
    times = values[:, header.index('t_s')]
    if not len(times):
        raise InputError(f'{path}: no samples (the run saved a header only)')
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0.0):
        raise InputError(f'{path}: column t_s: expected finite simulation times in '
                         'increasing order')
    return {name: values[:, index] for index, name in enumerate(header)}
