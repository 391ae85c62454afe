"""The exact model under piecewise-constant commands: closed form, no drift."""

import math

from p3dx_kinematics.command_history import CommandHistory
from p3dx_kinematics.se2 import pose_after_constant_twist
from p3dx_kinematics.wheel_model import DifferentialDriveKinematics
import pytest


TABLE_1 = [(7.0, 0.0, 8.0), (2.0, 1.0, 10.0), (6.0, 2.0, 10.0), (-4.0, -2.0, 10.0)]


def table_1_history(start_time_s=0.0):
    history = CommandHistory((0.0, 0.0, 0.0), start_time_s)
    t = start_time_s
    for right, left, duration in TABLE_1:
        history.set_wheel_speeds(t, right, left)
        t += duration
    history.set_wheel_speeds(t, 0.0, 0.0)
    return history


def composed_small_steps(step_s):
    """Compose many small exact steps through Table 1, independently of CommandHistory."""
    model = DifferentialDriveKinematics()
    pose = (0.0, 0.0, 0.0)
    for right, left, duration in TABLE_1:
        velocity = model.body_velocity(right, left)
        for _ in range(round(duration / step_s)):
            pose = pose_after_constant_twist(pose, velocity, step_s)
    return pose


def test_table_1_end_pose_equals_composition_of_small_steps():
    end = table_1_history().pose_at(38.0)
    expected = composed_small_steps(0.01)
    assert end == pytest.approx(expected, abs=1e-9)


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
    history.set_twist(2.0, 1.0, 0.0)
    with pytest.raises(ValueError, match='earlier'):
        history.set_twist(1.0, 1.0, 0.0)


def test_non_finite_commands_are_refused():
    history = CommandHistory((0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='finite'):
        history.set_twist(1.0, float('nan'), 0.0)
