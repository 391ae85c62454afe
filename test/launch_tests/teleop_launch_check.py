"""
A launch_testing test of teleop.launch.py as the README's "without xterm" route starts it.

``teleop:=false prefix:=''``: the launch starts the simulator, path_plotter and the speed
GUI (offscreen); the active test stands in for the second terminal's teleop_keyboard and
drives the robot on ``cmd_vel``. When the active tests are done, launch_testing ends the
launch with SIGINT to every process, as Ctrl-C in the launch terminal does; the
post-shutdown tests check that each process exited 0 and that path_plotter saved the
teleop run (trajectory PNG and CSV, metrics JSON, no error plot).

Run by test/test_launch_teleop.py through ``launch_test`` in a colcon-built workspace (its
name keeps pytest from collecting it outside that workspace). ``P3DX_TEST_RESULTS_DIR``
names the results directory.
"""

import json
import math
import os
import time
import unittest

from ament_index_python.packages import get_package_share_directory
from geometry_msgs.msg import Twist
from launch import LaunchDescription
from launch.actions import GroupAction, IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch_ros.actions import PushRosNamespace
import launch_testing
import launch_testing.actions
import launch_testing.asserts
from nav_msgs.msg import Odometry
from p3dx_kinematics.ros.qos import LATCHED_QOS
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String

NAMESPACE = 'teleop_launch'
RESULTS = {'teleop_trajectory.png', 'teleop_trajectory.csv', 'teleop_metrics.json', 'bag'}


def generate_test_description():
    """Return teleop.launch.py with teleop:=false in a namespace, and the results directory."""
    results_dir = os.environ['P3DX_TEST_RESULTS_DIR']
    teleop_launch = os.path.join(get_package_share_directory('p3dx_kinematics'), 'launch',
                                 'teleop.launch.py')
    return LaunchDescription([
        GroupAction([
            PushRosNamespace(NAMESPACE),
            IncludeLaunchDescription(
                PythonLaunchDescriptionSource(teleop_launch),
                launch_arguments={'teleop': 'false', 'prefix': '', 'show': 'false',
                                  'results_dir': results_dir}.items()),
        ]),
        launch_testing.actions.ReadyToTest(),
    ]), {'results_dir': results_dir}


class TestDrivingWithoutTheTeleopNode(unittest.TestCase):
    """While the launch runs: the robot answers cmd_vel, the speed GUI is in the graph."""

    def setUp(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('teleop_stand_in', namespace=NAMESPACE,
                                      context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def tearDown(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)

    def spin_until(self, predicate, timeout_s):
        """Spin until ``predicate()``; ``timeout_s`` is a safety net, not a measurement."""
        deadline = time.monotonic() + timeout_s
        while not predicate() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        return predicate()

    def test_the_robot_drives_on_cmd_vel_and_the_speed_gui_is_up(self):
        states, positions = [], []
        self.node.create_subscription(String, 'p3dx_sim/state',
                                      lambda msg: states.append(msg.data), LATCHED_QOS)
        self.node.create_subscription(Odometry, 'odom',
                                      lambda msg: positions.append(msg.pose.pose.position), 10)
        cmd_vel = self.node.create_publisher(Twist, 'cmd_vel', 10)
        # The simulator runs once path_plotter has joined it (wait_for_clients 1).
        self.assertTrue(self.spin_until(lambda: states[-1:] == ['running'], 60.0), states)
        self.assertTrue(self.spin_until(
            lambda: ('speed_gui', f'/{NAMESPACE}') in self.node.get_node_names_and_namespaces(),
            30.0))
        self.assertTrue(self.spin_until(lambda: positions, 10.0))
        start = positions[-1]
        forward = Twist()
        forward.linear.x = 0.4

        def moved():
            return math.hypot(positions[-1].x - start.x, positions[-1].y - start.y) > 0.1
        deadline = time.monotonic() + 30.0
        while not moved() and time.monotonic() < deadline:
            cmd_vel.publish(forward)  # as teleop_keyboard does while a key is held
            self.spin_until(lambda: False, 0.1)
        self.assertTrue(moved(), 'the robot did not move on cmd_vel')
        cmd_vel.publish(Twist())
        self.spin_until(lambda: False, 0.2)


@launch_testing.post_shutdown_test()
class TestEndedBySigint(unittest.TestCase):
    """After launch_testing's SIGINT: clean exits and the teleop results on disk."""

    def test_every_process_exits_0(self, proc_info):
        launch_testing.asserts.assertExitCodes(proc_info)
        self.assertEqual(len(proc_info.process_names()), 3)  # simulator, plotter, GUI

    def test_path_plotter_saved_the_teleop_run(self, results_dir):
        run = os.path.join(results_dir, 'teleop', 'latest')  # the run folder
        self.assertEqual(set(os.listdir(run)), RESULTS)
        with open(os.path.join(run, 'teleop_metrics.json')) as stream:
            metrics = json.load(stream)
        self.assertEqual(metrics['scenario'], 'teleop')
        self.assertGreater(metrics['samples'], 0)
