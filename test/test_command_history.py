"""The exact model under piecewise-constant commands: closed form, no drift."""

import math

import numpy as np
from p3dx_kinematics.kinematics.command_history import CommandHistory
from p3dx_kinematics.kinematics.wheel_model import WheelSpeeds
import pytest
from reference_kinematics import arc_end_pose, HALF_AXLE_M, integrate_rk4, WHEEL_RADIUS_M


TABLE_1 = [(7.0, 0.0, 8.0), (2.0, 1.0, 10.0), (6.0, 2.0, 10.0), (-4.0, -2.0, 10.0)]


def table_1_history(start_time_s=0.0):
    history = CommandHistory((0.0, 0.0, 0.0), start_time_s)
    t = start_time_s
    for right, left, duration in TABLE_1:
        history.set_wheel_speeds(t, WheelSpeeds(left=left, right=right))
        t += duration
    history.set_wheel_speeds(t, WheelSpeeds(0.0, 0.0))
    return history


# Table 1 from [0, 0, 0] with r 0.0975 m, l 0.165 m: worked out arc by arc in closed form
# (test/reference_kinematics.py) and checked by an RK4 integration of the unicycle at 1 ms
# steps, which agrees to 2e-11 (the literal has 8 decimals: within 4e-9).
TABLE_1_END_POSE = [0.49625377, -0.49919418, 0.27634968]


def unicycle_rk4(pose, segments, step_s):
    """Integrate the unicycle through (right, left, duration) segments with RK4 steps."""
    state = np.asarray(pose, dtype=float)
    for right, left, duration in segments:
        v = WHEEL_RADIUS_M * (right + left) / 2.0
        omega = WHEEL_RADIUS_M * (right - left) / (2.0 * HALF_AXLE_M)
        state = integrate_rk4(state, (v, 0.0, omega), duration, round(duration / step_s))
    return state


def test_table_1_end_pose_is_the_worked_out_literal():
    end = table_1_history().pose_at(38.0)
    assert end == pytest.approx(TABLE_1_END_POSE, abs=5e-9)


def test_table_1_agrees_with_a_fine_numerical_integration_at_every_switch():
    history = table_1_history()
    elapsed = 0.0
    for count in range(1, len(TABLE_1) + 1):
        elapsed += TABLE_1[count - 1][2]
        expected = unicycle_rk4((0.0, 0.0, 0.0), TABLE_1[:count], 0.01)
        pose = history.pose_at(elapsed)
        assert pose[:2] == pytest.approx(expected[:2], abs=1e-9)
        assert math.remainder(pose[2] - expected[2], 2 * math.pi) == pytest.approx(0, abs=1e-9)


def test_an_arc_from_a_moved_start_is_the_closed_form_circle():
    history = CommandHistory((0.5, -1.0, 2.0), start_time_s=1.0)
    history.set_wheel_speeds(1.0, WheelSpeeds(left=-3.0, right=5.0))
    expected = arc_end_pose((0.5, -1.0, 2.0), 5.0, -3.0, 2.5)
    assert history.pose_at(3.5) == pytest.approx(expected, abs=1e-12)


def test_pose_is_independent_of_the_query_pattern():
    history = table_1_history(start_time_s=3.0)
    for t in (0.0, 5.5, 12.25, 30.0, 41.0):
        history.pose_at(t)
    direct = table_1_history(start_time_s=3.0).pose_at(41.0)
    assert history.pose_at(41.0) == pytest.approx(direct, abs=0.0)


def test_rest_before_first_command_and_hold_after_last():
    history = CommandHistory((1.0, 2.0, 0.5), start_time_s=10.0)
    assert history.pose_at(0.0) == pytest.approx([1.0, 2.0, 0.5])
    history.set_twist(12.0, 1.0, 0.0)
    assert history.pose_at(11.9) == pytest.approx([1.0, 2.0, 0.5])
    assert history.pose_at(14.0) == pytest.approx(
        [1.0 + 2 * math.cos(0.5), 2.0 + 2 * math.sin(0.5), 0.5])


def test_command_at_same_time_replaces_the_previous_one():
    history = CommandHistory((0.0, 0.0, 0.0))
    history.set_twist(1.0, 5.0, 0.0)
    history.set_twist(1.0, 1.0, 0.0)
    assert history.segment_count == 2
    assert history.pose_at(3.0)[0] == pytest.approx(2.0)


def test_commands_going_back_in_time_are_refused():
    history = CommandHistory((0.0, 0.0, 0.0))
    history.set_twist(0.5, 1.0, 0.0)
    history.set_twist(2.0, 1.0, 0.0)
    with pytest.raises(ValueError, match=r'at t=1.0 s is earlier than the previous one at '
                                         r't=2.0 s'):
        history.set_twist(1.0, 1.0, 0.0)


def test_the_history_starts_at_time_0_by_default_whatever_comes_after():
    history = CommandHistory((0.0, 0.0, 0.0))
    assert history.start_time_s == 0.0
    history.set_twist(1.0, 1.0, 0.0)
    history.set_twist(2.0, 0.0, 0.0)
    assert history.start_time_s == 0.0 and history.segment_count == 3


def test_before_its_start_the_history_is_at_the_initial_pose_even_after_commands():
    history = CommandHistory((1.0, 2.0, 0.5), start_time_s=10.0)
    history.set_twist(12.0, 1.0, 0.3)
    history.set_twist(15.0, 0.0, 0.0)
    assert history.pose_at(3.0) == pytest.approx([1.0, 2.0, 0.5], abs=0.0)


@pytest.mark.parametrize('velocity', [(1.0, 0.0), (1.0, 0.0, 0.0, 0.0)])
def test_a_body_velocity_needs_exactly_three_components(velocity):
    history = CommandHistory((0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='three finite numbers'):
        history.set_body_velocity(1.0, velocity)


def test_non_finite_commands_are_refused():
    history = CommandHistory((0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='finite'):
        history.set_twist(1.0, float('nan'), 0.0)
