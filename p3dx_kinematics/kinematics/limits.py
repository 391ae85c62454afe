"""
What the numbers of a pose and of a motion can carry: the limits every input is held to.

A double carries 15-16 significant digits, and any product of two inputs must stay finite.
A position of up to ``MAX_COORDINATE_M`` keeps a resolution of 1e-10 m, far below the
millimetre a goal is reached to, and a robot at the P3-DX's 1.2 m/s needs 9.6 days of sim
time to cross it; a heading of up to ``MAX_ANGLE_RAD`` keeps 1e-10 rad. A motion of point 1
is held to ``MAX_SPEED_M_S``, ``MAX_TURN_RATE_RAD_S`` and ``MAX_DURATION_S``, so that it
moves the robot at most 1e9 m and turns it at most 1e9 rad (still 1e-7 rad of resolution).
Beyond them no result means anything, and 1e308 overflows to inf in the first product
(v t, the distance to a goal, a figure's extent). Every check gives one line that names
the input, its value and the limit (no rclpy here).
"""

import math

from p3dx_kinematics.errors import InputError

MAX_COORDINATE_M = 1e6
"""Largest |x|, |y| [m] of a pose or a goal in the odom / global frame."""
MAX_ANGLE_RAD = 1e6
"""Largest |theta| [rad] of a pose or a goal, as given (it is wrapped to (-pi, pi] after)."""
MAX_SPEED_M_S = 1e3
"""Largest |x_dot|, |y_dot| [m/s] of a motion (point 1)."""
MAX_TURN_RATE_RAD_S = 1e3
"""Largest |theta_dot| [rad/s] of a motion (point 1)."""
MAX_DURATION_S = 1e6
"""Longest motion [s] (point 1)."""


def limit_problem(value, limit, what, unit):
    """Return why ``value`` is not within ``±limit`` (``what`` in ``unit``), or None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        return f'{what} must be a finite number, got {value!r}'
    if abs(value) > limit:
        return (f'{what} = {value:g} {unit} is beyond ±{limit:g} {unit}, the most that '
                'these calculations carry')
    return None


def pose_problem(pose, what='pose'):
    """
    Return why ``pose`` [x m, y m, theta rad] is beyond the limits, or None when it is not.

    ``what`` names the pose in the text (``goal``, ``start:=0,0,1e9``).
    """
    if len(pose) != 3:
        return f'{what} must be three numbers x [m], y [m], theta [rad], got {list(pose)!r}'
    for value, name, limit, unit in zip(pose, ('x', 'y', 'theta'),
                                        (MAX_COORDINATE_M, MAX_COORDINATE_M, MAX_ANGLE_RAD),
                                        ('m', 'm', 'rad')):
        problem = limit_problem(value, limit, f'{what} {name}', unit)
        if problem is not None:
            return problem
    return None


def check_pose(pose, what='pose'):
    """Return ``pose`` as a tuple of floats; raise InputError when it is beyond the limits."""
    problem = pose_problem(pose, what)
    if problem is not None:
        raise InputError(problem)
    return tuple(float(value) for value in pose)
