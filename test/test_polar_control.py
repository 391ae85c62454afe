"""Specification of the polar-coordinate go-to-pose law (p3dx_kinematics.control.polar_control)."""

import dataclasses
import math

from p3dx_kinematics.control.polar_control import (
    DEFAULT_GAINS, goal_is_behind, MODE_APPROACH, MODE_DONE, MODE_TURN, parse_goal,
    polar_coordinates, PolarController, PolarGains, simulate_kinematic, TwistLimits)
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics
import pytest

GOAL_TOLERANCE_M = 0.05
HEADING_TOLERANCE_RAD = math.radians(2.0)


def test_polar_coordinates_match_a_hand_calculation():
    # Robot at (1, 1) facing +y, goal at (4, 5) with heading 0: bearing atan2(4, 3).
    rho, alpha, beta = polar_coordinates((1.0, 1.0, math.pi / 2), (4.0, 5.0, 0.0))
    bearing = math.atan2(4.0, 3.0)
    assert rho == pytest.approx(5.0)
    assert alpha == pytest.approx(bearing - math.pi / 2)
    assert beta == pytest.approx(0.0 - math.pi / 2 - (bearing - math.pi / 2))


def test_beta_sign_matches_the_closed_loop_equation_beta_dot():
    # Siegwart: beta_dot = -k_rho sin(alpha) for v = k_rho rho; check by finite differences.
    pose, goal = (0.0, 0.0, 0.3), (3.0, 2.0, 1.0)
    k_rho, dt = 0.5, 1e-6
    rho, alpha, beta = polar_coordinates(pose, goal)
    v = k_rho * rho
    moved = (pose[0] + v * math.cos(pose[2]) * dt, pose[1] + v * math.sin(pose[2]) * dt, pose[2])
    _, alpha_next, beta_next = polar_coordinates(moved, goal)
    assert (beta_next - beta) / dt == pytest.approx(-k_rho * math.sin(alpha), rel=1e-4)
    assert (alpha_next - alpha) / dt == pytest.approx(k_rho * math.sin(alpha), rel=1e-4)


def test_reverse_coordinates_use_the_heading_turned_by_pi():
    rho, alpha, beta = polar_coordinates((0.0, 0.0, 0.0), (-5.0, 0.0, 0.0), reverse=True)
    assert (rho, alpha, beta) == pytest.approx((5.0, 0.0, 0.0))
    _, alpha_forward, _ = polar_coordinates((0.0, 0.0, 0.0), (-5.0, 0.0, 0.0))
    assert goal_is_behind(alpha_forward)
    assert not goal_is_behind(math.pi / 2) and goal_is_behind(-math.pi / 2)


@pytest.mark.parametrize('gains, fragment', [
    (PolarGains(0.0, 6.0, -1.0), 'k_rho > 0'),
    (PolarGains(1.0, 6.0, 0.01), 'k_beta < 0'),
    (PolarGains(2.0, 1.5, -1.0), 'k_alpha - k_rho > 0'),
    (PolarGains(float('nan'), 6.0, -1.0), 'finite'),
])
def test_gains_violating_local_stability_are_refused(gains, fragment):
    with pytest.raises(InputError, match=fragment):
        gains.check()
    with pytest.raises(InputError):
        PolarController((1.0, 0.0, 0.0), gains)


def test_weak_but_locally_stable_gains_only_warn():
    gains = PolarGains(3.0, 4.0, -2.0)  # 4 - 10/3 - 6/pi < 0
    assert gains.strong_stability_margin() == pytest.approx(4.0 - 10.0 / 3.0 - 6.0 / math.pi)
    assert 'strong stability' in gains.check()
    assert DEFAULT_GAINS.check() is None


def test_saturation_keeps_the_curvature_and_meets_every_limit():
    kinematics = DifferentialDriveKinematics()
    limits = TwistLimits(1.2, 2.0, kinematics)
    for v, w in ((5.0, 1.0), (0.5, 10.0), (-3.0, -4.0), (1.19, 1.5), (0.0, 7.0)):
        sv, sw = limits.saturate(v, w)
        wheels = kinematics.wheel_speeds_from_twist(sv, sw)
        assert abs(sv) <= 1.2 + 1e-12 and abs(sw) <= 2.0 + 1e-12
        assert max(abs(speed) for speed in wheels) <= \
            kinematics.geometry.max_wheel_speed_rad_s + 1e-9
        assert sv * w == pytest.approx(sw * v)  # same omega / v
        assert sv * v >= 0.0 and sw * w >= 0.0
    # (1.19, 1.5) is within the speed limits but not the wheel limit: 1.19 + 0.165 * 1.5.
    factor = limits.saturation_factor(1.19, 1.5)
    assert factor == pytest.approx(1.2 / (1.19 + 0.165 * 1.5), rel=1e-3)
    assert limits.saturate(0.3, 0.5) == (0.3, 0.5)


def test_saturation_uses_the_given_wheel_limit():
    geometry = DifferentialDriveGeometry(max_wheel_speed_rad_s=5.0)
    limits = TwistLimits(10.0, 10.0, DifferentialDriveKinematics(geometry))
    v, w = limits.saturate(2.0, 0.0)
    assert v == pytest.approx(5.0 * geometry.wheel_radius_m)
    assert w == 0.0


def test_goal_behind_is_reached_driving_backwards_the_short_way():
    controller = PolarController((-2.0, 0.0, 0.0))
    first = controller.update((0.0, 0.0, 0.0))
    assert first.reverse and first.linear_m_s < 0.0
    assert first.alpha_rad == pytest.approx(0.0) and first.angular_rad_s == pytest.approx(0.0)
    run = simulate_kinematic(controller, (0.0, 0.0, 0.0))
    assert run.reached
    # Straight backwards: no turning around, path about the distance itself.
    assert run.path_length_m == pytest.approx(2.0, abs=GOAL_TOLERANCE_M)
    assert all(abs(pose[2]) < 1e-9 for pose in run.poses)


def test_reverse_steers_with_recomputed_angles_not_just_negated_speed():
    # Goal behind and to the left: backwards, the rear must swing left (theta decreasing).
    controller = PolarController((-3.0, 1.0, 0.0))
    command = controller.update((0.0, 0.0, 0.0))
    assert command.reverse and command.linear_m_s < 0.0
    _, alpha, beta = polar_coordinates((0.0, 0.0, 0.0), (-3.0, 1.0, 0.0), reverse=True)
    assert command.alpha_rad == pytest.approx(alpha)
    assert command.beta_rad == pytest.approx(beta)
    assert command.angular_rad_s < 0.0
    run = simulate_kinematic(controller, (0.0, 0.0, 0.0))
    assert run.reached and run.path_length_m < 1.15 * math.hypot(3.0, 1.0)


def test_without_reverse_the_robot_turns_around_and_drives_forward():
    controller = PolarController((-2.0, 0.0, 0.0), allow_reverse=False)
    run = simulate_kinematic(controller, (0.0, 0.0, 0.0))
    assert run.reached
    assert all(command.linear_m_s >= 0.0 for command in run.commands)
    assert run.final_distance_m < GOAL_TOLERANCE_M


START_POSES = [(0.0, 0.0, theta) for theta in (0.0, math.pi / 2, math.pi, -math.pi / 2, 2.5)]
GOALS = [
    (3.0, 0.0, 0.0),             # ahead
    (-3.0, 0.5, 0.0),            # behind
    (0.0, 3.0, 0.0),             # beside
    (2.0, -2.0, math.pi),        # diagonal with a heading change
    (0.0, 0.0, 1.5),             # only the heading wrong (or already there)
    (0.01, 0.0, 0.0),            # inside the position tolerance
]


@pytest.mark.parametrize('goal', GOALS)
def test_converges_from_a_grid_of_starts_without_overshoot(goal):
    for start in START_POSES:
        controller = PolarController(goal)
        run = simulate_kinematic(controller, start, 50.0, 120.0)
        assert run.reached, (start, goal)
        assert run.final_distance_m < GOAL_TOLERANCE_M, (start, goal)
        assert abs(run.final_heading_error_rad) < HEADING_TOLERANCE_RAD, (start, goal)
        assert run.overshoot_m < 1e-3, (start, goal)


def test_already_at_the_goal_finishes_at_once():
    controller = PolarController((1.0, 2.0, 0.5))
    command = controller.update((1.0, 2.0, 0.5))
    assert command.done and (command.linear_m_s, command.angular_rad_s) == (0.0, 0.0)


def test_turn_in_place_is_proportional_saturated_and_holds_without_chattering():
    controller = PolarController((0.0, 0.0, 1.0), turn_gain=2.0)
    first = controller.update((0.0, 0.0, 0.0))
    assert first.mode == MODE_TURN and first.linear_m_s == 0.0
    assert first.angular_rad_s == pytest.approx(2.0)  # min(2 * 1.0, max_angular 2.0)
    small = controller.update((0.0, 0.0, 0.9))
    assert small.angular_rad_s == pytest.approx(0.2)
    # Inside the tolerance but still turning: not done until stopped, and no command.
    inside = controller.update((0.0, 0.0, 1.0 - 0.4 * HEADING_TOLERANCE_RAD), 0.0, 0.2)
    assert inside.mode == MODE_TURN and inside.angular_rad_s == 0.0
    done = controller.update((0.0, 0.0, 1.0 - 0.4 * HEADING_TOLERANCE_RAD), 0.0, 0.0)
    assert done.done
    # Jitter around the tolerance boundary does not restart the turn.
    for _ in range(5):
        again = controller.update((0.0, 0.0, 1.0 - 0.9 * HEADING_TOLERANCE_RAD), 0.001, 0.0)
        assert again.mode == MODE_DONE and again.angular_rad_s == 0.0


def test_position_hysteresis_keeps_turning_in_place_near_the_tolerance():
    controller = PolarController((0.0, 0.0, 1.0))
    assert controller.update((0.04, 0.0, 0.0)).mode == MODE_TURN
    assert controller.update((0.07, 0.0, 0.0)).mode == MODE_TURN  # < 2 * tolerance
    assert controller.update((0.2, 0.0, 0.0)).mode == MODE_APPROACH


def test_default_task_meets_the_time_target_on_the_kinematic_model():
    controller = PolarController((40.0, 40.0, math.pi / 2))
    run = simulate_kinematic(controller, (0.0, 0.0, -math.pi))
    bound = math.hypot(40.0, 40.0) / 1.2
    assert run.reached
    assert run.time_to_goal_s <= 1.2 * bound
    assert run.overshoot_m < 1e-3


@pytest.mark.parametrize('values', [
    (1.0, 2.0), (1.0, 2.0, 3.0, 4.0), ('a', 1.0, 2.0), (1.0, float('inf'), 0.0), '123', None])
def test_goal_that_is_not_three_finite_numbers_is_refused(values):
    with pytest.raises(InputError, match='goal'):
        parse_goal(values)


def test_goal_heading_is_wrapped():
    assert parse_goal(['1', '2', str(3 * math.pi / 2)]) == pytest.approx((1, 2, -math.pi / 2))


def test_no_oscillation_once_the_goal_is_reached():
    controller = PolarController((1.0, 0.5, 0.3))
    run = simulate_kinematic(controller, (0.0, 0.0, 0.0))
    assert run.reached
    final = run.poses[-1]
    # Two more seconds at 50 Hz at the final pose: the command stays exactly zero.
    commands = [controller.update(final) for _ in range(100)]
    assert all(c.done and (c.linear_m_s, c.angular_rad_s) == (0.0, 0.0) for c in commands)
    # In the run, the turn-in-place phase never reverses the turning direction twice.
    turning = [c.angular_rad_s for c in run.commands if c.mode == MODE_TURN and c.angular_rad_s]
    sign_changes = sum(1 for a, b in zip(turning, turning[1:]) if a * b < 0)
    assert sign_changes <= 1


@pytest.mark.parametrize('start, goal', [
    ((0.0, 0.0, 0.0), (3.0, 1.0, 0.5)),
    ((0.0, 0.0, 0.0), (-2.0, -1.0, 1.0)),
])
def test_default_gains_converge_on_the_physics_core_without_overshoot(start, goal):
    physics = pytest.importorskip('p3dx_sim.physics.pymunk_model')
    controller = PolarController(goal)
    kinematics = controller.limits.kinematics
    robot = physics.P3dxPhysics(kinematics.geometry, initial_pose=start)
    min_rho, overshoot = math.inf, 0.0
    for _ in range(50 * 30):
        command = controller.update(robot.pose, *robot.body_twist)
        if command.done:
            break
        wheels = kinematics.wheel_speeds_from_twist(command.linear_m_s, command.angular_rad_s)
        robot.set_wheel_targets(wheels.left, wheels.right)
        robot.advance(0.02)
        min_rho = min(min_rho, command.rho_m)
        overshoot = max(overshoot, command.rho_m - min_rho)
    assert command.done
    x, y, theta = robot.pose
    assert math.hypot(goal[0] - x, goal[1] - y) < GOAL_TOLERANCE_M
    assert abs(math.remainder(goal[2] - theta, 2 * math.pi)) < HEADING_TOLERANCE_RAD
    assert overshoot < 0.005


# ---- boundaries and summary figures (found by make mutation) --------------------------

@pytest.mark.parametrize('alpha, behind', [
    (-math.pi / 2, True), (-2.0, True), (-1.3, False), (0.3, False), (math.pi / 2, False),
    (math.pi / 2 + 1e-9, True), (math.pi, True)])
def test_the_goal_is_behind_outside_the_half_open_front_interval(alpha, behind):
    assert goal_is_behind(alpha) is behind


@pytest.mark.parametrize('gains, stable', [
    (PolarGains(0.5, 2.0, -0.5), True), (PolarGains(0.0, 2.0, -0.5), False),
    (PolarGains(-0.5, 2.0, -0.5), False), (PolarGains(0.5, 2.0, 0.0), False),
    (PolarGains(0.5, 0.5, -0.5), False)])
def test_local_stability_holds_exactly_inside_its_strict_inequalities(gains, stable):
    assert (gains.local_stability_problems() == []) is stable


def test_the_strong_stability_warning_follows_the_sign_of_its_margin():
    # margin = k_alpha + 5/3 k_beta - 2/pi k_rho: +0.497 and -0.503 for these.
    assert PolarGains(1.0, 2.8, -1.0).check() is None
    warning = PolarGains(1.0, 1.8, -1.0).check()
    assert 'strong stability' in warning and '-0.503' in warning


@pytest.mark.parametrize('linear, angular', [
    (0.0, 1.0), (1.0, -1.0), (float('nan'), 1.0), ('fast', 1.0)])
def test_twist_limits_must_be_finite_and_positive(linear, angular):
    with pytest.raises(InputError, match='must be a finite number > 0'):
        TwistLimits(linear, angular)


def test_small_positive_twist_limits_are_accepted():
    limits = TwistLimits(0.5, 0.25)
    assert limits.saturate(1.0, 0.0) == pytest.approx((0.5, 0.0))


@pytest.mark.parametrize('option', ['position_tolerance_m', 'heading_tolerance_rad',
                                    'turn_gain'])
@pytest.mark.parametrize('value', [0.0, -0.1, float('nan')])
def test_tolerances_and_turn_gain_must_be_finite_and_positive(option, value):
    with pytest.raises(InputError, match='must be a finite number > 0'):
        PolarController((1.0, 0.0, 0.0), **{option: value})


def test_a_goal_just_behind_is_driven_to_in_reverse_from_the_start():
    # Bearing 93 deg: behind (beyond 90), inside the 5 deg switching hysteresis.
    bearing = math.radians(93.0)
    controller = PolarController((math.cos(bearing), math.sin(bearing), 0.0))
    assert controller.update((0.0, 0.0, 0.0)).reverse is True


def test_the_direction_changes_only_past_the_hysteresis():
    controller = PolarController((1.0, 0.0, 0.0))
    assert controller.update((0.0, 0.0, 0.0)).reverse is False
    # Forward bearing alpha = -theta, hysteresis 5 deg: 94.5 deg keeps forward, 95.5 deg
    # turns to reverse.
    assert controller.update((0.0, 0.0, -math.radians(94.5))).reverse is False
    assert controller.update((0.0, 0.0, -math.radians(95.5))).reverse is True


def test_a_heading_that_drifts_out_of_tolerance_after_done_turns_again():
    controller = PolarController((0.0, 0.0, 0.0))
    assert controller.update((0.0, 0.0, 0.0)).done
    drifted = controller.update((0.0, 0.0, -1.5 * HEADING_TOLERANCE_RAD))
    assert drifted.mode == MODE_TURN and drifted.linear_m_s == 0.0
    assert drifted.angular_rad_s == pytest.approx(2.0 * 1.5 * HEADING_TOLERANCE_RAD)


def test_done_holds_while_the_robot_still_moves_and_only_a_stopped_robot_is_done():
    controller = PolarController((0.0, 0.0, 0.0))
    assert controller.update((0.0, 0.0, 0.0)).done
    # Still turning a little, heading inside the tolerance: done, and no command.
    moving = controller.update((0.0, 0.0, -0.9 * HEADING_TOLERANCE_RAD), 0.0, 0.2)
    assert moving.done and (moving.linear_m_s, moving.angular_rad_s) == (0.0, 0.0)
    # A robot rolling at 0.5 m/s is not stopped: turning in place is not over.
    turning = PolarController((0.0, 0.0, 1.0))
    assert turning.update((0.0, 0.0, 0.0)).mode == MODE_TURN
    assert turning.update((0.0, 0.0, 1.0), 0.5, 0.0).mode == MODE_TURN


def test_turning_in_place_resumes_the_approach_beyond_twice_the_position_tolerance():
    controller = PolarController((0.0, 0.0, 1.0))
    assert controller.update((0.04, 0.0, 0.0)).mode == MODE_TURN
    assert controller.update((0.12, 0.0, 0.0)).mode == MODE_APPROACH  # 0.12 > 2 x 0.05


@pytest.mark.parametrize('value', [
    DEFAULT_GAINS, TwistLimits(),
    PolarController((1.0, 0.0, 0.0)).update((0.0, 0.0, 0.0))])
def test_gains_limits_and_commands_are_read_only(value):
    name = next(iter(vars(value)))
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(value, name, 0.0)


def test_the_summary_figures_are_those_of_the_samples():
    # Goal behind, no reverse: the robot first drives away while it turns, so the distance
    # to the goal rises above its running minimum before it falls.
    controller = PolarController((1.0, 1.0, 0.0), allow_reverse=False)
    run = simulate_kinematic(controller, (2.0, 1.0, 0.0))
    assert run.reached and run.times_s[0] == 0.0 and run.poses[0] == (2.0, 1.0, 0.0)
    rho = [math.hypot(1.0 - x, 1.0 - y) for x, y, _ in run.poses]
    overshoot = max(r - min(rho[:k + 1]) for k, r in enumerate(rho))
    assert overshoot > 0.05
    assert run.overshoot_m == pytest.approx(overshoot, abs=1e-12)
    chords = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(run.poses, run.poses[1:]))
    assert run.path_length_m == pytest.approx(chords, rel=1e-4)


def test_a_run_that_starts_at_the_goal_has_no_path_and_no_overshoot():
    run = simulate_kinematic(PolarController((1.0, 2.0, 0.5)), (1.0, 2.0, 0.5))
    assert run.reached and run.times_s == [0.0] and run.time_to_goal_s == 0.0
    assert (run.path_length_m, run.overshoot_m, run.final_distance_m) == (0.0, 0.0, 0.0)


def test_a_straight_approach_reports_its_path_length_and_no_overshoot():
    run = simulate_kinematic(PolarController((1.0, 0.0, 0.0)), (0.0, 0.0, 0.0))
    assert run.reached and len(run.commands) == len(run.times_s)
    assert run.commands[-1].done and not any(c.done for c in run.commands[:-1])
    final = run.poses[-1]
    assert run.final_distance_m == pytest.approx(math.hypot(1.0 - final[0], final[1]),
                                                 abs=1e-15)
    assert run.final_heading_error_rad == pytest.approx(-final[2], abs=1e-15)
    assert run.path_length_m == pytest.approx(final[0], abs=1e-12)
    assert run.overshoot_m == 0.0
    assert run.time_to_goal_s == run.times_s[-1] == pytest.approx(0.02 * (len(run.poses) - 1))


def test_the_response_time_lags_the_twist_like_a_first_order_system():
    # First period at the start: v commanded = k_rho rho = 2 m/s, held to the wheel limit
    # 12.3 rad/s x 0.0975 m; five sub-steps of 4 ms follow it with the lag
    # v_k = v (1 - (1 - b)^k), b = 1 - exp(-4 ms / 0.2 s), each an exact straight arc.
    run = simulate_kinematic(PolarController((1.0, 0.0, 0.0)), (0.0, 0.0, 0.0),
                             response_time_s=0.2, timeout_s=0.02)
    v = 12.3 * 0.0975
    b = 1.0 - math.exp(-0.004 / 0.2)
    expected_x = sum(0.004 * v * (1.0 - (1.0 - b) ** k) for k in range(1, 6))
    assert run.poses[1] == pytest.approx((expected_x, 0.0, 0.0), abs=1e-15)
    assert run.path_length_m == pytest.approx(expected_x, abs=1e-15)
    assert not run.reached and run.time_to_goal_s == math.inf


def test_goal_takes_the_number_expressions_of_pose_calculator():
    assert parse_goal(['1.5', '-pi/2', '3*pi/4']) == pytest.approx(
        (1.5, -math.pi / 2, 3 * math.pi / 4))
    with pytest.raises(InputError, match='three numbers'):
        parse_goal(['1', 'pj', '0'])
