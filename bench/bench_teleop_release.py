"""
Measure how far the teleop robot runs on after its key is released (the physics core, no ROS).

Run from the repository root: ``.venv/bin/python bench/bench_teleop_release.py``.

A held forward key at ``speed`` 0.9 m/s: the first press at t = 0, the terminal's first
repeat 0.5 s later and then one every 33 ms (30 Hz) until t = 4 s, the last press. The
teleop's HoldToDrive ends the motion at its timeout after that press and sends a zero
twist; the simulator (20 ms step) brakes with each motor model. Printed per model, for the
old release (``key_timeout`` 0.6 s after every press) and the new one (``repeat_timeout``
0.2 s after a repeating key): the distance from the last press to rest, the time until
rest, and the teleop's own estimate (``p3dx_kinematics.teleop.commands.release_note``)
for comparison.
"""

import math
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry  # noqa: E402
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics  # noqa: E402
from p3dx_kinematics.teleop.commands import (  # noqa: E402
    braking_deceleration_m_s2, HoldToDrive, Motion, twist_for_motion)
from p3dx_sim.physics.motor_models import MOTOR_MODELS, physical_parameters  # noqa: E402
from p3dx_sim.physics.pymunk_model import P3dxPhysics  # noqa: E402

SPEED_M_S = 0.9
FIRST_REPEAT_S = 0.5
REPEAT_PERIOD_S = 1.0 / 30.0
LAST_PRESS_S = 4.0
REST_SPEED_M_S = 1e-3


def press_times():
    """Return the key press instants [s]: a press, the repeat delay, then 30 Hz repeats."""
    times = [0.0]
    t = FIRST_REPEAT_S
    while t <= LAST_PRESS_S + 1e-9:
        times.append(t)
        t += REPEAT_PERIOD_S
    return times


def run_on(motor_model, key_timeout_s, repeat_timeout_s):
    """Return (distance [m], time [s]) from the last key press until the robot is at rest."""
    geometry = DifferentialDriveGeometry()
    kinematics = DifferentialDriveKinematics(geometry)
    physics = P3dxPhysics(geometry, parameters=physical_parameters(motor_model))
    hold = HoldToDrive(key_timeout_s, repeat_timeout_s)
    presses = press_times()
    last_press = presses[-1]
    start_x = None
    while True:
        now = physics.time_s
        while presses and presses[0] <= now + 1e-9:
            hold.press(Motion.FORWARD, presses.pop(0))
        hold.expire(now)
        linear, angular = twist_for_motion(hold.motion, SPEED_M_S, geometry=geometry)
        wheels = kinematics.wheel_speeds_from_twist(linear, angular)
        physics.set_wheel_targets(wheels.left, wheels.right)
        if start_x is None and now >= last_press - 1e-9:
            start_x = physics.pose[0]
        physics.step()
        forward = physics.body_twist[0]
        if start_x is not None and not hold.moving and abs(forward) < REST_SPEED_M_S:
            return physics.pose[0] - start_x, physics.time_s - last_press
        if physics.time_s > last_press + 30.0:
            return math.nan, math.nan


def main():
    """Print the run-on distance per motor model, old and new release."""
    print(f'forward key held at {SPEED_M_S} m/s, released after the press at '
          f'{LAST_PRESS_S} s (30 Hz repeat)')
    print(f'{"motor_model":<12}{"release":<22}{"run-on [m]":>11}{"to rest [s]":>12}'
          f'{"estimate [m]":>13}')
    for model in MOTOR_MODELS:
        parameters = physical_parameters(model)
        config = {'physical_parameters': {
            name: (None if math.isinf(value) else value)
            for name, value in vars(parameters).items()}}
        deceleration = braking_deceleration_m_s2(config)
        for label, key_timeout, repeat_timeout in (('key_timeout 0.6 s', 0.6, 0.6),
                                                   ('repeat_timeout 0.2 s', 0.6, 0.2)):
            distance, duration = run_on(model, key_timeout, repeat_timeout)
            estimate = SPEED_M_S * repeat_timeout + SPEED_M_S ** 2 / (2 * deceleration)
            print(f'{model:<12}{label:<22}{distance:>11.3f}{duration:>12.2f}{estimate:>13.3f}')


if __name__ == '__main__':
    main()
