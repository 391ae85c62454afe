"""Specification of the pymunk P3-DX model (p3dx_sim.physics.pymunk_model), without ROS."""

import math

import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.command_history import CommandHistory
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.kinematics.wheel_model import WheelSpeeds
from p3dx_sim.physics.pymunk_model import P3dxPhysicalParameters, P3dxPhysics
import pytest

R = 0.0975
L = 0.165
TABLE_1 = ((7.0, 0.0, 8.0), (2.0, 1.0, 10.0), (6.0, 2.0, 10.0), (-4.0, -2.0, 10.0))


def run_table_1(physics):
    """Drive the assignment's Table 1 (right, left, duration) open loop; return the exact pose."""
    history = CommandHistory(physics.pose)
    time_s = 0.0
    for right, left, duration in TABLE_1:
        history.set_wheel_speeds(time_s, WheelSpeeds(left=left, right=right))
        physics.set_wheel_targets(left, right)
        physics.advance(duration)
        time_s += duration
    assert physics.time_s == pytest.approx(time_s)
    return history.pose_at(time_s)


def pose_error(physics, exact):
    """Return (position error [m], heading error [rad]) of the simulated pose."""
    pose = physics.pose
    heading = math.remainder(pose[2] - exact[2], 2.0 * math.pi)
    return float(np.hypot(*(pose[:2] - exact[:2]))), abs(heading)


def test_straight_driving_moves_v_times_t_minus_the_acceleration_lag():
    physics = P3dxPhysics()
    physics.set_wheel_targets(5.0, 5.0)
    physics.advance(5.0)
    v = 5.0 * R
    speed, yaw_rate = physics.body_twist
    assert speed == pytest.approx(v, rel=1e-3)  # steady state: 0.03 % below, tyre slip
    assert yaw_rate == pytest.approx(0.0, abs=1e-12)
    # Ramp at ~1 m/s^2 to v, then cruise: v T - v^2 / (2 a).
    expected = v * 5.0 - v * v / (2.0 * 0.95)
    assert physics.pose[0] == pytest.approx(expected, abs=0.01)
    assert physics.pose[1] == pytest.approx(0.0, abs=1e-12)


def test_acceleration_is_limited_to_about_one_m_s2():
    physics = P3dxPhysics()
    physics.set_wheel_targets(12.3, 12.3)
    physics.advance(0.5)
    acceleration = physics.body_twist[0] / 0.5
    assert 0.85 < acceleration <= 1.0
    assert physics.motor_torques[0] == pytest.approx(physics.constants.max_motor_torque)


def test_turning_in_place_keeps_the_position():
    physics = P3dxPhysics(initial_pose=(1.0, 2.0, 0.5))
    physics.set_wheel_targets(-5.0, 5.0)
    physics.advance(6.0)
    assert physics.body_twist[1] == pytest.approx(10.0 * R / (2.0 * L), rel=1e-3)
    assert np.hypot(physics.pose[0] - 1.0, physics.pose[1] - 2.0) < 1e-3


def test_wheel_speed_saturates_at_max_wheel_speed():
    physics = P3dxPhysics(DifferentialDriveGeometry(max_wheel_speed_rad_s=10.0))
    physics.set_wheel_targets(100.0, -100.0)
    assert physics.wheel_targets == (10.0, -10.0)
    physics.set_wheel_targets(100.0, 100.0)
    physics.advance(3.0)
    left, right = physics.wheel_speeds
    assert max(abs(left), abs(right)) <= 10.0 + 1e-9
    assert physics.body_twist[0] == pytest.approx(10.0 * R, rel=1e-3)


def test_robot_at_rest_does_not_drift_with_zero_commands():
    physics = P3dxPhysics(initial_pose=(0.3, -0.2, 1.0))
    physics.advance(10.0)
    assert list(physics.pose) == [0.3, -0.2, 1.0]
    physics.set_wheel_targets(6.0, 4.0)
    physics.advance(2.0)
    physics.set_wheel_targets(0.0, 0.0)
    physics.advance(3.0)
    stopped = physics.pose
    physics.advance(10.0)
    assert np.max(np.abs(physics.pose - stopped)) < 1e-6
    assert np.max(np.abs(physics.body_velocity)) < 1e-6


def test_non_finite_targets_are_refused_and_the_previous_ones_kept():
    physics = P3dxPhysics()
    physics.set_wheel_targets(1.0, 2.0)
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError):
            physics.set_wheel_targets(bad, 0.0)
        with pytest.raises(ValueError):
            physics.set_wheel_targets(0.0, bad)
    assert physics.wheel_targets == (1.0, 2.0)


def test_same_commands_give_the_same_trajectory():
    first, second = P3dxPhysics(), P3dxPhysics()
    run_table_1(first)
    run_table_1(second)
    assert list(first.pose) == list(second.pose)
    assert first.wheel_angles == second.wheel_angles


def test_reset_returns_to_the_initial_pose_at_time_zero():
    physics = P3dxPhysics(initial_pose=(1.0, 1.0, -math.pi / 2.0))
    physics.set_wheel_targets(3.0, 4.0)
    physics.advance(2.0)
    physics.reset()
    assert physics.time_s == 0.0 and physics.step_count == 0
    assert list(physics.pose) == [1.0, 1.0, -math.pi / 2.0]
    assert physics.wheel_targets == (0.0, 0.0) and physics.wheel_angles == (0.0, 0.0)
    physics.reset((5.0, 0.0, 0.0))
    assert list(physics.pose) == [5.0, 0.0, 0.0]


def test_steady_circle_follows_the_kinematics_within_one_percent():
    physics = P3dxPhysics()
    physics.set_wheel_targets(4.0, 8.0)
    physics.advance(10.0)
    v, omega = physics.body_twist
    assert v == pytest.approx(6.0 * R, rel=0.01)
    assert omega == pytest.approx(4.0 * R / (2.0 * L), rel=0.01)
    # The centripetal force needs a small side slip, as a real tyre does: not zero.
    assert 1e-5 < abs(physics.body_velocity[1]) < 0.01


def test_stiff_tyres_stay_stable_at_a_coarse_step():
    stiff = P3dxPhysicalParameters(slip_stiffness_n_s_m=1e7, cornering_stiffness_n_s_m=1e7)
    physics = P3dxPhysics(step_size_s=0.05, parameters=stiff)
    physics.set_wheel_targets(12.3, -12.3)
    physics.advance(3.0)
    physics.set_wheel_targets(12.3, 12.3)
    physics.advance(3.0)
    assert physics.body_twist[0] == pytest.approx(12.3 * R, rel=1e-3)
    assert abs(physics.body_twist[1]) < 1e-6


def test_low_friction_floor_makes_the_wheels_spin_and_the_robot_slip():
    icy = P3dxPhysics(parameters=P3dxPhysicalParameters(friction_coefficient=0.05))
    icy.set_wheel_targets(12.3, 12.3)
    icy.advance(0.5)
    left, _ = icy.wheel_speeds
    # The motors spin the wheels up faster than the ground speed: wheel spin.
    assert left * R > 1.5 * icy.body_twist[0]
    # A fast tight turn slides outwards on a slippery floor.
    icy.set_wheel_targets(0.0, 12.3)
    icy.advance(3.0)
    assert abs(icy.body_velocity[1]) > 0.01


def test_table_1_open_loop_error_is_bounded_and_not_zero():
    """
    The Table-1 profile through the physics vs the exact kinematic pose.

    Measured at the default step: 0.173 m and 0.253 rad after 38 s (path 11 m). The error is
    the acceleration lag at the four speed steps (each step costs the wheel (r dphi)^2/(2a)
    of travel, up to 0.47 m for the -10 rad/s step of the right wheel at 1 m/s^2); steady
    tyre slip adds less than 1 mm/s. Bound: 0.25 m and 0.35 rad, 1.4x the measurement.
    """
    physics = P3dxPhysics()
    exact = run_table_1(physics)
    position_error, heading_error = pose_error(physics, exact)
    assert 0.05 < position_error < 0.25
    assert 0.05 < heading_error < 0.35


def test_table_1_error_comes_from_the_acceleration_limit():
    errors = []
    for acceleration in (1.0, 10.0):
        # mu = 5 so that the tyres can transmit 10 m/s^2 without spinning.
        parameters = P3dxPhysicalParameters(max_acceleration_m_s2=acceleration,
                                            friction_coefficient=5.0)
        physics = P3dxPhysics(parameters=parameters)
        errors.append(pose_error(physics, run_table_1(physics)))
    # Ten times the acceleration: the lag, and so the error, shrinks several fold
    # (measured 27x in position, 5x in heading).
    assert errors[1][0] < errors[0][0] / 10.0
    assert errors[1][1] < errors[0][1] / 4.0
    assert errors[1][0] > 0.0


def test_result_converges_with_the_step_size():
    finals = []
    for step in (0.005, 0.02):
        physics = P3dxPhysics(step_size_s=step)
        run_table_1(physics)
        finals.append(physics.pose)
    assert np.hypot(*(finals[0][:2] - finals[1][:2])) < 0.01


@pytest.mark.parametrize('kwargs', [
    {'step_size_s': 0.0}, {'step_size_s': -0.01}, {'step_size_s': math.nan},
    {'initial_pose': (0.0, math.inf, 0.0)}, {'initial_pose': (0.0, 0.0)},
])
def test_invalid_set_up_raises_input_error(kwargs):
    with pytest.raises(InputError):
        P3dxPhysics(**kwargs)


def test_an_invalid_geometry_is_refused_before_it_reaches_the_physics():
    with pytest.raises(InputError):
        DifferentialDriveGeometry(wheel_radius_m=-0.1)


@pytest.mark.parametrize('field, value', [
    ('mass_kg', 0.0), ('mass_kg', math.nan), ('friction_coefficient', -1.0),
    ('caster_load_share', 1.0), ('rolling_resistance', -0.1), ('max_acceleration_m_s2', 0.0),
])
def test_invalid_physical_parameters_raise_input_error(field, value):
    with pytest.raises(InputError, match=field):
        P3dxPhysicalParameters(**{field: value})
