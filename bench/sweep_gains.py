"""
Sweep the go_to_pose gains on the kinematic model and the physics core; pick the defaults.

The grid, the tasks and the rule live in ``p3dx_kinematics.control.gain_sweep`` (the
report sweeps a run's own gains with it); this script adds the physics model. Run from the
repository root::

    .venv/bin/python bench/sweep_gains.py [--rate 50] [--top 25] [--csv sweep.csv]

Every locally stable (k_rho, k_alpha, k_beta) of the grid drives a set of start/goal
tasks (the assignment's task first) under the default limits (1.2 m/s, 2 rad/s, the
P3-DX wheel limit) with control at ``--rate`` Hz, on two models:

* ``kinematic``: the exact kinematic model (``simulate_kinematic``: the commanded twist
  held along exact arcs), the model of the seed's "exact position";
* ``physics``: the simulator's pymunk core ``p3dx_sim.physics.pymunk_model.P3dxPhysics``
  under the motor model ``custom`` (motors with a torque limit for 1 m/s^2, 9 kg, tyre
  friction; harsher than the default ``vrep``), which coasts past the goal if it is approached
  too fast. If it cannot be imported, a first-order lag of 0.1 s on the kinematic model
  stands in for it.

A gain set qualifies if it reaches every goal (0.05 m, 2 deg, stopped) on both models
without overshoot (the distance to the goal never rises more than 1 mm above its running
minimum). The time ratio of a task is its time to goal on the kinematic model divided by
the straight-line bound distance / max_linear_speed. The choice: among the qualifying
gain sets that are strongly stable and meet the target ratio <= 1.2 on the default task,
those whose mean ratio over the tasks is within 2 % of the best; of these, the smallest
k_alpha, then the smallest k_rho (lower gains tolerate more delay), then the largest
|k_beta| (more of the heading is corrected while driving, less by the final turn).
"""

import argparse
import csv
import math
import os
import sys

# Run as a script from a source checkout: the repository root holds both packages.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from p3dx_kinematics.control.gain_sweep import (  # noqa: E402
    choose, evaluate, grid, summarise, TASKS)
from p3dx_kinematics.control.polar_control import KinematicRun, simulate_kinematic  # noqa: E402
from p3dx_kinematics.kinematics.angles import wrap_angle  # noqa: E402

try:
    from p3dx_sim.physics.motor_models import physical_parameters
    from p3dx_sim.physics.pymunk_model import P3dxPhysics
except ImportError:  # the physics core is optional for this script
    P3dxPhysics = None

LAG_STAND_IN_S = 0.1


def simulate_physics(controller, start_pose, control_rate_hz=50.0, timeout_s=600.0,
                     motor_model='custom'):
    """
    Run ``controller`` in closed loop on the pymunk physics core; return a KinematicRun.

    ``motor_model`` is the simulator's preset; the sweep uses ``custom``, whose torque limit
    (1 m/s^2) makes a fast approach overshoot: gains that stop without overshoot there do so
    under the default ``vrep`` too, whose wheels follow their commands within 0.1 s.

    The controller sees the physics pose and twist every control period; its twist goes to
    the motors as wheel set points through the inverse kinematics, as the simulator node
    does with ``cmd_vel``.
    """
    if P3dxPhysics is None:
        return simulate_kinematic(controller, start_pose, control_rate_hz, timeout_s,
                                  response_time_s=LAG_STAND_IN_S)
    kinematics = controller.limits.kinematics
    physics = P3dxPhysics(kinematics.geometry, initial_pose=start_pose,
                          parameters=physical_parameters(motor_model))
    period = 1.0 / control_rate_hz
    goal = controller.goal
    pose = [float(value) for value in physics.pose]
    times, poses, commands = [0.0], [tuple(pose)], []
    min_rho = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
    overshoot = path_length = 0.0
    reached = False
    for _ in range(int(math.ceil(timeout_s / period))):
        command = controller.update(pose, *physics.body_twist)
        commands.append(command)
        if command.done:
            reached = True
            break
        wheels = kinematics.wheel_speeds_from_twist(command.linear_m_s, command.angular_rad_s)
        physics.set_wheel_targets(wheels.left, wheels.right)
        physics.advance(period)
        previous, pose = pose, [float(value) for value in physics.pose]
        path_length += math.hypot(pose[0] - previous[0], pose[1] - previous[1])
        rho = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
        min_rho = min(min_rho, rho)
        overshoot = max(overshoot, rho - min_rho)
        times.append(physics.time_s)
        poses.append(tuple(pose))
    final_distance = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
    heading_error = wrap_angle(goal[2] - pose[2])
    return KinematicRun(times, poses, commands, reached, times[-1] if reached else math.inf,
                        final_distance, heading_error, path_length, overshoot)


MODELS = {
    'kinematic': simulate_kinematic,
    'physics': simulate_physics,
    'physics vrep': lambda *args: simulate_physics(*args, motor_model='vrep'),
}


def main():
    """Run the sweep, print the best gain sets as a Markdown table and the choice."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rate', type=float, default=50.0, help='control rate [Hz]')
    parser.add_argument('--top', type=int, default=25, help='rows of the table')
    parser.add_argument('--csv', default=None, help='also write every gain set here')
    options = parser.parse_args()
    records = [summarise(gains, evaluate(gains, options.rate),
                         evaluate(gains, options.rate, MODELS['physics']))
               for gains in grid()]
    records.sort(key=lambda r: (not r['qualifies'], r['mean_ratio'], r['worst_ratio']))
    physics = 'pymunk physics core' if P3dxPhysics else f'{LAG_STAND_IN_S} s lag stand-in'
    print(f'{len(records)} locally stable gain sets, {sum(r["qualifies"] for r in records)} '
          f'reach every goal without overshoot on the kinematic model and the {physics}; '
          f'{len(TASKS)} tasks, control at {options.rate:g} Hz')
    print('| k_rho | k_alpha | k_beta | strong | default ratio | physics default ratio '
          '| mean ratio | worst ratio | default path ratio | physics overshoot [m] '
          '| qualifies |')
    print('|---|---|---|---|---|---|---|---|---|---|---|')
    for r in records[:options.top]:
        print(f'| {r["k_rho"]:g} | {r["k_alpha"]:g} | {r["k_beta"]:g} | {r["strong"]} '
              f'| {r["default_ratio"]:.3f} | {r["physics_default_ratio"]:.3f} '
              f'| {r["mean_ratio"]:.3f} | {r["worst_ratio"]:.3f} '
              f'| {r["default_path_ratio"]:.3f} | {r["worst_physics_overshoot_m"]:.4f} '
              f'| {r["qualifies"]} |')
    chosen = choose(records)
    if chosen:
        print(f'chosen: k_rho={chosen["k_rho"]:g}, k_alpha={chosen["k_alpha"]:g}, '
              f'k_beta={chosen["k_beta"]:g} (default ratio {chosen["default_ratio"]:.3f}, '
              f'physics {chosen["physics_default_ratio"]:.3f}, mean ratio '
              f'{chosen["mean_ratio"]:.3f}, worst ratio {chosen["worst_ratio"]:.3f})')
    if options.csv:
        with open(options.csv, 'w', newline='') as stream:
            writer = csv.DictWriter(stream, fieldnames=list(records[0]))
            writer.writeheader()
            writer.writerows(records)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
