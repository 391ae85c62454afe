"""Stamped commands with the real message types: cmd_vel_stamped and teleop's stamped."""

import json

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Twist, TwistStamped
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics
from p3dx_kinematics.nodes.teleop_keyboard import TeleopKeyboardNode
from p3dx_kinematics.ros.qos import LATCHED_QOS
from p3dx_kinematics.teleop.keys import KEY_UP, QueueKeySource
from p3dx_sim.ros.simulator_node import SimulatorNode
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_harness import make_executor, sim_time_override, spin_until
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String


def make_simulator(context, stamped):
    return SimulatorNode(context=context, parameter_overrides=[
        Parameter('real_time_factor', value=0.0), Parameter('autostart', value=False),
        Parameter('cmd_vel_stamped', value=stamped)])


def subscription_types(node, topic):
    return {info.topic_type for info in node.get_subscriptions_info_by_topic(topic)}


def expected_wheel_targets(linear_m_s, angular_rad_s):
    """Return (left, right) [rad/s] of a twist, from the kinematics (r phi = v -+ l omega)."""
    wheels = DifferentialDriveKinematics(DifferentialDriveGeometry()) \
        .wheel_speeds_from_twist(linear_m_s, angular_rad_s)
    return wheels.left, wheels.right


@pytest.mark.parametrize('stamped, taken', [(True, TwistStamped), (False, Twist)])
def test_the_simulator_takes_the_command_type_that_cmd_vel_stamped_says(
        ros_context, stamped, taken):
    simulator = make_simulator(ros_context, stamped)
    commander = Node('commander', context=ros_context)
    configs = []
    commander.create_subscription(String, 'p3dx_sim/config',
                                  lambda msg: configs.append(json.loads(msg.data)), LATCHED_QOS)
    publisher = commander.create_publisher(taken, 'cmd_vel', 10)
    executor = make_executor(ros_context, simulator, commander)
    assert spin_until(executor, lambda: publisher.get_subscription_count() == 1 and configs)
    assert configs[-1]['cmd_vel_stamped'] is stamped
    assert subscription_types(commander, '/cmd_vel') == {
        f'geometry_msgs/msg/{taken.__name__}'}
    command = taken()
    twist = command.twist if stamped else command
    twist.linear.x, twist.angular.z = 0.6, -0.4
    publisher.publish(command)
    assert spin_until(executor, lambda: simulator.physics.wheel_targets != (0.0, 0.0))
    assert simulator.physics.wheel_targets == pytest.approx(expected_wheel_targets(0.6, -0.4),
                                                            abs=1e-12)


def test_a_stamped_simulator_beside_a_twist_publisher_in_one_process_says_what_to_do(
        ros_context):
    # One DDS participant keeps one type per topic: p3dx_demo's teleop publishes Twist.
    Node('teleop_like', context=ros_context).create_publisher(Twist, 'cmd_vel', 10)
    with pytest.raises(InputError, match=r'^parameter cmd_vel_stamped true: this process '
                                         r'already has cmd_vel as geometry_msgs/Twist .*'
                                         r'give teleop_keyboard the same stamped$'):
        make_simulator(ros_context, True)


def test_teleop_keyboard_stamped_publishes_twist_stamped_at_sim_time_in_frame_id(ros_context):
    keys = QueueKeySource()
    teleop = TeleopKeyboardNode(key_source=keys, context=ros_context, parameter_overrides=[
        sim_time_override(), Parameter('stamped', value=True),
        Parameter('frame_id', value='base_link'), Parameter('speed', value=0.5)])
    listener = Node('listener', context=ros_context)
    received = []
    listener.create_subscription(TwistStamped, 'cmd_vel', received.append, 10)
    clock = listener.create_publisher(Clock, '/clock', 10)
    executor = make_executor(ros_context, teleop, listener)

    def at_sim_time():
        clock.publish(Clock(clock=Time(sec=7, nanosec=250)))
        return teleop.get_clock().now().nanoseconds == 7_000_000_250
    assert spin_until(executor, at_sim_time)
    assert subscription_types(listener, '/cmd_vel') == {'geometry_msgs/msg/TwistStamped'}
    keys.push(KEY_UP)
    assert spin_until(executor, lambda: received)
    command = received[0]
    assert (command.twist.linear.x, command.twist.angular.z) == (0.5, 0.0)
    assert command.header.frame_id == 'base_link'
    assert (command.header.stamp.sec, command.header.stamp.nanosec) == (7, 250)


def test_teleop_keyboard_publishes_plain_twist_by_default(ros_context):
    teleop = TeleopKeyboardNode(context=ros_context, parameter_overrides=[sim_time_override()])
    assert teleop.get_parameter('stamped').value is False
    assert {info.topic_type for info in teleop.get_publishers_info_by_topic('/cmd_vel')} == {
        'geometry_msgs/msg/Twist'}


def test_the_bag_of_a_stamped_run_holds_the_twist_stamped_commands(ros_context, tmp_path):
    from bag_reading import metadata_counts, MISSING_BAG_TOOLS, read_bag
    if MISSING_BAG_TOOLS:
        pytest.skip(f'no {", ".join(MISSING_BAG_TOOLS)} (pip packages, requirements.txt)')
    from p3dx_kinematics.nodes.path_plotter import PathPlotterNode

    simulator = SimulatorNode(context=ros_context, parameter_overrides=[
        Parameter('real_time_factor', value=1.0), Parameter('cmd_vel_stamped', value=True),
        Parameter('cmd_timeout', value=0.0)])
    plotter = PathPlotterNode(context=ros_context, parameter_overrides=[
        sim_time_override(), Parameter('scenario', value='teleop'),
        Parameter('results_dir', value=str(tmp_path)), Parameter('show', value=False)])
    commander = Node('commander', context=ros_context)
    publisher = commander.create_publisher(TwistStamped, 'cmd_vel', 10)
    executor = make_executor(ros_context, simulator, plotter, commander)
    # path_plotter subscribes cmd_vel once the simulator's config says its type.
    assert spin_until(executor, lambda: publisher.get_subscription_count() == 2)
    command = TwistStamped()
    command.header.frame_id = 'base_link'
    command.twist.linear.x = 0.3
    publisher.publish(command)
    assert spin_until(executor, lambda: len(plotter.recording_snapshot().sim) > 10)
    simulator.stop_run()
    assert spin_until(executor, lambda: plotter.saved_runs)
    bag = plotter.saved_runs[-1].folder / 'bag'
    assert metadata_counts(bag)['/cmd_vel'] == 1
    messages = read_bag(bag)[2]
    recorded = [m for m in messages if m.topic == '/cmd_vel']
    assert recorded[0].type_name == 'geometry_msgs/msg/TwistStamped'
    assert recorded[0].ros.twist.linear.x == 0.3
    assert recorded[0].ros.header.frame_id == 'base_link'
