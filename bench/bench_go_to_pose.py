"""
Benchmark go_to_pose on the assignment's task: our defaults against reference gains.

Run from the repository root::

    .venv/bin/python bench/bench_go_to_pose.py [--rate 50]

Task: start [0, 0, -pi], goal [40, 40, pi/2] (assignment point 4). Every gain set runs
through the same ``PolarController`` (same polar coordinates, reverse driving,
curvature-keeping saturation at 1.2 m/s, 2 rad/s and the wheel limit, the same
turn-in-place finish with 0.05 m / 2 deg) on the exact kinematic model and on the
simulator's pymunk physics core. Figures: sim time to goal, its ratio to the
straight-line bound distance / max_linear_speed (target <= 1.2), final distance and
heading error, path length / straight-line distance, and the overshoot: the largest rise
of the distance to the goal above its running minimum (coasting past the goal, or
driving away from it while turning round).

Reference gains, all in Siegwart's convention (omega = k_alpha alpha + k_beta beta):

* PythonRobotics ``move_to_pose``: Kp_rho = 9, Kp_alpha = 15, Kp_beta = -3 (its code
  computes ``w = Kp_alpha * alpha - Kp_beta * beta`` with Kp_beta = 3);
* the seed: k_rho = 0.02, k_alpha = 0.4, k_beta = 0.01 with its error
  e = [-rho, -alpha, theta_B - beta]; theta_B - beta is Siegwart's beta, so the seed's
  k_beta maps to +0.01, which fails k_beta < 0 (run with the gain check off), and its
  sign-corrected variant k_beta = -0.01.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from p3dx_kinematics.control.gain_sweep import evaluate  # noqa: E402
from p3dx_kinematics.control.polar_control import (  # noqa: E402
    DEFAULT_GAINS, DEFAULT_MAX_LINEAR_SPEED_M_S, PolarGains)
from sweep_gains import MODELS, P3dxPhysics  # noqa: E402

DEFAULT_TASK = [('default', (0.0, 0.0, -math.pi), (40.0, 40.0, math.pi / 2.0))]

CANDIDATES = [
    ('ours (default)', DEFAULT_GAINS, {}),
    ('ours, allow_reverse false', DEFAULT_GAINS, {'allow_reverse': False}),
    ('PythonRobotics 9 / 15 / -3', PolarGains(9.0, 15.0, -3.0), {}),
    ('seed 0.02 / 0.4 / +0.01', PolarGains(0.02, 0.4, 0.01), {}),
    ('seed sign-corrected 0.02 / 0.4 / -0.01', PolarGains(0.02, 0.4, -0.01), {}),
]


def main():
    """Print the benchmark table in Markdown."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rate', type=float, default=50.0, help='control rate [Hz]')
    options = parser.parse_args()
    distance = math.hypot(40.0, 40.0)
    print(f'task [0, 0, -pi] -> [40, 40, pi/2]: distance {distance:.3f} m, bound '
          f'{distance / DEFAULT_MAX_LINEAR_SPEED_M_S:.2f} s at '
          f'{DEFAULT_MAX_LINEAR_SPEED_M_S} m/s; control {options.rate:g} Hz')
    models = ['kinematic', 'physics', 'physics vrep']
    if P3dxPhysics is None:
        print('(p3dx_sim.physics.pymunk_model not importable: "physics" is a 0.1 s lag stand-in)')
    print('| gains | model | stable (local / strong) | reached | time to goal [s] | ratio '
          '| final distance [m] | final heading error [deg] | path ratio | overshoot [m] |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    for label, gains, controller_options in CANDIDATES:
        for model in models:
            row = evaluate(gains, options.rate, MODELS[model], DEFAULT_TASK, check_gains=False,
                           timeout_s=1200.0, controller_options=controller_options)[0]
            local = 'no' if gains.local_stability_problems() else 'yes'
            strong = 'yes' if gains.strong_stability_margin() > 0.0 else 'no'
            print(f'| {label} | {model} | {local} / {strong} | {row["reached"]} '
                  f'| {row["time_to_goal_s"]:.2f} | {row["ratio"]:.3f} '
                  f'| {row["final_distance_m"]:.4f} | {row["final_heading_error_deg"]:.2f} '
                  f'| {row["path_ratio"]:.3f} | {row["overshoot_m"]:.4f} |')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
