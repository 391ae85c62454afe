"""
The numbers the docs quote that code recomputes: the registry, and how each is checked.

Each ``Quote`` names a page, a regular expression whose group ``n`` finds the quoted number
in its sentence or table row (it must match exactly once on the page, or once in the table
after ``after``), and the function that recomputes the figure in the unit the page prints
it in. A quote holds when the figure rounds to the printed digits: 0.055 stands for
0.0545 to 0.0555. ``test/test_doc_numbers.py`` checks them; ``python docs/doc_numbers.py
[--ros] [--sweep]`` prints each beside its recomputed value, to update a page.

Costs (``tier``):

- ``core``: the physics core, the kinematic model, the controller, the formulas; no ROS,
  seconds in all. ``make test`` checks them.
- ``ros``: a ``p3dx_demo`` run through ROS at real_time_factor 0 (lockstep, so the same
  samples on every machine); ``make test`` checks them too (tests marked e2e).
- ``sweep``: the whole gain sweep of ``bench/sweep_gains.py`` (6 to 8 minutes): only
  ``python docs/doc_numbers.py --sweep`` checks them.

Not here, on purpose: timing figures (real-time factors, wall times, the mutation run's
minutes and kill rates), which depend on the machine and its load; the pages give them
with the machine state they were measured in. Constants that are the code's own defaults
(0.05 m, 2°, 1.2 m/s, the gains) are the code's parameter descriptions, checked by the
tests of the parameters.
"""

import contextlib
from dataclasses import dataclass
import functools
import io
import json
import math
from pathlib import Path
import re
import sys
import tempfile
from typing import Callable

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / 'bench')]

NUMBER = r'[-−+]?\d+(?:\.\d+)?'


@dataclass(frozen=True)
class Quote:
    """A number on ``page`` (relative to the repository), found by ``pattern``."""

    page: str
    pattern: str
    figure: Callable[[], float]
    after: str = ''
    tier: str = 'core'

    def region(self, text):
        """Return the text the pattern searches: the page, or the table after ``after``."""
        if not self.after:
            return text
        start = text.index(self.after) + len(self.after)
        table = text.index('\n|', start)
        end = text.find('\n\n', table)
        return text[start:end if end >= 0 else len(text)]

    def quoted(self):
        """Return the number as the page prints it (a string); assert it is there once."""
        text = (ROOT / self.page).read_text()
        matches = list(re.finditer(self.pattern, self.region(text), flags=re.M))
        assert len(matches) == 1, (f'{self.page}: {len(matches)} matches of {self.pattern!r}'
                                   + (f' after {self.after!r}' if self.after else ''))
        return matches[0].group('n')


def printed_value(text):
    """Return (value, decimals) of a number as a page prints it (a Unicode minus too)."""
    text = text.replace('−', '-')
    decimals = len(text.split('.')[1]) if '.' in text else 0
    return float(text), decimals


def holds(printed, value):
    """Return whether ``value`` rounds to ``printed`` at the digits ``printed`` has."""
    shown, decimals = printed_value(printed)
    return abs(value - shown) <= 0.5 * 10.0 ** -decimals * (1 + 1e-9) + 1e-12


def cell(label, column, index=0):
    """
    Return the pattern of the ``index``-th number in cell ``column`` of the row ``label``.

    Column 1 is the cell right of the label; a cell may hold several numbers ("3.1 m/s²,
    17.6 rad/s²").
    """
    skip = r'(?:[^|\n]*\|){%d}' % (column - 1)
    before = r'(?:[^|\n]*?' + NUMBER + r'){%d}' % index
    return (r'^\| ' + re.escape(label) + r' \|' + skip + before + r'[^|\n\d−+-]*?(?P<n>'
            + NUMBER + r')')


def sentence(words_before, words_after=''):
    """
    Return the pattern of a number between two runs of words (either may be empty).

    Any white space of the words matches any white space of the page: a sentence may be
    wrapped anywhere.
    """
    return _words(words_before) + r'(?P<n>' + NUMBER + r')' + _words(words_after)


def _words(words):
    pattern = r'\s+'.join(re.escape(word) for word in words.split())
    if words[:1].isspace():
        pattern = r'\s+' + pattern
    if words[-1:].isspace():
        pattern += r'\s+'
    return pattern


# ---- the physics core ---------------------------------------------------------------------

def _geometry():
    from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
    return DifferentialDriveGeometry()


def _physics(motor_model, **overrides):
    from p3dx_sim.physics.motor_models import physical_parameters
    from p3dx_sim.physics.pymunk_model import P3dxPhysics
    return P3dxPhysics(_geometry(), parameters=physical_parameters(motor_model, **overrides))


@functools.lru_cache(maxsize=None)
def step_response(motor_model, step):
    """Return bench_motors' figures of a step from rest (its STEPS names)."""
    import bench_motors
    left, right = bench_motors.STEPS[step]
    figures = dict(bench_motors.step_response(motor_model, left, right))
    figures['lag'] = float(figures['lag'].split()[0])
    return figures


@functools.lru_cache(maxsize=None)
def table_1(motor_model, **overrides):
    """Return (final, max) position error [m] of Table 1 open loop on the core."""
    import bench_motors
    from p3dx_sim.physics.motor_models import physical_parameters
    original = bench_motors.physical_parameters
    bench_motors.physical_parameters = lambda model: physical_parameters(model, **overrides)
    try:
        final, worst, _rate = bench_motors.table_1_errors(motor_model)
    finally:
        bench_motors.physical_parameters = original
    return final, worst


def table_1_max_error_vrep(mu):
    """Return Table 1's max position error [m] under vrep with friction coefficient ``mu``."""
    return table_1('vrep', friction_coefficient=mu)[1]


@functools.lru_cache(maxsize=None)
def mu_for_table_1_max_error(target_m=0.05):
    """Return the smallest mu [-] (to 1e-4) for which Table 1's max error is <= target_m."""
    low, high = 1.0, 2.0  # above, below the target (the error falls with mu here)
    while high - low > 1e-4:
        middle = 0.5 * (low + high)
        if table_1_max_error_vrep(middle) > target_m:
            low = middle
        else:
            high = middle
    return high


def tyre_grip_n():
    """Return the largest force [N] a tyre passes under the default figures: mu N."""
    from p3dx_sim.physics.motor_models import physical_parameters
    parameters = physical_parameters('vrep')
    return parameters.friction_coefficient * parameters.tyre_normal_load_n


@functools.lru_cache(maxsize=None)
def braking_distance_m(motor_model, speed_m_s=0.9):
    """Return how far [m] the robot runs from a zero command at ``speed_m_s`` to rest."""
    physics = _physics(motor_model)
    wheel = speed_m_s / _geometry().wheel_radius_m
    physics.set_wheel_targets(wheel, wheel)
    physics.advance(8.0)
    start_x = physics.pose[0]
    physics.set_wheel_targets(0.0, 0.0)
    while abs(physics.body_twist[0]) >= 1e-3:
        physics.step()
    return physics.pose[0] - start_x


@functools.lru_cache(maxsize=None)
def teleop_run_on_m(motor_model, repeat_timeout_s):
    """Return bench_teleop_release's run-on [m] from the last press of a held key."""
    import bench_teleop_release
    return float(bench_teleop_release.run_on(motor_model, 0.6, repeat_timeout_s)[0])


def teleop_estimate_m(motor_model, repeat_timeout_s=0.2, speed_m_s=0.9):
    """Return teleop's own estimate of the run-on [m] (its release note's formula)."""
    return speed_m_s * repeat_timeout_s + speed_m_s ** 2 / (2 * braking_m_s2(motor_model))


def braking_m_s2(motor_model):
    """Return teleop's braking figure [m/s²] for the simulator's config of ``motor_model``."""
    return _teleop_braking(_simulator_config(motor_model))


def _simulator_config(motor_model):
    from p3dx_sim.physics.motor_models import physical_parameters
    return {'motor_model': motor_model, 'physical_parameters': {
        name: (None if math.isinf(value) else value)
        for name, value in vars(physical_parameters(motor_model)).items()}}


def _teleop_braking(config):
    from p3dx_kinematics.teleop.commands import braking_deceleration_m_s2
    return braking_deceleration_m_s2(config)


@functools.lru_cache(maxsize=None)
def steady_custom(left_rad_s, right_rad_s, duration_s=6.0):
    """Return the body velocity [x_dot_R, y_dot_R, theta_dot] after ``duration_s``."""
    physics = _physics('custom')
    physics.set_wheel_targets(left_rad_s, right_rad_s)
    start = physics.pose
    physics.advance(duration_s)
    return tuple(physics.body_velocity) + (math.hypot(*(physics.pose[:2] - start[:2])),)


@functools.lru_cache(maxsize=None)
def body_settling_s(motor_model, left_rad_s, right_rad_s):
    """Return (wheels, body) times [s] to come within 2 % of the commanded speeds."""
    geometry = _geometry()
    physics = _physics(motor_model)
    physics.set_wheel_targets(left_rad_s, right_rad_s)
    v = geometry.wheel_radius_m * (left_rad_s + right_rad_s) / 2.0
    omega = geometry.wheel_radius_m * (right_rad_s - left_rad_s) / (2 * geometry.half_separation_m)
    wheels = body = None
    while body is None:
        physics.step()
        left, right = physics.wheel_speeds
        top = max(abs(left_rad_s), abs(right_rad_s))
        if wheels is None and abs(left - left_rad_s) <= 0.02 * top \
                and abs(right - right_rad_s) <= 0.02 * top:
            wheels = physics.time_s
        forward, yaw_rate = physics.body_twist
        if abs(forward - v) <= 0.02 * abs(v) and abs(yaw_rate - omega) <= 0.02 * abs(omega):
            body = physics.time_s
    return wheels, body


# ---- go_to_pose: the controller on the kinematic model and the physics core --------------

GAINS_GRID = ((0.5, 1.0, 2.0, 3.0, 5.0, 9.0), (2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0),
              (-0.5, -1.0, -1.5, -2.0, -3.0))


def locally_stable_gain_sets():
    """Return how many gain sets of the sweep's grid are locally stable."""
    import itertools
    from p3dx_kinematics.control.polar_control import PolarGains
    return sum(not PolarGains(*gains).local_stability_problems()
               for gains in itertools.product(*GAINS_GRID))


@functools.lru_cache(maxsize=None)
def sweep_record(k_rho, k_alpha, k_beta):
    """Return the sweep's record of one gain set (bench/sweep_gains.py's summarise)."""
    import sweep_gains
    from p3dx_kinematics.control.polar_control import PolarGains
    gains = PolarGains(k_rho, k_alpha, k_beta)
    return sweep_gains.summarise(gains, sweep_gains.evaluate(gains, 50.0),
                                 sweep_gains.evaluate(gains, 50.0,
                                                      sweep_gains.MODELS['physics']))


@functools.lru_cache(maxsize=None)
def whole_sweep():
    """Return every locally stable gain set's record (minutes: the ``sweep`` tier)."""
    import itertools
    from p3dx_kinematics.control.polar_control import PolarGains
    return tuple(sweep_record(*gains) for gains in itertools.product(*GAINS_GRID)
                 if not PolarGains(*gains).local_stability_problems())


def overshoot_range_cm(select):
    """Return (smallest, largest) worst physics overshoot [cm] of the records ``select``."""
    overshoots = [100 * r['worst_physics_overshoot_m'] for r in whole_sweep() if select(r)]
    return min(overshoots), max(overshoots)


BENCH_CANDIDATES = {
    'ours (default) 2 / 20 / -3': ((2.0, 20.0, -3.0), {}),
    'ours, allow_reverse false': ((2.0, 20.0, -3.0), {'allow_reverse': False}),
    'PythonRobotics 9 / 15 / -3': ((9.0, 15.0, -3.0), {}),
    'seed 0.02 / 0.4 / +0.01': ((0.02, 0.4, 0.01), {}),
    'seed sign-corrected 0.02 / 0.4 / -0.01': ((0.02, 0.4, -0.01), {}),
}
BENCH_MODELS = {'kinematic': 'kinematic', 'physics `custom`': 'physics',
                'physics `vrep`': 'physics vrep'}


@functools.lru_cache(maxsize=None)
def bench_row(label, model):
    """Return bench/bench_go_to_pose.py's figures of one row (the default task)."""
    import bench_go_to_pose
    import sweep_gains
    from p3dx_kinematics.control.polar_control import PolarGains
    gains, options = BENCH_CANDIDATES[label]
    return sweep_gains.evaluate(PolarGains(*gains), 50.0,
                                sweep_gains.MODELS[BENCH_MODELS[model]],
                                bench_go_to_pose.DEFAULT_TASK, check_gains=False,
                                timeout_s=1200.0, controller_options=options)[0]


def seed_eigenvalues():
    """Return the roots of s^2 + (k_alpha - k_rho) s - k_rho k_beta for the seed's gains."""
    k_rho, k_alpha, k_beta = 0.02, 0.4, 0.01
    b, c = k_alpha - k_rho, -k_rho * k_beta
    root = math.sqrt(b * b - 4 * c)
    return (-b - root) / 2, (-b + root) / 2


# ---- p3dx_demo runs through ROS (the ``ros`` tier) ------------------------------------------

@functools.lru_cache(maxsize=None)
def demo_metrics(*arguments):
    """Run ``p3dx_demo go_to_pose ARGUMENTS`` at real_time_factor 0; return its metrics."""
    import subprocess
    demo = Path(sys.executable).with_name('p3dx_demo')
    with tempfile.TemporaryDirectory() as results:
        subprocess.run([str(demo), 'go_to_pose', 'real_time_factor:=0', 'show:=false',
                        f'results_dir:={results}', *arguments], check=True,
                       capture_output=True, timeout=600)
        folder = Path(results) / 'go_to_pose' / 'latest'
        return json.loads((folder / 'go_to_pose_metrics.json').read_text())


def point_1(method):
    """Return pose_calculator's final pose of point 1 by ``method`` (x_m, y_m, theta_rad)."""
    from p3dx_kinematics.apps import pose_calculator
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        pose_calculator.main(['--method', 'both', '--json'])
    return json.loads(out.getvalue())[method]['final_pose']


# ---- the registry -------------------------------------------------------------------------

def _motor_tables():
    """Return the quotes of simulator.md's three step-response tables."""
    rows = [('straight 0.5 m/s', 'straight 0.5 m/s (5.13 rad/s both)'),
            ('right 7 / left 0', 'right 7 / left 0 rad/s (Table 1, line 1)'),
            ('spin +-5 rad/s', 'spin ±5 rad/s'), ('top speed', 'top speed 12.3 rad/s')]
    # (column, index in the cell, figure) per row; '—' cells have no number.
    cells = {
        'straight 0.5 m/s': [(1, 0, 'settle_v_s'), (3, 0, 'steady_v_ratio'),
                             (4, 0, 'acceleration_m_s2'), (5, 0, 'lag')],
        'right 7 / left 0': [(1, 0, 'settle_v_s'), (2, 0, 'settle_omega_s'),
                             (3, 0, 'steady_v_ratio'), (3, 1, 'steady_omega_ratio'),
                             (4, 0, 'acceleration_m_s2'),
                             (4, 1, 'angular_acceleration_rad_s2'), (5, 0, 'lag')],
        'spin +-5 rad/s': [(2, 0, 'settle_omega_s'), (3, 0, 'steady_omega_ratio'),
                           (4, 0, 'angular_acceleration_rad_s2'), (5, 0, 'lag')],
        'top speed': [(1, 0, 'settle_v_s'), (3, 0, 'steady_v_ratio'),
                      (4, 0, 'acceleration_m_s2'), (5, 0, 'lag')],
    }
    quotes = []
    for model in ('vrep', 'p3dx', 'custom'):
        for step, vrep_label in rows:
            label = vrep_label if model == 'vrep' else vrep_label.split(' (')[0]
            for column, index, name in cells[step]:
                quotes.append(Quote(
                    'docs/simulator.md', cell(label, column, index),
                    lambda model=model, step=step, name=name: step_response(model, step)[name],
                    after=f'\n`{model}`:\n'))
    return quotes


def _bench_table():
    """Return the quotes of go_to_pose.md's benchmark table (every number of 15 rows)."""
    columns = [(4, 'time_to_goal_s'), (5, 'ratio'), (6, 'final_distance_m'),
               (7, 'final_heading_error_deg'), (8, 'path_ratio'), (9, 'overshoot_m')]
    quotes = []
    for label in BENCH_CANDIDATES:
        for model in BENCH_MODELS:
            for column, name in columns:
                quotes.append(Quote(
                    'docs/go_to_pose.md',
                    r'^\| ' + re.escape(label) + r' \| ' + re.escape(model) + r' \|'
                    + r'(?:[^|\n]*\|){%d} (?P<n>%s)' % (column - 2, NUMBER),
                    lambda label=label, model=model, name=name: bench_row(label, model)[name],
                    after='## Benchmark'))
    return quotes


TOP_TABLE = [(2, 20, -2), (2, 20, -3), (2, 20, -1.5), (1, 10, -1), (1, 15, -1.5),
             (1, 10, -1.5), (1, 15, -2), (1, 15, -1), (1, 20, -1.5), (1, 20, -2),
             (1, 8, -1.5), (1, 10, -2)]


def _top_table():
    """Return the quotes of the sweep's top rows in go_to_pose.md (recomputed per set)."""
    columns = [(5, 'default_ratio'), (6, 'physics_default_ratio'), (7, 'mean_ratio'),
               (8, 'worst_ratio'), (9, 'default_path_ratio'),
               (10, 'worst_physics_overshoot_m')]
    quotes = []
    for gains in TOP_TABLE:
        row = r'^\| \**%s\** \| \**%s\** \| \**%s\** \|' % tuple(
            re.escape(f'{value:g}') for value in gains)
        for column, name in columns:
            quotes.append(Quote(
                'docs/go_to_pose.md',
                row + r'(?:[^|\n]*\|){%d} \**(?P<n>%s)' % (column - 4, NUMBER),
                lambda gains=gains, name=name: sweep_record(*map(float, gains))[name],
                after='`sweep_gains.py --top 12`'))
    return quotes


SIM = 'docs/simulator.md'
REPLAY = ('--ros-args', '-p', 'ideal_model:=replay')
GOAL = 'docs/go_to_pose.md'
PROFILE_PAGE = 'docs/profile_follower.md'
TELEOP = 'docs/teleop.md'
README = 'README.md'
RELIABILITY = 'docs/reliability.md'


def final_record_constant(name):
    """Return the constant ``name`` [s] of ros/final_record.py."""
    from p3dx_kinematics.ros import final_record

    return getattr(final_record, name)


QUOTES = [
    # README: the teleop release and point 1.
    Quote(README, sentence('from 0.9 m/s it runs on about ', ' m after the key'),
          lambda: teleop_run_on_m('vrep', 0.2)),
    Quote(README, sentence('m after the key is released, ', ' m of it braking'),
          lambda: braking_distance_m('vrep')),
    Quote(README, r'^\| exact \(closed-form arcs\) \| \*\*(?P<n>[\d.]+)\*\*',
          lambda: point_1('exact')['x_m']),
    Quote(README, r'^\| exact \(closed-form arcs\) \| \*\*[\d.]+\*\* \| \*\*(?P<n>[−\d.]+)',
          lambda: point_1('exact')['y_m']),
    Quote(README, r'^\| one Euler step per motion \| (?P<n>[\d.]+)',
          lambda: point_1('euler')['x_m']),
    Quote(README, r'^\| one Euler step per motion \| [\d.]+ \| (?P<n>[\d.]+)',
          lambda: point_1('euler')['y_m']),
    # teleop.md: the run-on table.
    *[Quote(TELEOP, cell(label, column), figure) for label, model in (
        ('`vrep` (default)', 'vrep'), ('`p3dx` (0.3 m/s² ramp)', 'p3dx'),
        ('`custom` (1 m/s² motors)', 'custom'))
      for column, figure in (
          (1, lambda model=model: teleop_run_on_m(model, 0.6)),
          (2, lambda model=model: teleop_run_on_m(model, 0.2)),
          (3, lambda model=model: teleop_estimate_m(model)))],
    Quote(TELEOP, sentence('0.9 m/s at 0.3 m/s² takes ', ' m'), lambda: 0.9 ** 2 / (2 * 0.3)),
    Quote(TELEOP, sentence('motor_model vrep: brakes at ', ' m/s^2'),
          lambda: braking_m_s2('vrep')),
    Quote(TELEOP, sentence('at 0.90 m/s a held key runs on ~', ' m'),
          lambda: teleop_estimate_m('vrep')),
    # simulator.md: figures of the physics model.
    Quote(SIM, sentence('| friction coefficient μ | 0.8 → ', ' N per tyre'), tyre_grip_n),
    Quote(SIM, sentence('(μ·g·0.8 = ', ' m/s²)'), lambda: braking_m_s2('vrep')),
    Quote(SIM, sentence('20 m/s², ', '× what the tyres pass'),
          lambda: 20 / braking_m_s2('vrep')),
    Quote(SIM, sentence('tyres pass at most μ·N = ', ' N each'), tyre_grip_n),
    Quote(SIM, sentence('from rest) takes\n  ', ' s to reach its yaw rate'),
          lambda: step_response('vrep', 'right 7 / left 0')['settle_omega_s']),
    Quote(SIM, sentence('its yaw rate and lags ', '° in heading'),
          lambda: step_response('vrep', 'right 7 / left 0')['lag']),
    Quote(SIM, sentence('the robot ends ', ' m from the exact pose'),
          lambda: table_1('p3dx')[0]),
    *_motor_tables(),
    *[Quote(SIM, cell(f'`{model}`', column), lambda model=model, index=index:
            table_1(model)[index], after='| preset | final position error')
      for model in ('vrep', 'p3dx', 'custom') for column, index in ((1, 0), (2, 1))],
    Quote(SIM, sentence('max position error of Table 1 under `vrep` to 0.05 m needs μ ≥ '),
          mu_for_table_1_max_error),
    *[Quote(SIM, sentence(f'μ {mu} → ' if mu == '1.0' else f'{mu} → ', ' m'),
            lambda mu=float(mu): table_1_max_error_vrep(mu))
      for mu in ('1.0', '1.4', '1.5', '2.0')],
    Quote(SIM, cell('straight, 5 rad/s both wheels, steady', 1), lambda: steady_custom(5, 5)[0]),
    Quote(SIM, cell('circle, left 4 / right 8 rad/s, steady', 1), lambda: steady_custom(4, 8)[0]),
    Quote(SIM, cell('circle, left 4 / right 8 rad/s, steady', 1, 1),
          lambda: steady_custom(4, 8)[2]),
    Quote(SIM, sentence('side slip ', ' mm/s'), lambda: -1000 * steady_custom(4, 8)[1]),
    Quote(SIM, cell('turn in place, ∓5 rad/s, 6 s', 1), lambda: -steady_custom(5, -5)[2]),
    Quote(SIM, cell('acceleration, 12.3 rad/s step', 1),
          lambda: step_response('custom', 'top speed')['acceleration_m_s2']),
    # go_to_pose.md: the wheels' lag, the sweep, the benchmark.
    Quote(GOAL, sentence('its wheels spin up in one ', ' ms step'),
          lambda: 1000 * body_settling_s('vrep', 0.0, 7.0)[0]),
    Quote(GOAL, sentence('so the body takes about ', ' s to reach a commanded speed'),
          lambda: body_settling_s('vrep', 0.0, 7.0)[1]),
    Quote(GOAL, sentence('`k_beta` ∈ {-0.5, -1, -1.5, -2, -3}; ', ' of the 210 sets'),
          locally_stable_gain_sets),
    Quote(GOAL, sentence('(strong-stability margin\n20 - 5 - ', ' = 13.7)'),
          lambda: 2 / math.pi * 2),
    Quote(GOAL, sentence('20 - 5 - 1.27 = ', ')'), lambda: 20 - 5 - 4 / math.pi),
    Quote(GOAL, sentence('eigenvalues ≈ ', ' and'), lambda: seed_eigenvalues()[0]),
    Quote(GOAL, sentence('and\n+', ' 1/s'), lambda: seed_eigenvalues()[1]),
    Quote(GOAL, sentence('Default task `[0, 0, -pi] -> [40, 40, pi/2]`: ', ' m'),
          lambda: math.hypot(40, 40)),
    Quote(GOAL, sentence('straight-line bound ', ' s at'), lambda: math.hypot(40, 40) / 1.2),
    *_top_table(),
    *_bench_table(),
    Quote(GOAL, sentence('The default gains meet the target (', ' on the kinematic model'),
          lambda: bench_row('ours (default) 2 / 20 / -3', 'kinematic')['ratio']),
    Quote(GOAL, sentence('on the kinematic model, ', ' on the physics core'),
          lambda: bench_row('ours (default) 2 / 20 / -3', 'physics `custom`')['ratio']),
    Quote(GOAL, sentence('under `custom`, ', ' under the simulator'),
          lambda: bench_row('ours (default) 2 / 20 / -3', 'physics `vrep`')['ratio']),
    Quote(GOAL, sentence('and, under `custom`, arrive at ', ' m/s'), lambda: 9 * 0.05),
    Quote(GOAL, sentence('m/s and coast ', ' cm past the goal'),
          lambda: 100 * bench_row('PythonRobotics 9 / 15 / -3', 'physics `custom`')[
              'overshoot_m']),
    Quote(GOAL, sentence("PythonRobotics' gains are ", '–'), lambda: min(
        100 * (bench_row('PythonRobotics 9 / 15 / -3', model)['time_to_goal_s']
               / bench_row('ours (default) 2 / 20 / -3', model)['time_to_goal_s'] - 1)
        for model in BENCH_MODELS)),
    Quote(GOAL, sentence('gains are 4–', ' % slower'), lambda: max(
        100 * (bench_row('PythonRobotics 9 / 15 / -3', model)['time_to_goal_s']
               / bench_row('ours (default) 2 / 20 / -3', model)['time_to_goal_s'] - 1)
        for model in BENCH_MODELS)),
    Quote(GOAL, sentence('moving up to\n', ' m away from the goal'), lambda: max(
        bench_row('ours, allow_reverse false', model)['overshoot_m'] for model in BENCH_MODELS)),
    # The sweep as a whole (minutes).
    Quote(GOAL, sentence('Only ', ' sets qualify'),
          lambda: sum(r['qualifies'] for r in whole_sweep()), tier='sweep'),
    Quote(GOAL, sentence('past the goal in some task, up to ', ' cm'),
          lambda: overshoot_range_cm(lambda r: r['k_rho'] >= 3)[1], tier='sweep'),
    Quote(GOAL, sentence('coasts at least ', ' cm past'),
          lambda: overshoot_range_cm(lambda r: r['k_rho'] >= 3)[0], tier='sweep'),
    Quote(GOAL, sentence('the other 27 overshoot by ', ' mm'), lambda: 10 * overshoot_range_cm(
        lambda r: r['k_rho'] == 2 and not r['qualifies'])[0], tier='sweep'),
    Quote(GOAL, sentence('mm to ', ' cm'), lambda: overshoot_range_cm(
        lambda r: r['k_rho'] == 2 and not r['qualifies'])[1], tier='sweep'),
    # Through ROS: the default task with p3dx_demo.
    Quote(GOAL, sentence('the robot ends ', ' m from the goal and'),
          lambda: demo_metrics()['final_distance_to_goal_m'], tier='ros'),
    Quote(GOAL, sentence('m from the goal and ', ' m from the twin'),
          lambda: demo_metrics()['final_position_error_m'], tier='ros'),
    Quote(GOAL, sentence('strays at most ', ' m from it'),
          lambda: demo_metrics()['max_position_error_m'], tier='ros'),
    Quote(GOAL, sentence('grows into ', ' m under `vrep`'),
          lambda: demo_metrics(*REPLAY)['final_position_error_m'], tier='ros'),
    Quote(GOAL, sentence('m under `vrep` and ', ' m\nunder `custom`'),
          lambda: demo_metrics('motor_model:=custom', *REPLAY)['final_position_error_m'],
          tier='ros'),
    Quote(GOAL, sentence('the simulator node: ', ' s,'),
          lambda: demo_metrics()['time_to_goal_s'], tier='ros'),
    Quote(GOAL, sentence('the simulator node: 53.00 s, ', ' m'),
          lambda: demo_metrics()['final_distance_to_goal_m'], tier='ros'),
    Quote(GOAL, sentence('the simulator node: 53.00 s, 0.046 m, ', '° (θ_g − θ'),
          lambda: -demo_metrics()['final_heading_error_to_goal_deg'], tier='ros'),
    Quote(GOAL, sentence('`final_heading_error_to_goal_deg`, θ − θ_g, is ', '°'),
          lambda: demo_metrics()['final_heading_error_to_goal_deg'], tier='ros'),
    # reliability.md: how long a scenario node waits for path_plotter's acknowledgement.
    Quote(RELIABILITY, sentence('at most ', ' s, with one warning line, when no recorder'),
          lambda: final_record_constant('ACK_WAIT_S')),
    Quote(RELIABILITY, sentence('looks for one until ', ' s after its own start'),
          lambda: final_record_constant('DISCOVERY_WAIT_S')),
]


@functools.lru_cache(maxsize=None)
def sample_period_row(profile, rate_hz):
    """
    Return docs/profile_follower.md's row of ``profile`` ('Table 1', 'off-grid') at ``rate_hz``.

    ``(final error [m], max error [m], final heading error [rad], max switch delay [s],
    samples)``, from ``bench_profile_error.ros_errors`` (simulator and profile_follower in
    one process, lockstep: the same on every machine).
    """
    from bench_profile_error import OFF_GRID_PROFILE, PROFILES, ros_errors

    if profile == 'Table 1':
        return ros_errors(PROFILES[0], rate_hz)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / 'off_grid_profile.txt'
        path.write_text(OFF_GRID_PROFILE)
        return ros_errors(str(path), rate_hz)


SAMPLE_PERIOD_ROWS = [('Table 1', '1 Hz (1 s)', 1.0), ('Table 1', '10 Hz (0.1 s)', 10.0),
                      ('Table 1', '50 Hz (0.02 s)', 50.0), ('off-grid', '1 Hz', 1.0),
                      ('off-grid', '10 Hz', 10.0), ('off-grid', '50 Hz', 50.0)]
QUOTES += [
    Quote(PROFILE_PAGE, cell(f'{profile} | {rate}', column),
          lambda profile=profile, rate_hz=rate_hz, column=column:
          sample_period_row(profile, rate_hz)[column - 1], tier='ros')
    for profile, rate, rate_hz in SAMPLE_PERIOD_ROWS for column in range(1, 6)]
"""The sample-period table of docs/profile_follower.md (section 3), every cell."""


def main(argv):
    """Print every quote of the tiers asked for beside its recomputed value."""
    tiers = {'core'} | {flag[2:] for flag in argv[1:] if flag in ('--ros', '--sweep')}
    wrong = 0
    for quote in QUOTES:
        if quote.tier not in tiers:
            continue
        value = quote.figure()
        try:
            printed = quote.quoted()
        except AssertionError as error:
            printed, ok = f'not found ({error})', False
        else:
            ok = holds(printed, value)
        wrong += not ok
        print(f'{"ok " if ok else "OFF"} {quote.page}: {printed} (recomputed {value:.6g})  '
              f'{quote.pattern[:60]!r}')
    print(f'{wrong} quote(s) off')
    return 1 if wrong else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
