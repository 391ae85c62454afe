"""
Assignment point 2: the simulator, path_plotter, speed_gui and teleop_keyboard.

teleop_keyboard reads the keyboard, so it needs a terminal of its own: by default it is
started in a new xterm (``prefix:='xterm -e'``). Without one (xterm missing, no display)
the launch refuses in one line before anything starts: launch with ``teleop:=false``
(launch refuses an empty ``prefix:=``) and run ``ros2 run p3dx_kinematics teleop_keyboard
--ros-args -p use_sim_time:=true -p speed:=0.5`` in a second terminal. The launch ends when
the driver quits teleop_keyboard (Ctrl-C in its terminal): the simulation is stopped,
path_plotter saves the run, and ``ros2 launch`` returns 0. Without a display (and no
``QT_QPA_PLATFORM``) speed_gui is not started: ``gui`` defaults to false there.

ros2 launch p3dx_kinematics teleop.launch.py speed:=0.5
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from p3dx_kinematics.ros.launch_support import bag_argument, end_launch_with, \
    end_launch_with_simulator, new_sim_id, PLOTTER_SIGTERM_TIMEOUT, process_environment, \
    rviz_actions, start_pose_argument, start_pose_parameter, teleop_terminal_check, \
    video_argument


def _argument(name, value_type):
    """Return launch argument ``name`` as a parameter value of ``value_type``."""
    return ParameterValue(LaunchConfiguration(name), value_type=value_type)


def _display_configured():
    """Return whether a display is set: the default of ``show``."""
    return bool(os.environ.get('DISPLAY') or os.environ.get('WAYLAND_DISPLAY'))


def _window_possible():
    """Return whether speed_gui can open its window: the default of ``gui``."""
    return _display_configured() or bool(os.environ.get('QT_QPA_PLATFORM'))


def generate_launch_description():
    sim_id = new_sim_id()  # the simulator of this launch, which its clients work with
    simulator = Node(
        package='p3dx_kinematics', executable='simulator', name='p3dx_sim', output='screen',
        parameters=[{
            'initial_pose': start_pose_parameter(),
            'real_time_factor': _argument('real_time_factor', float),
            'motor_model': _argument('motor_model', str),
            'sim_id': sim_id,
            'wait_for_clients': 1,  # path_plotter: the recording starts at time 0
        }])
    teleop = Node(
        package='p3dx_kinematics', executable='teleop_keyboard', output='screen',
        prefix=LaunchConfiguration('prefix'),
        condition=IfCondition(LaunchConfiguration('teleop')),
        parameters=[{
            'use_sim_time': True,
            'speed': _argument('speed', float),
        }])
    return LaunchDescription([
        process_environment(),
        DeclareLaunchArgument('speed', default_value='0.5',
                              description='general driving speed [m/s] (0 < speed <= 1.2)'),
        DeclareLaunchArgument('prefix', default_value='xterm -e',
                              description='command that gives teleop_keyboard a terminal'),
        DeclareLaunchArgument('teleop', default_value='true',
                              description='start teleop_keyboard from this launch file'),
        DeclareLaunchArgument('gui', default_value='true' if _window_possible() else 'false',
                              description='start the speed_gui window (default: only when a '
                                          'display exists, or QT_QPA_PLATFORM is set)'),
        start_pose_argument('0,0,0'),
        DeclareLaunchArgument(
            'real_time_factor', default_value='1.0',
            description='simulation speed (keep 1.0 for driving by hand)'),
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
        teleop_terminal_check(),
        simulator,
        Node(
            package='p3dx_kinematics', executable='path_plotter', output='screen',
            parameters=[{
                'use_sim_time': True,
                'sim_id': sim_id,
                'scenario': 'teleop',
                'results_dir': _argument('results_dir', str),
                'run_name': _argument('run_name', str),
                'show': _argument('show', bool),
                'video': _argument('video', bool),
                'bag': _argument('bag', bool),
            }],
            sigterm_timeout=PLOTTER_SIGTERM_TIMEOUT),
        Node(
            package='p3dx_kinematics', executable='speed_gui', output='screen',
            condition=IfCondition(LaunchConfiguration('gui')),
            parameters=[{'use_sim_time': True, 'target_node': 'teleop_keyboard'}]),
        teleop,
        *rviz_actions(),
        *end_launch_with(teleop),  # the driver quit: the run is saved, the launch ends
        end_launch_with_simulator(simulator),
    ])
