"""The one angle-wrap helper of the package."""

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle_rad):
    """
    Wrap an angle [rad] (a float or a numpy array) into (-pi, pi].

    pi stays pi and -pi becomes pi, so a heading has exactly one representation.
    """
    if np.ndim(angle_rad) == 0:
        return wrap_float_angle(float(angle_rad))
    wrapped = np.remainder(np.asarray(angle_rad, dtype=float) + math.pi, TWO_PI) - math.pi
    return np.where(wrapped <= -math.pi, math.pi, wrapped)


def wrap_float_angle(angle_rad):
    """Wrap a float angle [rad] into (-pi, pi] as ``wrap_angle`` does, without numpy (fast)."""
    wrapped = math.remainder(angle_rad, TWO_PI)
    return math.pi if wrapped <= -math.pi else wrapped
