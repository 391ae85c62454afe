"""
Planar rigid motions (SE(2)): the rotation matrix R(theta) and exact constant-velocity motion.

Frames: I is the inertial (global) frame, R the robot frame attached to the point P midway
between the wheels, x_R forward, y_R to the left (REP-103). A pose is ``[x, y, theta]``
in I: metres, metres, radians.

Convention of the assignment (Siegwart): R(theta) maps a vector expressed in I into R,

    xi_dot_R = R(theta) xi_dot_I,   R(theta) = [[ cos, sin, 0],
                                                [-sin, cos, 0],
                                                [   0,   0, 1]].
"""

import math

import numpy as np

from p3dx_kinematics.kinematics.angles import wrap_angle

# Below this |dtheta| [rad] the arc functions use their Taylor series; the first
# neglected term is below 1e-24 there, so the straight-line limit loses no precision.
_SMALL_ANGLE_RAD = 1e-4


def rotation_matrix(theta_rad):
    """Return R(theta), the 3x3 matrix that maps global-frame (I) vectors into frame R."""
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def inverse_rotation_matrix(theta_rad):
    """Return R(theta)^-1 = R(theta)^T, which maps robot-frame (R) vectors into frame I."""
    return rotation_matrix(theta_rad).T


def arc_coefficients(dtheta_rad):
    """
    Return ``(sin(d)/d, (1 - cos(d))/d)`` for a heading change d [rad], exact as d -> 0.

    These are the entries of the SE(2) left Jacobian V(d) = [[a, -b], [b, a]] that turns a
    constant body velocity times its duration into the displacement along the arc.
    """
    d = dtheta_rad
    if abs(d) < _SMALL_ANGLE_RAD:
        d2 = d * d
        return 1.0 - d2 / 6.0 + d2 * d2 / 120.0, d / 2.0 - d * d2 / 24.0 + d * d2 * d2 / 720.0
    # 1 - cos(d) = 2 sin^2(d/2) avoids the cancellation of the naive form for small d.
    return math.sin(d) / d, 2.0 * math.sin(d / 2.0) ** 2 / d


def pose_after_constant_twist(pose, body_velocity, duration_s):
    """
    Return the exact pose after moving with a constant robot-frame velocity.

    ``pose`` is ``[x, y, theta]`` in I [m, m, rad]; ``body_velocity`` is
    ``[x_dot_R, y_dot_R, theta_dot]`` in the robot frame [m/s, m/s, rad/s], held constant
    for ``duration_s`` [s]. The robot follows a circular arc (a straight line when
    theta_dot = 0): this is the SE(2) exponential, not an Euler step. theta is wrapped
    to (-pi, pi].
    """
    x, y, theta = (float(value) for value in pose)
    vx, vy, omega = (float(value) for value in body_velocity)
    dtheta = omega * duration_s
    a, b = arc_coefficients(dtheta)
    dx_r = duration_s * (a * vx - b * vy)
    dy_r = duration_s * (b * vx + a * vy)
    c, s = math.cos(theta), math.sin(theta)
    return np.array([x + c * dx_r - s * dy_r, y + s * dx_r + c * dy_r, wrap_angle(theta + dtheta)])


def pose_after_constant_global_velocity(pose, global_velocity, duration_s):
    """
    Return the exact pose after moving with a constant global-frame velocity.

    ``global_velocity`` is ``[x_dot_I, y_dot_I, theta_dot]`` [m/s, m/s, rad/s]. A constant
    velocity in I moves the position along a straight line whatever the heading does, so
    the update is exactly linear. theta is wrapped to (-pi, pi].
    """
    x, y, theta = (float(value) for value in pose)
    vx, vy, omega = (float(value) for value in global_velocity)
    return np.array([x + vx * duration_s, y + vy * duration_s,
                     wrap_angle(theta + omega * duration_s)])
