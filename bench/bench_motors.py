"""
Measure the step responses of every motor model on the physics core (no ROS).

Run from the repository root: ``.venv/bin/python bench/bench_motors.py [--ros]``.

For each preset of ``p3dx_sim.physics.motor_models`` (20 ms physics step):

1. Four steps from rest: straight at 0.5 m/s, right 7 / left 0 rad/s (line 1 of Table 1),
   a spin at +-5 rad/s and top speed. For each: the time until the forward speed v and the
   yaw rate omega stay within 2 % of the kinematic values, the steady values against the
   kinematics, and the lag the step leaves: position lag along the path [m] for the
   straight runs, heading lag [deg] for the turning ones (kinematic minus simulated, 6 s
   after the step).
2. The accelerations the robot reaches (slope of v and omega between 20 % and 80 % of the
   step), for comparing with the ``p3dx`` ramps.
3. Table 1 open loop at the nominal switch times plus a 1 s settle: final and max position
   error against the closed-form exact model.
4. The real-time factor of the core on Table 1.
5. With ``--ros``: Table 1 through ``p3dx_demo`` (real_time_factor 0): final position
   error from the metrics JSON.
"""

import json
import math
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
from p3dx_kinematics.control.profiles import load_profile  # noqa: E402
from p3dx_kinematics.kinematics.angles import wrap_angle  # noqa: E402
from p3dx_kinematics.kinematics.command_history import CommandHistory  # noqa: E402
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry  # noqa: E402
from p3dx_kinematics.kinematics.wheel_model import (  # noqa: E402
    DifferentialDriveKinematics, WheelSpeeds)
from p3dx_kinematics.package_paths import resources_directory  # noqa: E402
from p3dx_sim.physics.motor_models import MOTOR_MODELS, physical_parameters  # noqa: E402
from p3dx_sim.physics.pymunk_model import P3dxPhysics  # noqa: E402

GEOMETRY = DifferentialDriveGeometry()
R, L = GEOMETRY.wheel_radius_m, GEOMETRY.half_separation_m
STEPS = {
    'straight 0.5 m/s': (0.5 / R, 0.5 / R),
    'right 7 / left 0': (0.0, 7.0),
    'spin +-5 rad/s': (-5.0, 5.0),
    'top speed': (GEOMETRY.max_wheel_speed_rad_s, GEOMETRY.max_wheel_speed_rad_s),
}
STEP_DURATION_S = 6.0
SETTLE_S = 1.0


def settling_time_s(times_s, values, target):
    """Return the first time after which ``values`` stay within 2 % of ``target``."""
    if target == 0.0:
        return 0.0
    outside = np.flatnonzero(np.abs(values - target) > 0.02 * abs(target))
    return 0.0 if len(outside) == 0 else float(times_s[outside[-1]])


def ramp_slope(times_s, values, target):
    """Return the mean slope of ``values`` between 20 % and 80 % of ``target`` [unit/s]."""
    if target == 0.0:
        return math.nan
    fraction = values / target
    start = np.argmax(fraction >= 0.2)
    end = np.argmax(fraction >= 0.8)
    if end <= start:
        return math.inf
    return float((values[end] - values[start]) / (times_s[end] - times_s[start]))


def step_response(motor_model, left, right):
    """Return the figures of a step from rest to (left, right) [rad/s]."""
    physics = P3dxPhysics(GEOMETRY, parameters=physical_parameters(motor_model))
    physics.set_wheel_targets(left, right)
    v_target = R * (left + right) / 2.0
    omega_target = R * (right - left) / (2.0 * L)
    steps = int(round(STEP_DURATION_S / physics.step_size_s))
    samples = np.empty((steps, 6))
    for k in range(steps):
        physics.step()
        x, y, theta, forward, _, yaw_rate = physics.state()
        samples[k] = (physics.time_s, forward, yaw_rate, x, y, theta)
    times_s, v, omega = samples[:, 0], samples[:, 1], samples[:, 2]
    exact = CommandHistory((0.0, 0.0, 0.0), 0.0, DifferentialDriveKinematics(GEOMETRY))
    exact.set_wheel_speeds(0.0, WheelSpeeds(left=left, right=right))
    exact_pose = exact.pose_at(times_s[-1])
    final = samples[-1, 3:]
    figures = {
        'settle_v_s': settling_time_s(times_s, v, v_target),
        'settle_omega_s': settling_time_s(times_s, omega, omega_target),
        'steady_v_ratio': v[-1] / v_target if v_target else math.nan,
        'steady_omega_ratio': omega[-1] / omega_target if omega_target else math.nan,
        'acceleration_m_s2': ramp_slope(times_s, v, v_target),
        'angular_acceleration_rad_s2': ramp_slope(times_s, omega, omega_target),
    }
    if omega_target == 0.0:
        figures['lag'] = f'{math.hypot(*(exact_pose[:2] - final[:2])):.3f} m'
    else:
        figures['lag'] = f'{math.degrees(wrap_angle(exact_pose[2] - final[2])):.1f} deg'
    return figures


def table_1_errors(motor_model):
    """Return (final, max) position error [m] and the core's real-time factor on Table 1."""
    profile = load_profile(resources_directory() / 'taller2_profile.txt')
    physics = P3dxPhysics(GEOMETRY, parameters=physical_parameters(motor_model))
    history = profile.schedule_on(
        CommandHistory((0.0, 0.0, 0.0), 0.0, DifferentialDriveKinematics(GEOMETRY)), 0.0)
    switches = profile.switch_times(0.0)
    commands = [(s.left_rad_s, s.right_rad_s) for s in profile] + [(0.0, 0.0)]
    h = physics.step_size_s
    pending, max_error = 0, 0.0
    started = time.perf_counter()
    for step in range(int(round((switches[-1] + SETTLE_S) / h))):
        while pending < len(commands) and step * h + 1e-9 >= switches[pending]:
            physics.set_wheel_targets(*commands[pending])
            pending += 1
        physics.step()
        error = math.hypot(*(physics.pose[:2] - history.pose_at(physics.time_s)[:2]))
        max_error = max(max_error, error)
    wall_s = time.perf_counter() - started
    final = math.hypot(*(physics.pose[:2] - history.pose_at(physics.time_s)[:2]))
    return final, max_error, physics.time_s / wall_s


def core_real_time_factor(motor_model, sim_s=60.0):
    """Return sim seconds per wall second of the bare core (no error bookkeeping)."""
    physics = P3dxPhysics(GEOMETRY, parameters=physical_parameters(motor_model))
    physics.set_wheel_targets(3.0, 7.0)
    started = time.perf_counter()
    physics.advance(sim_s)
    return sim_s / (time.perf_counter() - started)


def demo_table_1_error(motor_model):
    """Run Table 1 through p3dx_demo; return the final position error [m] of its metrics."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', str(100 + os.getpid() % 100)),
               MPLBACKEND='Agg')
    demo = Path(sys.executable).with_name('p3dx_demo')
    with tempfile.TemporaryDirectory() as results:
        subprocess.run([str(demo), 'profile', 'real_time_factor:=0', 'show:=false',
                        f'motor_model:={motor_model}', f'results_dir:={results}'],
                       check=True, env=env, capture_output=True, timeout=300)
        metrics = json.loads((Path(results) / 'profile_metrics.json').read_text())
    return metrics['final_position_error_m'], metrics['max_position_error_m']


def main(argv):
    """Print the tables of the module docstring."""
    for motor_model in MOTOR_MODELS:
        print(f'\nmotor_model {motor_model}: {physical_parameters(motor_model)}')
        print(f'{"step":18s} {"v 2%":>7s} {"w 2%":>7s} {"v/kin":>9s} {"w/kin":>9s} '
              f'{"a [m/s2]":>9s} {"alpha":>8s} {"lag":>10s}')
        for name, (left, right) in STEPS.items():
            f = step_response(motor_model, left, right)
            print(f'{name:18s} {f["settle_v_s"]:6.2f}s {f["settle_omega_s"]:6.2f}s '
                  f'{f["steady_v_ratio"]:9.5f} {f["steady_omega_ratio"]:9.5f} '
                  f'{f["acceleration_m_s2"]:9.3f} {f["angular_acceleration_rad_s2"]:8.3f} '
                  f'{f["lag"]:>10s}')
        final, worst, rtf = table_1_errors(motor_model)
        print(f'Table 1 on the core: final {final:.4f} m, max {worst:.4f} m '
              f'(with error bookkeeping {rtf:.0f}x real time); bare core '
              f'{core_real_time_factor(motor_model):.0f}x real time')
        if '--ros' in argv:
            final, worst = demo_table_1_error(motor_model)
            print(f'Table 1 through p3dx_demo: final {final:.4f} m, max {worst:.4f} m')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
