"""
Assignment point 4: the simulator (start:=, default 0,0,-pi), go_to_pose and path_plotter.

ros2 launch p3dx_kinematics go_to_pose.launch.py x:=40 y:=40 theta:=pi/2 start:=0,0,-pi
ros2 launch p3dx_kinematics go_to_pose.launch.py k_rho:=3 k_alpha:=8 k_beta:=-1.5
(go_to_pose refuses gains that are not stable, naming the condition, and the launch ends).
The arguments, nodes and endings all three launch files share: ros.launch_support.
"""

import math

from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from p3dx_kinematics.control.polar_control import DEFAULT_K_ALPHA, DEFAULT_K_BETA, \
    DEFAULT_K_RHO
from p3dx_kinematics.ros.launch_support import launch_parameter, new_sim_id, scenario_launch


def generate_launch_description():
    sim_id = new_sim_id()  # the simulator of this launch, which its clients work with
    # The goal goes in as go_to_pose's three positional numbers: a launch list of
    # substitutions would be joined into one string, not a list of doubles.
    go_to_pose = Node(
        package='p3dx_kinematics', executable='go_to_pose', output='screen',
        arguments=[LaunchConfiguration('x'), LaunchConfiguration('y'),
                   LaunchConfiguration('theta')],
        parameters=[{'use_sim_time': True, 'sim_id': sim_id,
                     'k_rho': launch_parameter('k_rho', float),
                     'k_alpha': launch_parameter('k_alpha', float),
                     'k_beta': launch_parameter('k_beta', float)}])
    goal_and_gains = [
        DeclareLaunchArgument('x', default_value='40.0', description='goal x [m]'),
        DeclareLaunchArgument('y', default_value='40.0', description='goal y [m]'),
        DeclareLaunchArgument('theta', default_value=repr(math.pi / 2),
                              description='goal heading [rad]'),
        DeclareLaunchArgument('k_rho', default_value=repr(DEFAULT_K_RHO),
                              description='go_to_pose gain of v = k_rho rho [1/s]; > 0'),
        DeclareLaunchArgument(
            'k_alpha', default_value=repr(DEFAULT_K_ALPHA),
            description='go_to_pose gain of omega = k_alpha alpha + k_beta beta [1/s]; '
                        'k_alpha - k_rho > 0'),
        DeclareLaunchArgument(
            'k_beta', default_value=repr(DEFAULT_K_BETA),
            description='go_to_pose gain of omega = k_alpha alpha + k_beta beta [1/s]; < 0 '
                        '(Siegwart sign)'),
    ]
    return scenario_launch('go_to_pose', go_to_pose, sim_id=sim_id, start_default='0,0,-pi',
                           arguments=goal_and_gains)
