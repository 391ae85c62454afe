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
The arguments, nodes and endings all three launch files share: ros.launch_support.
"""

import os

from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from p3dx_kinematics.gui.qt_display import display_available
from p3dx_kinematics.ros.launch_support import launch_parameter, new_sim_id, \
    scenario_launch, teleop_terminal_check


def _window_possible():
    """Return whether speed_gui can open its window: the default of ``gui``."""
    return display_available() or bool(os.environ.get('QT_QPA_PLATFORM'))


def generate_launch_description():
    teleop = Node(
        package='p3dx_kinematics', executable='teleop_keyboard', output='screen',
        prefix=LaunchConfiguration('prefix'),
        condition=IfCondition(LaunchConfiguration('teleop')),
        parameters=[{
            'use_sim_time': True,
            'speed': launch_parameter('speed', float),
        }])
    speed_gui = Node(
        package='p3dx_kinematics', executable='speed_gui', output='screen',
        condition=IfCondition(LaunchConfiguration('gui')),
        parameters=[{'use_sim_time': True, 'target_node': 'teleop_keyboard'}])
    driving = [
        DeclareLaunchArgument('speed', default_value='0.5',
                              description='general driving speed [m/s] (0 < speed <= 1.2)'),
        DeclareLaunchArgument('prefix', default_value='xterm -e',
                              description='command that gives teleop_keyboard a terminal'),
        DeclareLaunchArgument('teleop', default_value='true',
                              description='start teleop_keyboard from this launch file'),
        DeclareLaunchArgument('gui', default_value='true' if _window_possible() else 'false',
                              description='start the speed_gui window (default: only when a '
                                          'display exists, or QT_QPA_PLATFORM is set)'),
    ]
    # The driver's quit ends the launch (the run is saved). teleop_keyboard drives as keys
    # come, not by the simulator's samples: path_plotter alone holds the simulator at time 0,
    # so that the recording starts there.
    return scenario_launch(
        'teleop', teleop, sim_id=new_sim_id(), start_default='0,0,0', arguments=driving,
        checks=[teleop_terminal_check()], other_nodes=[speed_gui], scenario_in_lockstep=False,
        real_time_factor_description='simulation speed (keep 1.0 for driving by hand)')
