"""The closed-loop ideal twin: the controller driving the exact kinematic model."""

import math

from p3dx_kinematics.control.ideal_twin import ClosedLoopTwin
from p3dx_kinematics.control.polar_control import PolarController, simulate_kinematic
import pytest

START = (0.0, 0.0, -math.pi)
GOAL = (40.0, 40.0, math.pi / 2)
PERIOD_S = 0.02


def run_twin(goal=GOAL, start=START, start_time_s=3.0, limit_s=200.0):
    """Drive a twin at 50 Hz from ``start_time_s`` until it is done; return it."""
    twin = ClosedLoopTwin(PolarController(goal), start, start_time_s)
    for step in range(int(limit_s / PERIOD_S)):
        twin.control(start_time_s + step * PERIOD_S)
        if twin.done:
            break
    return twin


def test_twin_reaches_the_goal_within_the_tolerances_and_stays_there():
    twin = run_twin()
    assert twin.done
    x, y, theta = twin.pose_at(twin.done_time_s)
    assert math.hypot(x - GOAL[0], y - GOAL[1]) < 0.05
    assert abs(math.remainder(theta - GOAL[2], 2 * math.pi)) < math.radians(2.0)
    # Done: at rest, later control calls change nothing.
    assert twin.control(twin.done_time_s + 1.0) is None
    assert list(twin.pose_at(twin.done_time_s + 10.0)) == pytest.approx([x, y, theta])
    assert list(twin.body_velocity_at(twin.done_time_s + 10.0)) == [0.0, 0.0, 0.0]


def test_twin_follows_the_same_arcs_as_the_kinematic_closed_loop_simulation():
    """simulate_kinematic integrates each held command with pose_after_constant_twist."""
    twin = run_twin(start_time_s=0.0)
    reference = simulate_kinematic(PolarController(GOAL), START, 1.0 / PERIOD_S)
    assert reference.reached
    assert twin.done_time_s - 0.0 == pytest.approx(reference.time_to_goal_s, abs=1e-9)
    for time_s, pose in zip(reference.times_s[::250], reference.poses[::250]):
        x, y, theta = twin.pose_at(time_s)
        assert [x, y] == pytest.approx(list(pose[:2]), abs=1e-9)
        assert math.remainder(theta - pose[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize('goal, start', [
    ((3.0, 2.0, 0.0), (1.0, 1.0, 0.0)),        # short goal
    ((-5.0, 0.0, 0.0), (0.0, 0.0, 0.0)),       # behind the robot
    ((0.0, 4.0, math.pi), (0.0, 0.0, 0.0)),    # beside, reversed heading
])
def test_twin_reaches_short_and_awkward_goals(goal, start):
    twin = run_twin(goal=goal, start=start, start_time_s=0.0, limit_s=120.0)
    assert twin.done
    x, y, _ = twin.pose_at(twin.done_time_s)
    assert math.hypot(x - goal[0], y - goal[1]) < 0.05


def test_a_twin_that_arrived_drives_on_to_a_new_goal():
    twin = run_twin(goal=(1.0, 0.0, 0.0), start=(0.0, 0.0, 0.0), start_time_s=0.0)
    arrived_s = twin.done_time_s
    new_goal = (1.0, 1.0, math.pi / 2)
    twin.drive_to_new_goal(PolarController(new_goal))
    assert not twin.done
    time_s = arrived_s
    while not twin.done and time_s < arrived_s + 100.0:
        time_s += PERIOD_S
        twin.control(time_s)
    x, y, theta = twin.pose_at(twin.done_time_s)
    assert twin.done_time_s > arrived_s
    assert math.hypot(x - 1.0, y - 1.0) < 0.05
    assert abs(math.remainder(theta - math.pi / 2, 2 * math.pi)) < math.radians(2.0)
