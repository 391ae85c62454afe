"""
``pose_calculator``: assignment point 1 on the command line, shown step by step.

With no arguments it solves the assignment's problem. ``--initial-pose X Y THETA`` and
repeated ``--motion FRAME VX VY W DURATION`` (FRAME is R or I) pose another one, or
``--problem FILE`` reads it from YAML/JSON. Numbers may be written as ``-pi``, ``pi/4``.
``--results-dir DIR`` also saves the motions as a run folder
``DIR/pose_calculator/<YYYYmmdd-HHMMSS>[_<run_name>]/`` (the exact path sampled every 10 ms
in ``pose_calculator_trajectory.csv``, both methods' steps in ``pose_calculator_metrics.json``,
``pose_calculator_trajectory.png``) for p3dx_report and p3dx_replay.
A user mistake prints one line on stderr and exits with code 2.
"""

import argparse
import json
import math
import sys

import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.limits import check_pose
from p3dx_kinematics.kinematics.motion_sequence import (
    ASSIGNMENT_INITIAL_POSE, ASSIGNMENT_MOTIONS, METHODS, Motion, ROBOT_FRAME,
    sample_exact_motions, solve_motions)
from p3dx_kinematics.number_expressions import parse_number
from p3dx_kinematics.package_paths import find_resource
from p3dx_kinematics.runs.folders import RunFolders
from p3dx_kinematics.runs.run_folder import figure_name, write_exact_run_data
from p3dx_kinematics.runs.writer import ResultsWriter
import yaml

EXIT_USAGE = 2
SCENARIO = 'pose_calculator'
SAMPLING_STEP_S = 0.01

SEED_NOTE = """
Note on the seed's answer [11.4455, 0.2192, -pi/8]: its x and y are the Euler result above;
its theta has a sign error: -5pi/8 + (-pi/4)(2 s) = -9pi/8, which is 7pi/8 = 157.5 deg
wrapped, not -pi/8. The exact pose differs from the Euler one because the robot turns
while it moves: it follows arcs, not straight lines."""


class _OneLineArgumentParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message):
        self.exit(EXIT_USAGE, f'pose_calculator: error: {message} (see --help)\n')


def build_argument_parser():
    """Return the command-line parser of pose_calculator."""
    parser = _OneLineArgumentParser(
        prog='pose_calculator',
        description='Pose of a mobile robot after consecutive constant-velocity motions '
                    '(assignment point 1), shown step by step.',
        epilog='Example: pose_calculator --initial-pose 0 0 0 --motion R 1 0 pi/2 2 '
               "--motion I 0.5 0 0 1. With no problem given, the assignment's point 1 is "
               'solved.')
    parser.add_argument('--method', choices=METHODS + ('both',), default='exact',
                        help="exact: closed-form arcs (default); euler: the seed's single "
                             'step per motion; both: side by side with the difference')
    parser.add_argument('--initial-pose', nargs=3, metavar=('X', 'Y', 'THETA'),
                        help='start pose in the global frame [m, m, rad]')
    parser.add_argument('--motion', nargs=5, action='append',
                        metavar=('FRAME', 'VX', 'VY', 'W', 'DURATION'),
                        help='a constant velocity in frame R (robot) or I (global) '
                             '[m/s, m/s, rad/s] held for DURATION [s]; repeat for more')
    parser.add_argument('--problem', metavar='FILE',
                        help='YAML or JSON file with initial_pose and motions '
                             '(frame, velocity, duration); a bare name is looked up in '
                             "the package's resources/ (e.g. point1_assignment.yaml)")
    parser.add_argument('--json', action='store_true', help='print a machine-readable result')
    parser.add_argument('--results-dir', metavar='DIR',
                        help='also save the motions as a run folder '
                             'DIR/pose_calculator/<time>[_<run name>]/ (trajectory CSV, '
                             'metrics JSON with the steps, figure) and point '
                             'DIR/pose_calculator/latest at it')
    parser.add_argument('--run-name', default='', metavar='NAME',
                        help='suffix of the run folder name (with --results-dir)')
    return parser


def motion_from_values(frame, values, duration, where):
    """Build a Motion from text or numbers; ``where`` names the source in error messages."""
    frame_text = str(frame).strip().upper()
    if len(values) != 3:
        raise InputError(f'{where}: velocity needs 3 numbers, got {len(values)}: {values!r}')
    velocity = tuple(parse_number(v, f'{where} velocity') for v in values)
    seconds = parse_number(duration, f'{where} duration')
    try:
        return Motion(frame_text, velocity, seconds)
    except InputError as error:
        raise InputError(f'{where}: {error}') from None


def pose_from_values(values, where):
    """Return a pose tuple from 3 numbers/expressions."""
    if not isinstance(values, (list, tuple)) or len(values) != 3:
        raise InputError(f'{where}: expected 3 numbers [x, y, theta], got {values!r}')
    return check_pose([parse_number(v, where) for v in values], where)


def load_problem_file(path):
    """Return ``(initial_pose, motions)`` read from a YAML/JSON problem file."""
    try:
        with open(path, encoding='utf-8-sig') as stream:
            document = yaml.safe_load(stream)
    except OSError as error:
        raise InputError(f'{path}: cannot read problem file: {error.strerror}') from None
    except UnicodeDecodeError as error:
        raise InputError(f'{path}: not a UTF-8 text file (byte {error.start}); expected a '
                         'YAML or JSON problem file') from None
    except yaml.YAMLError as error:
        raise InputError(f'{path}: not valid YAML/JSON: {error}'.replace('\n', ' ')) from None
    if not isinstance(document, dict) or 'motions' not in document:
        raise InputError(f'{path}: expected a mapping with initial_pose and motions')
    initial_pose = pose_from_values(document.get('initial_pose', [0, 0, 0]),
                                    f'{path}: initial_pose')
    entries = document['motions']
    if not isinstance(entries, list) or not entries:
        raise InputError(f'{path}: motions must be a non-empty list')
    motions = []
    for number, entry in enumerate(entries, start=1):
        where = f'{path}: motion {number}'
        if not isinstance(entry, dict) or not {'frame', 'velocity', 'duration'} <= set(entry):
            raise InputError(f'{where}: expected frame, velocity and duration, got {entry!r}')
        velocity = entry['velocity']
        if not isinstance(velocity, list):
            raise InputError(f'{where}: velocity must be a list of 3 numbers, got {velocity!r}')
        motions.append(motion_from_values(entry['frame'], velocity, entry['duration'], where))
    return initial_pose, motions


def problem_from_arguments(arguments):
    """Return ``(initial_pose, motions)`` from parsed arguments (default: the assignment)."""
    if arguments.problem and (arguments.motion or arguments.initial_pose):
        raise InputError('give either --problem or --initial-pose/--motion, not both')
    if arguments.problem:
        return load_problem_file(str(find_resource(arguments.problem)))
    if not arguments.motion:
        initial = (pose_from_values(arguments.initial_pose, '--initial-pose')
                   if arguments.initial_pose else ASSIGNMENT_INITIAL_POSE)
        return initial, list(ASSIGNMENT_MOTIONS) if not arguments.initial_pose else []
    initial = (pose_from_values(arguments.initial_pose, '--initial-pose')
               if arguments.initial_pose else (0.0, 0.0, 0.0))
    motions = [motion_from_values(frame, values, duration, f'--motion {number}')
               for number, (frame, *values, duration) in enumerate(arguments.motion, start=1)]
    return initial, motions


def _vector(values):
    # round first so that -0.00001 prints as 0.0000, not -0.0000
    return '[' + ', '.join(f'{round(float(v), 4) + 0.0: .4f}' for v in values) + ']'


def _pose(values):
    return f'{_vector(values)}  (theta = {math.degrees(values[2]):.2f} deg)'


def format_steps(initial_pose, steps, method):
    """Return the step-by-step working of one method as text."""
    lines = [f'Method: {method}' + (' (closed-form arcs, SE(2))' if method == 'exact'
                                    else " (the seed's single Euler step per motion)")]
    lines.append(f'  t = 0.000 s   xi_I0 = {_pose(initial_pose)}')
    time_s = 0.0
    for step in steps:
        motion = step.motion
        t0, time_s = time_s, time_s + motion.duration_s
        frame = 'robot frame R' if motion.frame == ROBOT_FRAME else 'global frame I'
        symbol = 'xi_dot_R' if motion.frame == ROBOT_FRAME else 'xi_dot_I'
        lines.append('')
        lines.append(f'  Motion {step.index}: {frame}, {symbol} = {_vector(motion.velocity)} '
                     f'for {motion.duration_s:.3f} s   (t = {t0:.3f} -> {time_s:.3f} s)')
        if motion.frame == ROBOT_FRAME:
            lines.append(f'    R(theta)^-1 at theta = {step.start_pose[2]:.4f} rad:')
            lines.extend('      ' + _vector(row) for row in step.rotation_inverse)
            lines.append(f'    xi_dot_I = R(theta)^-1 xi_dot_R = {_vector(step.global_velocity)}'
                         + ('   (at the start of the motion)' if method == 'exact' else ''))
        if step.arc_chord_robot is not None:
            dtheta = step.displacement[2]
            lines.append(f'    arc: dtheta = theta_dot t = {dtheta:.4f} rad')
            lines.append(f'    chord in the start robot frame = t V(dtheta) [x_dot_R, y_dot_R] = '
                         f'{_vector(step.arc_chord_robot)}')
            lines.append(f'    displacement in I = R(theta)^-1 chord = '
                         f'{_vector(step.displacement)}')
        else:
            lines.append(f'    displacement = xi_dot_I t = {_vector(step.displacement)}')
        lines.append(f'    xi_I{step.index} = {_pose(step.end_pose)}')
    final = steps[-1].end_pose if steps else np.asarray(initial_pose, dtype=float)
    lines.append('')
    lines.append(f'  Final pose after {time_s:.3f} s: x = {final[0]:.4f} m, y = {final[1]:.4f} m, '
                 f'theta = {final[2]:.4f} rad = {math.degrees(final[2]):.2f} deg')
    return '\n'.join(lines)


def _result_document(initial_pose, steps, method):
    final = steps[-1].end_pose if steps else np.asarray(initial_pose, dtype=float)
    return {
        'method': method,
        'initial_pose': [float(v) for v in initial_pose],
        'steps': [{
            'index': s.index, 'frame': s.motion.frame,
            'velocity': [float(v) for v in s.motion.velocity],
            'duration_s': s.motion.duration_s,
            'global_velocity_at_start': s.global_velocity.tolist(),
            'start_pose': s.start_pose.tolist(), 'end_pose': s.end_pose.tolist(),
        } for s in steps],
        'final_pose': {'x_m': float(final[0]), 'y_m': float(final[1]),
                       'theta_rad': float(final[2]), 'theta_deg': math.degrees(final[2])},
    }


def run_metrics(initial_pose, motions, results):
    """
    Return the metrics JSON of a pose_calculator run folder (both methods' steps).

    ``results`` maps each method ('exact', 'euler') to its ``solve_motions`` steps.
    """
    exact = results['exact'][-1].end_pose if motions else np.asarray(initial_pose, float)
    euler = results['euler'][-1].end_pose if motions else np.asarray(initial_pose, float)
    duration = sum(motion.duration_s for motion in motions)
    return {
        'scenario': SCENARIO,
        'title': 'pose after consecutive constant-velocity motions (point 1)',
        'initial_pose': [float(v) for v in initial_pose],
        'motions': [{'frame': m.frame, 'velocity': [float(v) for v in m.velocity],
                     'duration_s': m.duration_s} for m in motions],
        'sampling_step_s': SAMPLING_STEP_S,
        'sim_duration_s': duration,
        'final_pose_exact': [float(v) for v in exact],
        'final_pose_euler': [float(v) for v in euler],
        'euler_minus_exact_position_m': math.hypot(euler[0] - exact[0], euler[1] - exact[1]),
        'methods': {method: _result_document(initial_pose, steps, method)
                    for method, steps in results.items()},
        'outcome': 'completed',
    }


def motions_figure(initial_pose, motions, results, times_s, poses):
    """Return a matplotlib Figure: the exact path (arcs) and the Euler steps, in frame I."""
    from matplotlib.figure import Figure  # only when a figure is asked for

    figure = Figure(figsize=(7.0, 5.6), layout='constrained')
    axes = figure.add_subplot()
    axes.plot(poses[:, 0], poses[:, 1], color='tab:blue', linewidth=2.0,
              label='exact (closed-form arcs)')
    euler = np.vstack([np.asarray(initial_pose, float)]
                      + [step.end_pose for step in results['euler']])
    axes.plot(euler[:, 0], euler[:, 1], color='tab:red', linestyle='--', marker='o',
              markersize=4, label='Euler, one step per motion (as the 2019 solution)')
    axes.plot(*initial_pose[:2], marker='s', color='black', linestyle='none', label='start')
    for step in results['exact']:
        x, y, theta = step.end_pose
        axes.plot(x, y, marker='o', color='tab:blue', markersize=5)
        axes.annotate(f'after motion {step.index}', (x, y), textcoords='offset points',
                      xytext=(6, 6), fontsize=8, color='tab:blue')
    length = 0.04 * max(np.ptp(poses[:, 0]), np.ptp(poses[:, 1]), 1.0)
    step_count = max(1, len(times_s) // 20)
    axes.quiver(poses[::step_count, 0], poses[::step_count, 1],
                np.cos(poses[::step_count, 2]) * length, np.sin(poses[::step_count, 2]) * length,
                angles='xy', scale_units='xy', scale=1.0, color='tab:blue', alpha=0.5,
                width=0.003)
    axes.set_aspect('equal', adjustable='datalim')
    axes.grid(True, alpha=0.3)
    axes.set_xlabel('x [m] (global frame I)')
    axes.set_ylabel('y [m] (global frame I)')
    axes.set_title(f'Point 1: {len(motions)} motions, {sum(m.duration_s for m in motions):g} s '
                   '(arrows: heading)')
    axes.legend(loc='best', fontsize=8)
    return figure


def write_run_folder(results_dir, initial_pose, motions, run_name=''):
    """
    Save the motions as a run folder under ``results_dir``; return the folder's path.

    Writes the exact path sampled every SAMPLING_STEP_S (columns t_s and exact_*), the
    metrics with both methods' steps, then the figure, and points ``latest`` at the folder.
    Raises InputError for a bad run name, no motions, or a folder that cannot be written.
    """
    if not motions:
        raise InputError('--results-dir: no motions to save (give --motion or --problem, or '
                         'neither for the assignment)')
    results = {method: solve_motions(initial_pose, motions, method) for method in METHODS}
    times_s, poses = sample_exact_motions(initial_pose, motions, SAMPLING_STEP_S)
    folders = RunFolders(results_dir, SCENARIO, run_name)
    folder = folders.folder(0)
    writer = ResultsWriter(folder)
    write_exact_run_data(writer, SCENARIO, times_s, poses,
                         run_metrics(initial_pose, motions, results))
    writer.write_figure(figure_name(SCENARIO, 'trajectory'),
                        motions_figure(initial_pose, motions, results, times_s, poses))
    folders.point_latest(folder)
    return folder


def _protect_negative_expressions(argv):
    """Let argparse take ``-pi``, ``-pi/2`` as values rather than unknown options."""
    protected = []
    for token in argv:
        if token.startswith('-') and not token.startswith('--') and len(token) > 1 \
                and not token[1].isalpha() or token.startswith('-pi'):
            protected.append(' ' + token)
        else:
            protected.append(token)
    return protected


def main(argv=None):
    """Run pose_calculator; return the exit code (0, or 2 for a user mistake)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_argument_parser()
    arguments = parser.parse_args(_protect_negative_expressions(argv))
    if arguments.run_name and not arguments.results_dir:
        parser.error('--run-name names a run folder: give --results-dir too')
    try:
        initial_pose, motions = problem_from_arguments(arguments)
        methods = METHODS if arguments.method == 'both' else (arguments.method,)
        results = {method: solve_motions(initial_pose, motions, method) for method in methods}
        folder = (write_run_folder(arguments.results_dir, initial_pose, motions,
                                   arguments.run_name) if arguments.results_dir else None)
    except InputError as error:
        print(f'pose_calculator: error: {error}', file=sys.stderr)
        return EXIT_USAGE
    if arguments.json:
        document = {m: _result_document(initial_pose, s, m) for m, s in results.items()}
        print(json.dumps(document if len(document) > 1 else document[methods[0]], indent=2))
        return 0
    print('Pose after consecutive constant-velocity motions (assignment point 1)')
    print('Frames: I global, R robot; R(theta) maps I to R; poses [x m, y m, theta rad].')
    for method, steps in results.items():
        print()
        print(format_steps(initial_pose, steps, method))
    if len(results) == 2 and motions:
        exact, euler = (results[m][-1].end_pose for m in METHODS)
        difference = euler - exact
        print()
        print(f'Euler - exact: dx = {difference[0]:.4f} m, dy = {difference[1]:.4f} m, '
              f'position error = {math.hypot(difference[0], difference[1]):.4f} m')
    if not arguments.problem and not arguments.motion and not arguments.initial_pose:
        print(SEED_NOTE)
    if folder is not None:
        print(f'\nRun folder: {folder}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
