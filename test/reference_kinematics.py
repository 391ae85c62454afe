"""
An independent reference for the tests: the P3-DX driving circular arcs, in closed form.

Written from the textbook formulas, sharing no code with ``p3dx_kinematics``, so that a
test that compares the package with it compares two calculations, not one with itself.
Wheel speeds R, L [rad/s] give the unicycle twist

    v = r (R + L) / 2,   omega = r (R - L) / (2 l)

(r the wheel radius, l half the distance between the wheels), and the point midway between
the wheels moves on a circle of radius v / omega (a straight line when omega = 0):

    x(t) = x0 + v / omega (sin(theta0 + omega t) - sin(theta0))
    y(t) = y0 - v / omega (cos(theta0 + omega t) - cos(theta0))
    theta(t) = theta0 + omega t.

Poses are ``[x, y, theta]`` in the inertial frame [m, m, rad], theta wrapped to (-pi, pi].
"""

import math

import numpy as np

WHEEL_RADIUS_M = 0.0975
HALF_AXLE_M = 0.165


def wrap(angle_rad):
    """Return ``angle_rad`` wrapped to (-pi, pi]."""
    wrapped = math.atan2(math.sin(angle_rad), math.cos(angle_rad))
    return math.pi if wrapped == -math.pi else wrapped


def arc_end_pose(pose, right_rad_s, left_rad_s, duration_s):
    """Return the pose after holding the wheel speeds (R, L) for ``duration_s`` from ``pose``."""
    x, y, theta = (float(value) for value in pose)
    v = WHEEL_RADIUS_M * (right_rad_s + left_rad_s) / 2.0
    omega = WHEEL_RADIUS_M * (right_rad_s - left_rad_s) / (2.0 * HALF_AXLE_M)
    end_theta = theta + omega * duration_s
    if omega == 0.0:
        x += v * duration_s * math.cos(theta)
        y += v * duration_s * math.sin(theta)
    else:
        x += v / omega * (math.sin(end_theta) - math.sin(theta))
        y -= v / omega * (math.cos(end_theta) - math.cos(theta))
    return np.array([x, y, wrap(end_theta)])


def pose_after_segments(start_pose, segments):
    """Return the pose after the ``(right, left, duration)`` segments, one after the other."""
    pose = np.asarray(start_pose, dtype=float)
    for right, left, duration in segments:
        pose = arc_end_pose(pose, right, left, duration)
    return pose


class WheelSpeedLog:
    """
    The robot under piecewise-constant wheel speeds, as a simulator stand-in sees it.

    Each ``hold`` keeps (R, L) from its time on; ``pose_at`` composes the arcs since the
    start. Times are [s] and must not go back.
    """

    def __init__(self, initial_pose, start_time_s=0.0):
        """Rest at ``initial_pose`` from ``start_time_s`` on."""
        self.initial_pose = np.asarray(initial_pose, dtype=float)
        self.changes = [(float(start_time_s), 0.0, 0.0)]

    def hold(self, time_s, right_rad_s, left_rad_s):
        """Hold the wheel speeds (R, L) [rad/s] from ``time_s`` on."""
        if time_s < self.changes[-1][0]:
            raise ValueError(f'wheel speeds at t={time_s} s before t={self.changes[-1][0]} s')
        self.changes.append((float(time_s), float(right_rad_s), float(left_rad_s)))

    def pose_at(self, time_s):
        """Return the pose at ``time_s`` [s] (the initial pose before the start)."""
        segments = []
        for (start, right, left), (end, _, _) in zip(
                self.changes, self.changes[1:] + [(math.inf, 0.0, 0.0)]):
            if start >= time_s:
                break
            segments.append((right, left, min(end, time_s) - start))
        return pose_after_segments(self.initial_pose, segments)


def integrate_rk4(pose, body_velocity, duration_s, steps):
    """
    Integrate xi_dot_I = R(theta)^-1 [x_dot_R, y_dot_R, theta_dot] numerically.

    Classic fourth-order Runge-Kutta over ``steps`` equal steps of ``duration_s``; the body
    velocity is constant in the robot frame. Returns the pose as a numpy array, unwrapped.
    """
    vx, vy, w = body_velocity

    def derivative(state):
        c, s = math.cos(state[2]), math.sin(state[2])
        return np.array([c * vx - s * vy, s * vx + c * vy, w])
    state = np.asarray(pose, dtype=float)
    h = duration_s / steps
    for _ in range(steps):
        k1 = derivative(state)
        k2 = derivative(state + h / 2 * k1)
        k3 = derivative(state + h / 2 * k2)
        k4 = derivative(state + h * k3)
        state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return state
