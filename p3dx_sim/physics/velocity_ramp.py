"""
The P3-DX firmware's acceleration ramps on the wheel set points (no pymunk, no rclpy).

The robot's controller (ARCOS) does not hand a wheel-speed command to the motor servos as it
comes: it splits the command into the platform's translational speed v [m/s] and
rotational speed omega [rad/s] and moves its working set points towards them at most at
``TransAccel`` / ``RotAccel`` while the speed grows in magnitude and ``TransDecel`` /
``RotDecel`` while it shrinks (Pioneer 3 Operations Manual, "Robots in motion": VEL2
commands are recomposed into translation and rotation components and the corresponding
limits and (de)accelerations get applied). The motor servos then hold the ramped wheel
speeds, within their torque limit (``tyre_model``).

An infinite rate is no ramp: the set point follows the command within the same step. The
presets of ``motor_models`` are sets of these rates, not code paths of their own.
"""

from dataclasses import dataclass
import math


@dataclass(frozen=True)
class RampRates:
    """
    The ramp rates, all > 0 and possibly ``math.inf`` (no ramp).

    Translation in m/s^2 (speed of P), rotation in rad/s^2 (yaw rate); ``*_accel_*`` applies
    while the set point grows in magnitude, ``*_decel_*`` while it shrinks towards zero.
    """

    trans_accel_m_s2: float = math.inf
    trans_decel_m_s2: float = math.inf
    rot_accel_rad_s2: float = math.inf
    rot_decel_rad_s2: float = math.inf


def ramp_toward(current, target, acceleration, deceleration, h):
    """
    Return the set point ``current`` moved towards ``target`` over ``h`` seconds.

    Growing in magnitude (away from zero) it moves at most ``acceleration * h``; shrinking
    (towards zero) at most ``deceleration * h``. A target of the other sign brakes to zero
    at ``deceleration`` first and accelerates for what is left of the step.
    """
    if target == current:
        return target
    if current == 0.0 or (current > 0.0) == (target > current):
        rate = acceleration
    elif target == 0.0 or (target > 0.0) == (current > 0.0):
        rate = deceleration
    else:
        braking_s = abs(current) / deceleration
        if braking_s >= h:
            return current - math.copysign(deceleration * h, current)
        return ramp_toward(0.0, target, acceleration, deceleration, h - braking_s)
    step = rate * h
    if abs(target - current) <= step:
        return target
    return current + math.copysign(step, target - current)


class WheelSetPointRamp:
    """
    The ramped wheel set points (left, right) [rad/s] of a differential drive.

    ``r`` is the wheel radius [m] and ``l`` half the wheel separation [m]: v = r (R + L) / 2,
    omega = r (R - L) / (2 l), and back R = (v + omega l) / r, L = (v - omega l) / r.
    """

    def __init__(self, rates, wheel_radius_m, half_separation_m):
        """Start at rest with ``rates`` (RampRates)."""
        self.rates = rates
        self._r, self._l = float(wheel_radius_m), float(half_separation_m)
        self.reset()

    def reset(self):
        """Put both set points (and the platform's v and omega) at zero."""
        self._v = self._omega = 0.0
        self.left = self.right = 0.0

    def step(self, left_target, right_target, h):
        """Move the set points towards the commanded wheel speeds over ``h`` s; return them."""
        r, l, rates = self._r, self._l, self.rates
        v_target = r * (right_target + left_target) / 2.0
        omega_target = r * (right_target - left_target) / (2.0 * l)
        self._v = ramp_toward(self._v, v_target, rates.trans_accel_m_s2,
                              rates.trans_decel_m_s2, h)
        self._omega = ramp_toward(self._omega, omega_target, rates.rot_accel_rad_s2,
                                  rates.rot_decel_rad_s2, h)
        if self._v == v_target and self._omega == omega_target:
            # Reached: the command itself, free of the round trip's rounding.
            self.left, self.right = float(left_target), float(right_target)
        else:
            self.left = (self._v - self._omega * l) / r
            self.right = (self._v + self._omega * l) / r
        return self.left, self.right
