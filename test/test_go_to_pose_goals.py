"""Specification of go_to_pose's goals from rviz2 (goal_pose) and its goal_markers."""

import math

from fakes import FakeSimulator, STEP_S
from geometry_msgs.msg import PoseStamped
from p3dx_kinematics.nodes.go_to_pose import GoToPoseNode
from p3dx_kinematics.ros.messages import quaternion_to_yaw, stamp_to_seconds, yaw_to_quaternion
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import make_executor, sim_time_override, spin_until
from visualization_msgs.msg import Marker, MarkerArray

# What rviz2's "2D Goal Pose" tool offers by default: reliable, volatile, depth 5.
RVIZ_GOAL_QOS = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE)
FIRST_GOAL = [5.0, 0.0, 0.0]
NEW_GOAL = (1.0, 1.0, math.pi / 2)


class Viewer(Node):
    """Stands in for rviz2: publishes goal_pose, subscribes to goal_markers."""

    def __init__(self, context):
        super().__init__('viewer', context=context)
        self.goal_pub = self.create_publisher(PoseStamped, 'goal_pose', RVIZ_GOAL_QOS)
        self.markers = []
        self.create_subscription(MarkerArray, 'goal_markers', self.markers.append, 10)

    def send_goal(self, goal, frame_id='odom'):
        msg = PoseStamped()
        msg.header.frame_id = frame_id
        msg.pose.position.x, msg.pose.position.y = goal[0], goal[1]
        msg.pose.orientation = yaw_to_quaternion(goal[2])
        self.goal_pub.publish(msg)


def rig(ros_context, **parameters):
    """Return (node, fake, viewer, executor), the node driving to FIRST_GOAL."""
    fake = FakeSimulator(ros_context)
    overrides = [sim_time_override(), Parameter('goal', value=FIRST_GOAL)]
    overrides += [Parameter(name, value=value) for name, value in parameters.items()]
    node = GoToPoseNode(context=ros_context, parameter_overrides=overrides)
    viewer = Viewer(ros_context)
    executor = make_executor(ros_context, fake, node, viewer)
    # The fake's transient-local goal_pose reader does not match rviz2's volatile writer.
    goal_readers = 1 if parameters.get('accept_goal_pose', True) else 0
    assert spin_until(executor, lambda: fake.count_subscribers('odom') > 0
                      and viewer.goal_pub.get_subscription_count() == goal_readers
                      and node._markers._publisher.get_subscription_count() > 0, 5.0)
    return node, fake, viewer, executor


def step(executor, fake, node, count):
    for _ in range(count):
        if node.finished.done():
            return
        seen = fake.answers
        fake.step()
        spin_until(executor, lambda: fake.answers > seen or node.finished.done(), 1.0)


def finish(executor, fake, node, max_steps=3000):
    step(executor, fake, node, max_steps)
    assert spin_until(executor, lambda: node.finished.done() and fake.infos
                      and fake.infos[-1]['metrics'], 7.0)


def test_a_goal_pose_while_running_becomes_the_goal_and_the_metrics_record_it(ros_context):
    node, fake, viewer, executor = rig(ros_context)
    step(executor, fake, node, 30)
    assert fake.twist[0] > 0.1 and abs(fake.pose[1]) < 1e-6  # driving along x to (5, 0)
    viewer.send_goal(NEW_GOAL)
    assert spin_until(executor, lambda: node._pending_goal is not None, 5.0)
    finish(executor, fake, node)

    assert node.exit_code == 0 and fake.stop_calls == 1
    assert math.hypot(fake.pose[0] - 1.0, fake.pose[1] - 1.0) < 0.05
    assert abs(fake.pose[2] - math.pi / 2) < math.radians(2.0)
    metrics = fake.infos[-1]['metrics']
    assert metrics['goal_reached'] is True
    assert metrics['goal'] == pytest.approx(list(NEW_GOAL))
    # Taken at the 31st sample (t = 0.62 s), 0.60 s after the first one (t = 0.02 s).
    assert len(metrics['goal_changes']) == 1
    assert metrics['goal_changes'][0]['time_s'] == pytest.approx(30 * STEP_S, abs=1e-9)
    assert metrics['goal_changes'][0]['goal'] == pytest.approx(list(NEW_GOAL))
    assert metrics['final_distance_to_goal_m'] < 0.05
    assert metrics['straight_line_bound_s'] is None and metrics['time_to_goal_ratio'] is None
    # The closed-loop twin was given the new goal at the same sample and reached it too.
    assert metrics['twin_goal_reached'] is True
    assert metrics['twin_final_distance_to_goal_m'] < 0.05
    # The latched goal_pose and the title follow the new goal (path_plotter draws them).
    latest = fake.goal_poses[-1]
    assert (latest.pose.position.x, latest.pose.position.y) == (1.0, 1.0)
    assert quaternion_to_yaw(latest.pose.orientation) == pytest.approx(math.pi / 2)
    assert 'goal [1.0, 1.0, 90 deg]' in fake.infos[-1]['title']


def test_a_run_without_a_new_goal_records_no_change(ros_context):
    node, fake, viewer, executor = rig(ros_context, goal=[1.0, 0.5, 0.0])
    finish(executor, fake, node)
    metrics = fake.infos[-1]['metrics']
    assert metrics['goal'] == [1.0, 0.5, 0.0] and metrics['goal_changes'] == []
    # The straight line at the default max_linear_speed, 1.2 m/s.
    assert metrics['straight_line_bound_s'] == pytest.approx(math.hypot(1.0, 0.5) / 1.2)


@pytest.mark.parametrize('frame_id, parameters', [('map', {}),
                                                  ('odom', {'accept_goal_pose': False})])
def test_a_goal_in_another_frame_or_with_accept_goal_pose_false_changes_nothing(
        ros_context, frame_id, parameters):
    node, fake, viewer, executor = rig(ros_context, goal=[1.0, 0.0, 0.0], **parameters)
    step(executor, fake, node, 10)
    viewer.send_goal(NEW_GOAL, frame_id)
    for _ in range(20):
        executor.spin_once(timeout_sec=0.01)
    finish(executor, fake, node)
    metrics = fake.infos[-1]['metrics']
    assert metrics['goal'] == [1.0, 0.0, 0.0] and metrics['goal_changes'] == []
    assert math.hypot(fake.pose[0] - 1.0, fake.pose[1]) < 0.05


def test_a_goal_after_the_run_is_over_is_ignored(ros_context):
    node, fake, viewer, executor = rig(ros_context, goal=[0.5, 0.0, 0.0])
    finish(executor, fake, node)
    viewer.send_goal(NEW_GOAL)
    for _ in range(20):
        executor.spin_once(timeout_sec=0.01)
    assert node._pending_goal is None and node.goal == (0.5, 0.0, 0.0)


def test_goal_markers_show_the_goal_and_the_ideal_twin_at_the_odom_stamp(ros_context):
    node, fake, viewer, executor = rig(ros_context)
    step(executor, fake, node, 20)
    last_s = 20 * STEP_S
    assert spin_until(executor, lambda: any(
        stamp_to_seconds(m.markers[0].header.stamp) == pytest.approx(last_s)
        for m in viewer.markers) and any(
        stamp_to_seconds(m.header.stamp) == pytest.approx(last_s) for m in fake.ideal), 5.0)
    goal, twin, footprint = next(
        m for m in viewer.markers
        if stamp_to_seconds(m.markers[0].header.stamp) == pytest.approx(last_s)).markers
    assert [(m.ns, m.id, m.type) for m in (goal, twin, footprint)] == [
        ('goal', 0, Marker.ARROW), ('ideal_twin', 0, Marker.ARROW),
        ('ideal_twin', 1, Marker.CUBE)]
    assert {m.header.frame_id for m in (goal, twin, footprint)} == {'odom'}
    assert (goal.pose.position.x, goal.pose.position.y) == (5.0, 0.0)
    ideal = next(m for m in fake.ideal if m.header.stamp == twin.header.stamp)
    assert (twin.pose.position.x, twin.pose.position.y) == (
        ideal.pose.pose.position.x, ideal.pose.pose.position.y)
    assert (footprint.scale.x, footprint.scale.y) == (0.455, 0.381)
