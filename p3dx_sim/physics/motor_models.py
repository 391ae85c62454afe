"""
The simulator's motor models: named sets of physical parameters (no rclpy).

One physics model runs every preset (``physics.P3dxPhysics``): a preset only chooses the
motor torque limit (``max_acceleration_m_s2``) and the firmware ramps (``velocity_ramp``).

- ``vrep`` (the default): the V-REP/CoppeliaSim stand-in. V-REP's Pioneer wheels are
  velocity-controlled joints whose target velocity is reached at once when the joint's
  torque suffices. Here the motors may give the torque for 20 m/s^2, three times what the
  tyres can pass to the floor (mu g (1 - caster share) = 6.3 m/s^2 with mu = 0.8), so tyre
  friction, not the motor, limits a speed step; no ramps.
- ``p3dx``: the real robot's controller ramps the platform's translation and rotation
  set points (ARCOS TransAccel/TransDecel, RotAccel/RotDecel). The figures are the
  Pioneer 3 FLASH defaults as we know them: 300 mm/s^2 and 100 deg/s^2 for both
  acceleration and deceleration. ARIA's parameter files for the P3-DX (p3dx.p,
  p3dx-sh.p) leave these at 0, "use the robot's FLASH", and ARIA itself falls back to
  100 deg/s^2 of rotation when the robot reports no configuration (ArRobot.cpp); the
  translation figure is an assumption until read from a robot (ARCOS ``CONFIG`` packet).
  The motor torque stays that of ``custom`` (1 m/s^2), above what the ramps ask.
- ``custom``: ``P3dxPhysicalParameters`` as it is (torque for 1 m/s^2, no ramps), with
  any figure given by the user.

Parameters given explicitly (``overrides``) win over the preset's figures.
"""

from dataclasses import replace
import math

from p3dx_kinematics.errors import InputError
from p3dx_sim.physics.pymunk_model import P3dxPhysicalParameters

DEFAULT_MOTOR_MODEL = 'vrep'

MOTOR_MODELS = {
    'vrep': {'max_acceleration_m_s2': 20.0},
    'p3dx': {
        'trans_accel_m_s2': 0.3, 'trans_decel_m_s2': 0.3,
        'rot_accel_rad_s2': math.radians(100.0), 'rot_decel_rad_s2': math.radians(100.0),
    },
    'custom': {},
}


def physical_parameters(motor_model=DEFAULT_MOTOR_MODEL, **overrides):
    """
    Return the ``P3dxPhysicalParameters`` of ``motor_model``, with ``overrides`` on top.

    Raises InputError naming the models for an unknown name, or the field for a bad value.
    """
    if motor_model not in MOTOR_MODELS:
        raise InputError(f'motor_model must be one of {", ".join(MOTOR_MODELS)}, got '
                         f'{motor_model!r}')
    figures = dict(MOTOR_MODELS[motor_model])
    figures.update(overrides)
    return replace(P3dxPhysicalParameters(), **figures)
