"""The limits of a pose and of a motion: what the numbers carry, one line for what they do not."""

import math

from p3dx_kinematics.control.polar_control import parse_goal
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.limits import check_pose, MAX_ANGLE_RAD, MAX_COORDINATE_M, \
    MAX_DURATION_S, MAX_SPEED_M_S, MAX_TURN_RATE_RAD_S, pose_problem
from p3dx_kinematics.kinematics.motion_sequence import Motion, solve_motions
import pytest


def test_a_pose_at_the_limits_is_taken_and_one_beyond_is_refused_naming_the_number():
    assert check_pose([MAX_COORDINATE_M, -MAX_COORDINATE_M, MAX_ANGLE_RAD]) == (
        1e6, -1e6, 1e6)
    assert pose_problem([0.0, math.nextafter(MAX_COORDINATE_M, math.inf), 0.0], 'goal') \
        .startswith('goal y = 1e+06 m is beyond ±1e+06 m')
    with pytest.raises(InputError, match=r'^start theta = -2e\+06 rad is beyond ±1e\+06 rad'):
        check_pose([0.0, 0.0, -2e6], 'start')
    assert 'finite' in pose_problem([math.nan, 0.0, 0.0])
    assert 'three numbers' in pose_problem([1.0, 2.0])


def test_a_goal_far_beyond_is_refused_before_any_distance_to_it_overflows():
    with pytest.raises(InputError, match=r'goal x = 1e\+308 m is beyond'):
        parse_goal([1e308, 1e308, 0.0], source='goal')
    assert parse_goal(['1e6', '-1e6', '3*pi']) == (1e6, -1e6, pytest.approx(math.pi))


@pytest.mark.parametrize('velocity, duration, fragment', [
    ((1e308, 0.0, 0.0), 1.0, 'x_dot_R = 1e+308 m/s'),
    ((0.0, -2e3, 0.0), 1.0, 'y_dot_R = -2000 m/s'),
    ((0.0, 0.0, 1.5e3), 1.0, 'theta_dot = 1500 rad/s'),
    ((1.0, 0.0, 0.0), 2e6, 'duration = 2e+06 s'),
])
def test_a_motion_beyond_the_limits_is_refused(velocity, duration, fragment):
    with pytest.raises(InputError, match=fragment.replace('+', r'\+')):
        Motion('R', velocity, duration)


def test_the_largest_motion_still_gives_a_finite_exact_and_euler_pose():
    motion = Motion('R', (MAX_SPEED_M_S, MAX_SPEED_M_S, MAX_TURN_RATE_RAD_S), MAX_DURATION_S)
    straight = Motion('I', (MAX_SPEED_M_S, -MAX_SPEED_M_S, 0.0), MAX_DURATION_S)
    for method in ('exact', 'euler'):
        end = solve_motions((MAX_COORDINATE_M, 0.0, 0.0), [motion, straight], method)[-1]
        assert all(math.isfinite(value) for value in end.end_pose)
    # The straight motion alone goes exactly v t further.
    end = solve_motions((0.0, 0.0, 0.0), [straight])[-1].end_pose
    assert list(end) == [1e9, -1e9, 0.0]
