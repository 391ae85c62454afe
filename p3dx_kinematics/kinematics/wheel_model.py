"""
Siegwart's fixed-standard-wheel model of the P3-DX: forward and inverse kinematics.

Each fixed standard wheel is placed by (alpha, beta, l): alpha is the angle of the line from
P to the wheel, measured from x_R; beta is the angle of the wheel plane relative to that line;
l is the distance from P. A wheel of radius r turning at phi_dot [rad/s] imposes

    rolling:  [ sin(alpha+beta), -cos(alpha+beta), -l cos(beta)] R(theta) xi_dot_I = r phi_dot
    sliding:  [ cos(alpha+beta),  sin(alpha+beta),  l sin(beta)] R(theta) xi_dot_I = 0

For the P3-DX (as in the seed): right wheel alpha_1 = -pi/2, beta_1 = pi; left wheel
alpha_2 = pi/2, beta_2 = 0. The rolling rows J_1 give r phi_dot_right = v + l omega and
r phi_dot_left = v - l omega; both sliding rows C_1 say y_dot_R = 0, so one of them
completes the square system

    xi_dot_I = R(theta)^-1 [J_1; C_1]^-1 [r phi_dot_right, r phi_dot_left, 0]^T.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.kinematics.se2 import inverse_rotation_matrix, rotation_matrix


class WheelSpeeds(NamedTuple):
    """
    A wheel-speed pair [rad/s], positive when the wheel drives the robot forward.

    Left first, as on every ROS interface of the package (``wheel_cmd``, ``joint_states``,
    the lockstep answers) and in the simulator; the names make the order a type, not a
    convention: ``WheelSpeeds(left=..., right=...)``, ``wheels.right``.
    """

    left: float
    right: float


WHEEL_JOINTS = ('left_wheel_joint', 'right_wheel_joint')
"""The wheels' joint names (URDF, ``joint_states``, lockstep answers), in WheelSpeeds order."""


@dataclass(frozen=True)
class FixedStandardWheel:
    """A fixed standard wheel at polar position (alpha [rad], l [m]), plane angle beta [rad]."""

    alpha_rad: float
    beta_rad: float
    distance_m: float

    def rolling_row(self):
        """Return the rolling-constraint row of J_1 (acts on xi_dot_R, gives r phi_dot)."""
        angle = self.alpha_rad + self.beta_rad
        return np.array([math.sin(angle), -math.cos(angle),
                         -self.distance_m * math.cos(self.beta_rad)])

    def sliding_row(self):
        """Return the sliding-constraint row of C_1 (acts on xi_dot_R, must give 0)."""
        angle = self.alpha_rad + self.beta_rad
        return np.array([math.cos(angle), math.sin(angle),
                         self.distance_m * math.sin(self.beta_rad)])


class DifferentialDriveKinematics:
    """
    Forward and inverse kinematics of a two-wheel differential drive.

    Wheel speeds are WheelSpeeds [rad/s]; the matrices keep Siegwart's order (row 1 the
    right wheel, row 2 the left). Body
    velocities are ``[x_dot_R, y_dot_R, theta_dot]`` in the robot frame [m/s, m/s, rad/s];
    global velocities ``[x_dot_I, y_dot_I, theta_dot]`` in the inertial frame.
    """

    def __init__(self, geometry=None):
        """Build the constraint matrices from ``geometry`` (default: the P3-DX)."""
        self.geometry = geometry or DifferentialDriveGeometry()
        half = self.geometry.half_separation_m
        self.right_wheel = FixedStandardWheel(-math.pi / 2.0, math.pi, half)
        self.left_wheel = FixedStandardWheel(math.pi / 2.0, 0.0, half)
        self.rolling_constraints = np.vstack(
            [self.right_wheel.rolling_row(), self.left_wheel.rolling_row()])
        self.sliding_constraints = np.vstack(
            [self.right_wheel.sliding_row(), self.left_wheel.sliding_row()])
        # The two sliding rows are identical (y_dot_R = 0); one makes the system square.
        self._constraints = np.vstack([self.rolling_constraints, self.sliding_constraints[:1]])
        self._constraints_inverse = np.linalg.inv(self._constraints)

    @property
    def constraint_matrix(self):
        """Return the square 3x3 matrix [J_1; C_1] (a copy)."""
        return self._constraints.copy()

    def body_velocity(self, wheels):
        """Return xi_dot_R = [J_1; C_1]^-1 [r phi_dot_right, r phi_dot_left, 0] (WheelSpeeds)."""
        r = self.geometry.wheel_radius_m
        return self._constraints_inverse @ np.array([r * wheels.right, r * wheels.left, 0.0])

    def global_velocity(self, theta_rad, wheels):
        """Return xi_dot_I = R(theta)^-1 xi_dot_R for WheelSpeeds ``wheels`` and a heading."""
        return inverse_rotation_matrix(theta_rad) @ self.body_velocity(wheels)

    def wheel_speeds_for_body_velocity(self, body_velocity):
        """
        Return the WheelSpeeds that realise ``body_velocity`` (its y_dot_R ignored).

        phi_dot = J_1 xi_dot_R / r; a lateral velocity cannot be produced by this robot.
        """
        r = self.geometry.wheel_radius_m
        right, left = self.rolling_constraints @ np.asarray(body_velocity, dtype=float) / r
        return WheelSpeeds(left=float(left), right=float(right))

    def wheel_speeds_for_global_velocity(self, theta_rad, global_velocity):
        """Return the WheelSpeeds for a wanted xi_dot_I: J_1 R(theta) xi_dot_I / r."""
        body = rotation_matrix(theta_rad) @ np.asarray(global_velocity, dtype=float)
        return self.wheel_speeds_for_body_velocity(body)

    def twist_from_wheel_speeds(self, wheels):
        """Return ``(v [m/s], omega [rad/s])`` of ``wheels``: v = r(R + L)/2, w = r(R - L)/(2l)."""
        r, half = self.geometry.wheel_radius_m, self.geometry.half_separation_m
        right, left = wheels.right, wheels.left
        return r * (right + left) / 2.0, r * (right - left) / (2.0 * half)

    def wheel_speeds_from_twist(self, linear_m_s, angular_rad_s):
        """
        Return the WheelSpeeds for a twist (v [m/s], omega [rad/s]).

        r phi_dot_right = v + l omega and r phi_dot_left = v - l omega.
        """
        r, half = self.geometry.wheel_radius_m, self.geometry.half_separation_m
        return WheelSpeeds(left=(linear_m_s - half * angular_rad_s) / r,
                           right=(linear_m_s + half * angular_rad_s) / r)
