"""
The run-folder format: the files of one run, their columns and keys, the writer, the reader.

A run folder (``results/<scenario>/<YYYYmmdd-HHMMSS>[_<run_name>]/`` or a scenario's
``latest`` link; where it goes is ``runs.folders``) holds, for scenario ``<scenario>``:

- ``<scenario>_trajectory.csv`` (``trajectory_csv_name``): a header of ``CSV_COLUMNS``,
  then one row per odom sample in time order; poses in the global frame I [m, rad], the
  simulation time ``t_s`` [s], the units in the column names, ``nan`` where a value is
  missing. A run of the exact model alone (point 1's motions, no simulator) has the
  columns ``EXACT_RUN_COLUMNS`` only.
- ``<scenario>_metrics.json`` (``metrics_json_name``): the summary figures, an object
  whose keys ``RUN_METRICS_KEYS`` every recorded run has (``RunRecording.metrics``, in
  that order), merged with the scenario node's own; ``null`` where a figure has no value.
- ``<scenario>_<figure>.png`` (``figure_name``, figures ``FIGURES``), written after the
  data; ``run.mp4`` (``VIDEO_NAME``), last, when a video was asked for; ``bag/``
  (``runs.bag_writer.BAG_FOLDER``), the run's rosbag2 bag.

``write_run_data`` writes the CSV and the JSON of a recording (atomically, through
``runs.writer.ResultsWriter``; no matplotlib), ``load_run`` reads a folder back into a
``SavedRun``. A run folder's bag (``<run folder>/bag``, see ``runs.bag_writer``) stands for
its run folder, so p3dx_replay and p3dx_report take either; a bag without its run folder
around it is refused (the figures of a run, its metrics, are in the run folder's JSON, not
in the bag). Anything that is not such a folder is refused with an InputError that names
the path and what was expected. No rclpy.
"""

import csv
import json
import math
from pathlib import Path

import numpy as np
from p3dx_kinematics.errors import InputError, quote_input
from p3dx_kinematics.runs.bag_writer import is_bag_folder
from p3dx_kinematics.runs.writer import ResultsWriter

TRAJECTORY_SUFFIX = '_trajectory.csv'
METRICS_SUFFIX = '_metrics.json'
FIGURES = ('trajectory', 'error', 'controller')
"""The PNG figures of a run folder, in the order a report shows them."""
VIDEO_NAME = 'run.mp4'

TIME_COLUMN = 't_s'
SIM_COLUMNS = ('sim_x_m', 'sim_y_m', 'sim_theta_rad')
"""The simulated robot's pose (odom) in I."""
EXACT_COLUMNS = ('exact_x_m', 'exact_y_m', 'exact_theta_rad')
"""The exact model's pose (ideal_odom) interpolated to the odom stamp, in I."""
POSITION_ERROR_COLUMN = 'position_error_m'
"""|(x, y)_sim - (x, y)_exact| [m]."""
HEADING_ERROR_COLUMN = 'heading_error_rad'
"""wrap(theta_sim - theta_exact) [rad], in (-pi, pi]."""
DISTANCE_TO_GOAL_COLUMN = 'distance_to_goal_m'
MEASURED_TWIST_COLUMNS = ('sim_v_m_s', 'sim_omega_rad_s')
"""The simulated robot's twist (odom), v [m/s] and omega [rad/s] in frame R."""
WHEEL_SPEED_COLUMNS = ('left_wheel_rad_s', 'right_wheel_rad_s')
"""The measured wheel speeds (joint_states) [rad/s]."""
WHEEL_COMMAND_COLUMNS = ('left_wheel_cmd_rad_s', 'right_wheel_cmd_rad_s')
"""The scenario node's wheel command for the sample (its lockstep answer) [rad/s]."""
COMMANDED_TWIST_COLUMNS = ('v_cmd_m_s', 'omega_cmd_rad_s')
"""The twist of the commanded wheel speeds, v [m/s] and omega [rad/s]."""
PHASE_COLUMN = 'phase'
"""The number of the scenario's latest event at the sample (0 before the first)."""
CSV_COLUMNS = (
    TIME_COLUMN, *SIM_COLUMNS, *EXACT_COLUMNS,
    POSITION_ERROR_COLUMN, HEADING_ERROR_COLUMN, DISTANCE_TO_GOAL_COLUMN,
    *MEASURED_TWIST_COLUMNS, *WHEEL_SPEED_COLUMNS, *WHEEL_COMMAND_COLUMNS,
    *COMMANDED_TWIST_COLUMNS, PHASE_COLUMN)
"""The columns of a recorded run's trajectory CSV, in file order."""
EXACT_RUN_COLUMNS = (TIME_COLUMN, *EXACT_COLUMNS)
"""The columns of a run of the exact model alone (pose_calculator)."""

RUN_METRICS_KEYS = (
    'scenario', 'title', 'samples', 'exact_samples', 'error_samples',
    'sim_start_time_s', 'sim_end_time_s', 'sim_duration_s',
    'path_length_sim_m', 'path_length_exact_m', 'final_pose_sim', 'final_pose_exact',
    'final_position_error_m', 'max_position_error_m', 'rms_position_error_m',
    'final_heading_error_rad', 'final_heading_error_deg', 'max_abs_heading_error_deg',
    'outcome', 'exact_model', 'events', 'missing_events', 'gaps', 'missing_samples',
    'simulator')
"""
The keys of every recorded run's metrics JSON, in file order (a run with a goal adds
``GOAL_METRICS_KEYS``). ``events`` is a list of ``{EVENT_TIME_KEY: t [s], EVENT_LABEL_KEY:
label}``; ``gaps`` of ``{'from_s', 'to_s', 'missing_samples'}``; ``outcome`` one of
``completed``, ``aborted``, ``interrupted``, ``ended_by_user``, ``unfinished``.
"""
GOAL_METRICS_KEYS = ('goal', 'final_distance_to_goal_m', 'final_heading_error_to_goal_rad',
                     'final_heading_error_to_goal_deg')
EVENT_TIME_KEY = 't_s'
EVENT_LABEL_KEY = 'label'


def trajectory_csv_name(scenario):
    """Return the file name of a run's trajectory CSV, ``<scenario>_trajectory.csv``."""
    return f'{scenario}{TRAJECTORY_SUFFIX}'


def metrics_json_name(scenario):
    """Return the file name of a run's metrics JSON, ``<scenario>_metrics.json``."""
    return f'{scenario}{METRICS_SUFFIX}'


def figure_name(scenario, figure):
    """Return the file name of a run's figure (one of FIGURES): ``<scenario>_<figure>.png``."""
    return f'{scenario}_{figure}.png'


def event_entry(time_s, label):
    """Return one event of the metrics' ``events``: sim time [s] and label."""
    return {EVENT_TIME_KEY: time_s, EVENT_LABEL_KEY: label}


def write_run_data(folder, recording, metrics=None):
    """
    Write ``<scenario>_trajectory.csv``, then ``<scenario>_metrics.json``; return the paths.

    ``recording`` is a ``runs.recording.RunRecording`` (its rows have ``CSV_COLUMNS``);
    ``metrics`` defaults to its ``metrics()``. Needs neither matplotlib nor any figure: the
    quick part of a save, the one to finish before anything else when the user is waiting
    to stop. Returns ``{'trajectory_csv': path, 'metrics_json': path}``.
    """
    writer = ResultsWriter(folder)
    scenario = recording.scenario
    return {
        'trajectory_csv': writer.write_csv(trajectory_csv_name(scenario), CSV_COLUMNS,
                                           recording.csv_rows()),
        'metrics_json': writer.write_json(
            metrics_json_name(scenario), recording.metrics() if metrics is None else metrics)}


def write_exact_run_data(writer, scenario, times_s, poses, metrics):
    """
    Write the CSV (``EXACT_RUN_COLUMNS``) and the JSON of a run of the exact model alone.

    ``writer`` is the run folder's ResultsWriter, ``times_s`` the sample times [s] (N),
    ``poses`` the exact poses (N, 3) in I [m, m, rad], ``metrics`` a JSON-ready dict.
    """
    writer.write_csv(trajectory_csv_name(scenario), EXACT_RUN_COLUMNS,
                     np.column_stack((times_s, poses)).tolist())
    writer.write_json(metrics_json_name(scenario), metrics)


class SavedRun:
    """
    One run read from disk.

    ``folder`` is the resolved run folder, ``scenario`` its scenario name, ``columns`` a
    dict of column name to a float array (one value per odom sample, in time order),
    ``metrics`` the metrics JSON as a dict, read from the file ``metrics_path``.
    """

    def __init__(self, folder, scenario, columns, metrics, metrics_path=None):
        """Hold an already read run; use ``load_run`` to read one from disk."""
        self.folder = Path(folder)
        self.scenario = scenario
        self.columns = columns
        self.metrics = metrics
        self.metrics_path = Path(metrics_path) if metrics_path is not None \
            else self.folder / metrics_json_name(scenario)

    @property
    def name(self):
        """Return the folder's name, such as ``20261215-150423_fast``, for legends and titles."""
        return self.folder.name

    @property
    def times_s(self):
        """Return the simulation time of every sample [s]."""
        return self.columns[TIME_COLUMN]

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

    @property
    def events(self):
        """Return the scenario's events of the metrics, ``(sim time [s], label)`` in time order."""
        return sorted((float(event[EVENT_TIME_KEY]), str(event[EVENT_LABEL_KEY]))
                      for event in self.metrics.get('events') or []
                      if isinstance(event, dict) and EVENT_TIME_KEY in event
                      and EVENT_LABEL_KEY in event)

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
    return SavedRun(folder, metrics.get('scenario', scenario), columns, metrics, metrics_path)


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
    if TIME_COLUMN not in header or not (set(SIM_COLUMNS) <= set(header)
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
    times = values[:, header.index(TIME_COLUMN)]
    if not len(times):
        raise InputError(f'{path}: no samples (the run saved a header only)')
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0.0):
        raise InputError(f'{path}: column t_s: expected finite simulation times in '
                         'increasing order')
    return {name: values[:, index] for index, name in enumerate(header)}
