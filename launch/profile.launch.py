"""
Assignment point 3: the simulator, profile_follower and path_plotter.

ros2 launch p3dx_kinematics profile.launch.py profile:=taller2_profile.txt real_time_factor:=1.0
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from p3dx_kinematics.ros.launch_support import bag_argument, end_launch_with, \
    end_launch_with_simulator, new_sim_id, PLOTTER_SIGTERM_TIMEOUT, process_environment, \
    rviz_actions, start_pose_argument, start_pose_parameter, video_argument


def _argument(name, value_type):
    """Return launch argument ``name`` as a parameter value of ``value_type``."""
    return ParameterValue(LaunchConfiguration(name), value_type=value_type)


def _display_configured():
    """Return whether a display is set: the default of ``show``."""
    return bool(os.environ.get('DISPLAY') or os.environ.get('WAYLAND_DISPLAY'))


def generate_launch_description():
    sim_id = new_sim_id()  # the simulator of this launch, which its clients work with
    scenario_node = Node(
        package='p3dx_kinematics', executable='profile_follower', output='screen',
        parameters=[{
            'use_sim_time': True,
            'sim_id': sim_id,
            'profile': _argument('profile', str),
        }])
    simulator = Node(
        package='p3dx_kinematics', executable='simulator', name='p3dx_sim', output='screen',
        parameters=[{
            'initial_pose': start_pose_parameter(),
            'real_time_factor': _argument('real_time_factor', float),
            'motor_model': _argument('motor_model', str),
            # path_plotter and the scenario node: the run starts when both are there.
            'sim_id': sim_id,
            'wait_for_clients': 2,
        }])
    return LaunchDescription([
        process_environment(),
        DeclareLaunchArgument(
            'profile', default_value='taller2_profile.txt',
            description='wheel-speed profile: a file name in the package resources/ or a path'),
        start_pose_argument('0,0,0'),
        DeclareLaunchArgument(
            'real_time_factor', default_value='1.0',
            description='simulation speed: 1.0 real time, 0 as fast as possible'),
        DeclareLaunchArgument(
            'motor_model', default_value='vrep',
            description='simulator motor preset: vrep (wheels follow commands at once, as '
                        'in V-REP), p3dx (the acceleration ramps of the real robot) or custom'),
        DeclareLaunchArgument(
            'results_dir', default_value='',
            description='where the PNG/CSV/JSON results go (empty: the default results/); '
                        'each run gets its folder <results_dir>/<scenario>/<time>[_<run_name>]'),
        DeclareLaunchArgument(
            'run_name', default_value='',
            description='suffix of the run folder (letters, digits, ".", "_", "-")'),
        video_argument(),
        bag_argument(),
        DeclareLaunchArgument(
            'show', default_value='true' if _display_configured() else 'false',
            description='open the live plot window'),
        simulator,
        scenario_node,
        Node(
            package='p3dx_kinematics', executable='path_plotter', output='screen',
            parameters=[{
                'use_sim_time': True,
                'sim_id': sim_id,
                'scenario': 'profile',
                'results_dir': _argument('results_dir', str),
                'run_name': _argument('run_name', str),
                'show': _argument('show', bool),
                'video': _argument('video', bool),
                'bag': _argument('bag', bool),
            }],
            sigterm_timeout=PLOTTER_SIGTERM_TIMEOUT),
        *rviz_actions(),
        *end_launch_with(scenario_node),
        end_launch_with_simulator(simulator),
    ])
