"""The kinematics core against independent calculations: R(theta), arcs, the wheel model."""

import dataclasses
from fractions import Fraction
import math

import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.angles import wrap_angle
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.kinematics.se2 import (
    arc_coefficients, inverse_rotation_matrix, pose_after_constant_global_velocity,
    pose_after_constant_twist, rotation_matrix)
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics, \
    FixedStandardWheel, WheelSpeeds
import pytest
from reference_kinematics import integrate_rk4

RK4_STEPS = 20000


def assert_pose_close(actual, expected, tolerance=1e-9):
    assert actual[0] == pytest.approx(expected[0], abs=tolerance)
    assert actual[1] == pytest.approx(expected[1], abs=tolerance)
    assert wrap_angle(actual[2] - expected[2]) == pytest.approx(0.0, abs=tolerance)


@pytest.mark.parametrize('angle, expected', [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi),
    (-9 * math.pi / 8, 7 * math.pi / 8), (2 * math.pi + 0.25, 0.25), (-0.5, -0.5)])
def test_wrap_angle_maps_into_half_open_interval(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected, abs=1e-12)


def test_wrap_angle_on_arrays_matches_scalar_version():
    angles = np.linspace(-20.0, 20.0, 401)
    wrapped = wrap_angle(angles)
    assert np.all(wrapped > -math.pi) and np.all(wrapped <= math.pi)
    assert wrapped == pytest.approx([wrap_angle(a) for a in angles], abs=1e-12)


def test_wrap_angle_on_arrays_puts_every_odd_multiple_of_pi_at_plus_pi():
    # The array branch on its own boundaries, against literals: -pi, pi, 3 pi, -5 pi are
    # all pi; lists and 2-D arrays keep their shape.
    angles = [[-math.pi, math.pi, 3 * math.pi, -5 * math.pi],
              [0.0, 2 * math.pi + 0.25, -2 * math.pi - 0.25, 7]]
    wrapped = wrap_angle(angles)
    assert wrapped.shape == (2, 4)
    assert wrapped[0].tolist() == [math.pi] * 4
    assert wrapped[1] == pytest.approx([0.0, 0.25, -0.25, 7 - 2 * math.pi], abs=1e-12)
    assert wrap_angle(np.array([-math.pi + 1e-9]))[0] == pytest.approx(-math.pi + 1e-9)


def test_rotation_matrix_maps_global_to_robot_frame():
    # A robot heading +90 deg sees the global x axis on its right (-y_R).
    assert rotation_matrix(math.pi / 2) @ [1.0, 0.0, 0.0] == pytest.approx([0.0, -1.0, 0.0])
    theta = 0.7
    assert inverse_rotation_matrix(theta) @ rotation_matrix(theta) == pytest.approx(np.eye(3))


@pytest.mark.parametrize('pose, velocity, duration', [
    ((1.0, -2.0, -math.pi), (-0.5, 1.5, math.pi / 4), 1.5),
    ((0.0, 0.0, 0.0), (1.0, 0.0, 0.5), 4.0),
    ((3.0, 1.0, 2.0), (0.3, -0.2, -2.5), 3.3),
    ((0.0, 0.0, 1.0), (1.0, 0.0, 1e-7), 10.0),
])
def test_constant_twist_matches_fine_numerical_integration(pose, velocity, duration):
    assert_pose_close(pose_after_constant_twist(pose, velocity, duration),
                      integrate_rk4(pose, velocity, duration, RK4_STEPS))


@pytest.mark.parametrize('pieces', [2, 7, 100])
def test_splitting_a_motion_into_pieces_gives_the_same_pose(pieces):
    pose0, velocity, duration = (0.5, -1.0, 0.3), (0.8, 0.1, 1.3), 5.0
    pose = pose0
    for _ in range(pieces):
        pose = pose_after_constant_twist(pose, velocity, duration / pieces)
    assert_pose_close(pose, pose_after_constant_twist(pose0, velocity, duration))


def test_zero_turn_rate_moves_along_a_straight_line():
    pose = pose_after_constant_twist((1.0, 2.0, math.pi / 6), (2.0, 0.0, 0.0), 3.0)
    assert_pose_close(pose, (1.0 + 6.0 * math.cos(math.pi / 6),
                             2.0 + 6.0 * math.sin(math.pi / 6), math.pi / 6))


def test_tiny_turn_rate_loses_no_precision_against_the_straight_line_limit():
    # Both sides of the small-angle switch agree with the arc to rounding level.
    # 1 - cos(d) is written 2 sin^2(d/2): the naive form cancels to 0 for tiny d.
    for omega in (1e-12, 0.99e-5, 1.01e-5, 1e-3):
        pose = pose_after_constant_twist((0.0, 0.0, 0.0), (1.0, 0.0, omega), 10.0)
        d = omega * 10.0
        expected = (math.sin(d) / omega, 2.0 * math.sin(d / 2.0) ** 2 / omega, d)
        assert_pose_close(pose, expected, tolerance=1e-12)


def exact_arc_coefficients(d):
    """
    Return sin(d)/d and (1 - cos d)/d of the float ``d`` to far beyond double precision.

    Their power series summed in exact rational arithmetic, 12 terms: for |d| < 1e-3 the
    first term left out is below 1e-70.
    """
    d = Fraction(d)
    a = sum(Fraction((-1) ** k, math.factorial(2 * k + 1)) * d ** (2 * k) for k in range(12))
    b = sum(Fraction((-1) ** k, math.factorial(2 * k + 2)) * d ** (2 * k + 1)
            for k in range(12))
    return a, b


@pytest.mark.parametrize('d', [9.99e-5, -7.3e-5, 3e-5, 1e-6, 1e-9, 1.01e-4, 5e-4])
def test_arc_coefficients_are_correctly_rounded_on_both_sides_of_the_series_switch(d):
    # Within one unit in the last place of the exact values: at d = 1e-4 the third-order
    # term of (1 - cos d)/d is 4e-14, a billion ulps of its 5e-5, so its sign and size count.
    a, b = arc_coefficients(d)
    exact_a, exact_b = exact_arc_coefficients(d)
    assert abs(Fraction(a) - exact_a) <= Fraction(math.ulp(float(exact_a)))
    assert abs(Fraction(b) - exact_b) <= Fraction(math.ulp(float(exact_b)))


def test_a_tiny_turn_bends_the_path_by_the_exact_amount():
    # 1 m/s for 10 s at 9.9e-6 rad/s: d = 9.9e-5 rad, on the series side. The lateral offset
    # is 10 (1 - cos d)/d = d*5 - d^3*10/24 ... [m]; its third-order part, 4e-13 m, is
    # checked to 1e-18 m.
    omega, duration = 9.9e-6, 10.0
    pose = pose_after_constant_twist((0.0, 0.0, 0.0), (1.0, 0.0, omega), duration)
    exact_a, exact_b = exact_arc_coefficients(omega * duration)
    assert pose[0] == pytest.approx(float(duration * exact_a), abs=1e-15)
    assert pose[1] == pytest.approx(float(duration * exact_b), abs=1e-18)
    assert pose[2] == omega * duration


def test_full_circle_returns_to_the_start():
    omega = 0.4
    pose = pose_after_constant_twist((2.0, -1.0, 0.3), (0.9, 0.0, omega), 2 * math.pi / omega)
    assert_pose_close(pose, (2.0, -1.0, 0.3), tolerance=1e-12)


def test_global_velocity_moves_linearly_whatever_the_heading():
    pose = pose_after_constant_global_velocity((5.0, 1.0, -math.pi / 8), (2.0, 2.0, 1.0), 3.0)
    assert_pose_close(pose, (11.0, 7.0, -math.pi / 8 + 3.0))


def test_wheel_model_equals_closed_form_differential_drive():
    model = DifferentialDriveKinematics()
    r, half = 0.0975, 0.165
    for right, left in ((7.0, 0.0), (2.0, 1.0), (-4.0, -2.0), (3.0, -3.0)):
        vx, vy, w = model.body_velocity(WheelSpeeds(left=left, right=right))
        assert vx == pytest.approx(r * (right + left) / 2)
        assert vy == pytest.approx(0.0, abs=1e-15)
        assert w == pytest.approx(r * (right - left) / (2 * half))
        assert model.twist_from_wheel_speeds(WheelSpeeds(left, right)) == pytest.approx((vx, w))


def test_wheel_rows_follow_siegwart_for_the_p3dx_placement():
    model = DifferentialDriveKinematics()
    half = 0.165
    # right wheel (alpha=-pi/2, beta=pi): r phi_dot = x_dot_R + l theta_dot
    assert model.right_wheel.rolling_row() == pytest.approx([1.0, 0.0, half])
    # left wheel (alpha=pi/2, beta=0): r phi_dot = x_dot_R - l theta_dot
    assert model.left_wheel.rolling_row() == pytest.approx([1.0, 0.0, -half])
    for wheel in (model.right_wheel, model.left_wheel):
        assert wheel.sliding_row() == pytest.approx([0.0, 1.0, 0.0], abs=1e-15)


def test_wheel_rows_follow_siegwart_for_a_general_placement():
    # alpha = beta = pi/6, l = 0.2 m: the P3-DX's beta of 0 or pi hides the signs of
    # alpha + beta and l cos(beta); Siegwart (eq. 3.19, 3.20) with alpha + beta = pi/3.
    wheel = FixedStandardWheel(math.pi / 6, math.pi / 6, 0.2)
    assert wheel.rolling_row() == pytest.approx([0.8660254037844386, -0.5, -0.17320508075688773])
    assert wheel.sliding_row() == pytest.approx([0.5, 0.8660254037844386, 0.1])
    with pytest.raises(dataclasses.FrozenInstanceError):
        wheel.distance_m = 0.3


def test_the_constraint_matrix_is_rolling_rows_then_one_sliding_row_as_a_copy():
    model = DifferentialDriveKinematics()
    matrix = model.constraint_matrix
    np.testing.assert_allclose(matrix, [[1.0, 0.0, 0.165], [1.0, 0.0, -0.165], [0.0, 1.0, 0.0]],
                               atol=1e-15)
    matrix[0, 0] = 5.0
    assert model.constraint_matrix[0, 0] == 1.0


def test_inverse_after_forward_kinematics_is_the_identity():
    model = DifferentialDriveKinematics()
    for theta in (-3.0, -0.4, 0.0, 1.2, math.pi):
        for right, left in ((7.0, 0.0), (-4.0, -2.0), (1.5, 6.0)):
            wheels = WheelSpeeds(left=left, right=right)
            global_velocity = model.global_velocity(theta, wheels)
            inverse = model.wheel_speeds_for_global_velocity(theta, global_velocity)
            assert isinstance(inverse, WheelSpeeds)
            assert (inverse.left, inverse.right) == pytest.approx((left, right))
    wheels = model.wheel_speeds_from_twist(*model.twist_from_wheel_speeds(WheelSpeeds(1.0, 2.0)))
    assert (wheels.left, wheels.right) == pytest.approx((1.0, 2.0))


def test_global_velocity_rotates_body_velocity_by_the_heading():
    model = DifferentialDriveKinematics()
    v = 0.0975 * 5.0
    assert model.global_velocity(math.pi / 2, WheelSpeeds(5.0, 5.0)) == pytest.approx(
        [0.0, v, 0.0], abs=1e-15)


@pytest.mark.parametrize('field', ['wheel_radius_m', 'wheel_separation_m',
                                   'max_wheel_speed_rad_s'])
@pytest.mark.parametrize('value', [0.0, -1.0, float('nan'), float('inf')])
def test_geometry_refuses_non_positive_or_non_finite_values(field, value):
    with pytest.raises(InputError, match=field):
        DifferentialDriveGeometry(**{field: value})


def test_p3dx_top_speed_is_about_1_2_m_s():
    assert DifferentialDriveGeometry().max_linear_speed_m_s == pytest.approx(1.2, abs=0.005)


def test_wheel_speeds_are_left_then_right_by_name_and_by_position():
    # A turn to the left (omega > 0) on the spot: the right wheel forward, the left back,
    # r phi_dot = v +- l omega with r = 0.0975 m, l = 0.165 m.
    wheels = DifferentialDriveKinematics().wheel_speeds_from_twist(0.0, 1.0)
    assert wheels.right == pytest.approx(0.165 / 0.0975)
    assert wheels.left == pytest.approx(-0.165 / 0.0975)
    assert wheels == WheelSpeeds(wheels.left, wheels.right) == tuple(wheels)
    assert WheelSpeeds(1.0, 2.0) == WheelSpeeds(left=1.0, right=2.0)
