"""
Sweeps of the go_to_pose gains on a model of the robot, and the rule that picks a set.

``evaluate(gains, ...)`` drives a list of start/goal tasks with ``PolarController`` on a
model (default: ``simulate_kinematic``, the exact kinematic model with the command held
along exact arcs) and returns the figures of each task: reached, time to goal, its ratio
to the straight-line bound distance / max_linear_speed, the path ratio, the overshoot.

The defaults were chosen by ``bench/sweep_gains.py`` over ``K_RHO`` x ``K_ALPHA`` x
``K_BETA``, ``TASKS`` and two models (this kinematic one and the simulator's physics
core), with the rule of ``choose``: a set qualifies if it reaches every goal on both
models without overshoot (the distance to the goal never rises more than
``NO_OVERSHOOT_M`` above its running minimum); among the qualifying, strongly stable sets
with a ratio <= ``TARGET_RATIO`` on the first task, those with a mean ratio within
``TIE_FRACTION`` of the best; of these the smallest k_alpha, then the smallest k_rho,
then the largest |k_beta|.

``neighbourhood(gains)`` and ``sweep_around(gains, task)`` are the report's sweep of a run
with other gains: each gain scaled by ``NEIGHBOURHOOD_FACTORS``, the locally stable sets
driven on that run's own task, a few seconds on the kinematic model. No rclpy.
"""

from dataclasses import dataclass
import itertools
import math

from p3dx_kinematics.control.polar_control import (DEFAULT_MAX_LINEAR_SPEED_M_S,
                                                   MODE_APPROACH, PolarController,
                                                   PolarGains, simulate_kinematic)

# (name, start [x, y, theta], goal [x, y, theta]); the first is the assignment's task.
TASKS = (
    ('default', (0.0, 0.0, -math.pi), (40.0, 40.0, math.pi / 2.0)),
    ('ahead', (0.0, 0.0, 0.0), (5.0, 0.0, 0.0)),
    ('behind', (0.0, 0.0, 0.0), (-5.0, 0.0, 0.0)),
    ('beside', (0.0, 0.0, 0.0), (0.0, 5.0, 0.0)),
    ('diagonal_turn', (0.0, 0.0, 0.0), (3.0, 3.0, -math.pi / 2.0)),
    ('behind_left', (0.0, 0.0, math.pi / 2.0), (-4.0, 2.0, math.pi)),
    ('far_reversed', (0.0, 0.0, 0.0), (10.0, -10.0, math.pi)),
)

K_RHO = (0.5, 1.0, 2.0, 3.0, 5.0, 9.0)
K_ALPHA = (2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0)
K_BETA = (-0.5, -1.0, -1.5, -2.0, -3.0)

NO_OVERSHOOT_M = 1e-3
TARGET_RATIO = 1.2
TIE_FRACTION = 0.02
CONTROL_RATE_HZ = 50.0

NEIGHBOURHOOD_FACTORS = {'k_rho': (0.5, 0.75, 1.0, 1.5, 2.0),
                         'k_alpha': (0.5, 1.0, 2.0),
                         'k_beta': (0.5, 1.0, 2.0)}
"""How the report's sweep scales each gain of a run (45 sets before the stability check)."""


def evaluate(gains, rate_hz=CONTROL_RATE_HZ, simulate=simulate_kinematic, tasks=TASKS,
             max_linear_speed=DEFAULT_MAX_LINEAR_SPEED_M_S, check_gains=True,
             timeout_s=600.0, controller_options=None):
    """
    Return per-task figures of ``gains`` on the model ``simulate``: one dict per task.

    ``simulate(controller, start, rate_hz, timeout_s)`` returns a KinematicRun;
    ``controller_options`` go to PolarController (limits, tolerances). Keys of a dict:
    task, reached, time_to_goal_s, ratio, final_distance_m, final_heading_error_deg,
    path_ratio, overshoot_m, turn_left_deg (the heading error [deg] left for the turn in
    place when the approach ends; NaN if it never ends) and run (the KinematicRun).
    """
    rows = []
    for name, start, goal in tasks:
        controller = PolarController(goal, gains, check_gains=check_gains,
                                     **(controller_options or {}))
        run = simulate(controller, start, rate_hz, timeout_s)
        distance = math.hypot(goal[0] - start[0], goal[1] - start[1])
        bound = distance / max_linear_speed
        rows.append({
            'task': name, 'reached': run.reached, 'time_to_goal_s': run.time_to_goal_s,
            'ratio': run.time_to_goal_s / bound if bound > 0.0 else math.nan,
            'final_distance_m': run.final_distance_m,
            'final_heading_error_deg': math.degrees(run.final_heading_error_rad),
            'path_ratio': run.path_length_m / distance if distance > 0.0 else math.nan,
            'overshoot_m': run.overshoot_m, 'turn_left_deg': turn_left_deg(run), 'run': run})
    return rows


def turn_left_deg(run):
    """Return the heading error [deg] when ``run``'s approach ended (NaN: it did not)."""
    for command in run.commands:
        if command.mode != MODE_APPROACH:
            return math.degrees(command.heading_error_rad)
    return math.nan


def summarise(gains, rows, physics_rows):
    """Return the ranking record of one gain set (ratios from ``rows``, the kinematic model)."""
    ok = all(row['reached'] and row['overshoot_m'] <= NO_OVERSHOOT_M
             for row in rows + physics_rows)
    ratios = [row['ratio'] for row in rows]
    return {
        'k_rho': gains.k_rho, 'k_alpha': gains.k_alpha, 'k_beta': gains.k_beta,
        'qualifies': ok, 'strong': gains.strong_stability_margin() > 0.0,
        'default_ratio': rows[0]['ratio'], 'physics_default_ratio': physics_rows[0]['ratio'],
        'worst_ratio': max(ratios), 'mean_ratio': sum(ratios) / len(ratios),
        'default_path_ratio': rows[0]['path_ratio'],
        'worst_physics_overshoot_m': max(row['overshoot_m'] for row in physics_rows),
        'worst_physics_distance_m': max(row['final_distance_m'] for row in physics_rows)}


def choose(records, target_ratio=TARGET_RATIO, tie_fraction=TIE_FRACTION):
    """Return the record chosen by the rule of the module docstring, or None."""
    candidates = [r for r in records
                  if r['qualifies'] and r['strong'] and r['default_ratio'] <= target_ratio]
    if not candidates:
        return None
    best = min(r['mean_ratio'] for r in candidates)
    near = [r for r in candidates if r['mean_ratio'] <= best * (1.0 + tie_fraction)]
    return min(near, key=lambda r: (r['k_alpha'], r['k_rho'], r['k_beta']))


def grid():
    """Return the gain sets of the full sweep's grid that are locally stable."""
    sets = (PolarGains(*values) for values in itertools.product(K_RHO, K_ALPHA, K_BETA))
    return [gains for gains in sets if not gains.local_stability_problems()]


def neighbourhood(gains, factors=None):
    """
    Return the locally stable gain sets around ``gains``: each gain times its factors.

    ``gains`` itself comes first; the others in the order of the factors (k_rho slowest).
    """
    factors = factors or NEIGHBOURHOOD_FACTORS
    sets = [gains]
    for f_rho, f_alpha, f_beta in itertools.product(factors['k_rho'], factors['k_alpha'],
                                                    factors['k_beta']):
        candidate = PolarGains(gains.k_rho * f_rho, gains.k_alpha * f_alpha,
                               gains.k_beta * f_beta)
        if candidate != gains and not candidate.local_stability_problems():
            sets.append(candidate)
    return sets


@dataclass(frozen=True)
class SweepRow:
    """One gain set of a sweep on one task: its figures (see ``evaluate``) and its run."""

    gains: PolarGains
    strong: bool
    reached: bool
    time_to_goal_s: float
    ratio: float
    path_ratio: float
    overshoot_m: float
    turn_left_deg: float
    run: object = None

    @property
    def clean(self):
        """Return whether the set reached the goal without overshoot (the rule's test)."""
        return self.reached and self.overshoot_m <= NO_OVERSHOOT_M


def sweep_around(gains, start, goal, controller_options=None, rate_hz=CONTROL_RATE_HZ,
                 max_linear_speed=DEFAULT_MAX_LINEAR_SPEED_M_S, timeout_s=600.0,
                 factors=None):
    """
    Return a SweepRow per set of ``neighbourhood(gains)`` driven from ``start`` to ``goal``.

    On the kinematic model, with ``controller_options`` (the run's limits and tolerances)
    and the control rate of the run; the first row is ``gains`` itself.
    """
    rows = []
    for candidate in neighbourhood(gains, factors):
        figures, = evaluate(candidate, rate_hz, tasks=(('run', start, goal),),
                            max_linear_speed=max_linear_speed, check_gains=False,
                            timeout_s=timeout_s, controller_options=controller_options)
        rows.append(SweepRow(candidate, candidate.strong_stability_margin() > 0.0,
                             figures['reached'], figures['time_to_goal_s'], figures['ratio'],
                             figures['path_ratio'], figures['overshoot_m'],
                             figures['turn_left_deg'], figures['run']))
    return rows
