"""
What the package's launch files share (imported by ``launch/*.launch.py`` only).

The product needs no ``launch`` package: only a launch file imports this module.
"""

import os
from typing import List

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from launch.actions import DeclareLaunchArgument, EmitEvent, LogInfo, OpaqueFunction, \
    RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitution import Substitution
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.number_expressions import parse_number


def end_launch_with(scenario_node):
    """
    Return the handler that ends the launch when ``scenario_node`` ends.

    A clean exit (code 0) shuts the launch down, so the simulator and path_plotter get
    SIGINT and ``ros2 launch`` returns 0. Any other code is raised as an error in the
    launch, which then shuts down and returns 1 (launch's own failure code; the node's
    code is in the error line).
    """
    def on_exit(event, _context):
        if event.returncode != 0:
            raise RuntimeError(f'{event.action.name} exited with code {event.returncode}: '
                               'ending the launch')
        return [EmitEvent(event=Shutdown(reason=f'{event.action.name} finished'))]
    return RegisterEventHandler(OnProcessExit(target_action=scenario_node, on_exit=on_exit))


def start_pose_argument(default):
    """
    Return the ``start`` launch argument: the robot's start pose ``x,y,theta`` [m, m, rad].

    ``default`` is its text, e.g. ``'0,0,-pi'``. The three numbers take the expressions of
    pose_calculator (``start:=1,2,-3*pi/4``), as ``p3dx_demo``'s ``start:=`` does.
    """
    return DeclareLaunchArgument(
        'start', default_value=default,
        description='start pose x,y,theta [m, m, rad] in the global frame; '
                    'number expressions as in pose_calculator, e.g. 0,0,-pi')


def start_pose_parameter():
    """Return the simulator's ``initial_pose`` parameter value, from the ``start`` argument."""
    return ParameterValue(_StartPose(), value_type=List[float])


class _StartPose(Substitution):
    """The ``start`` argument turned into a YAML list of three floats for ``initial_pose``."""

    def describe(self):
        """Say what this substitution is, for launch's own messages."""
        return 'start pose from start:=x,y,theta'

    def perform(self, context):
        """Return ``[x, y, theta]``; raise InputError naming the argument as typed."""
        text = LaunchConfiguration('start').perform(context)
        parts = text.split(',')
        if len(parts) != 3:
            raise InputError(f'start:={text}: expected x,y,theta (three numbers separated '
                             'by commas, e.g. start:=0,0,-pi)')
        pose = [parse_number(part, f'start:={text}') for part in parts]
        return '[' + ', '.join(repr(value) for value in pose) + ']'


# How long [s] ``ros2 launch`` waits, after its SIGINT at the end, before it sends path_plotter
# SIGTERM. path_plotter exits by itself once the run is saved, in well under a second, or with
# video:=true once run.mp4 is rendered too (about 20 s for a 53 s run); launch's default 5 s
# would cut the video short. A plain number: a substitution here keeps launch from ending.
PLOTTER_SIGTERM_TIMEOUT = '180'


def video_argument():
    """Return the ``video`` launch argument (path_plotter's parameter ``video``)."""
    return DeclareLaunchArgument(
        'video', default_value='false',
        description='also write run.mp4 into the run folder at the end (p3dx_replay), after '
                    'the PNG/CSV/JSON results')


def bag_argument():
    """Return the ``bag`` launch argument (path_plotter's parameter ``bag``)."""
    return DeclareLaunchArgument(
        'bag', default_value='true',
        description='record the run as a rosbag2 bag (MCAP) in its folder, bag/, as it goes '
                    '(docs/bags.md); false: no bag')


def rviz_actions():
    """
    Return the ``rviz`` launch argument and the action that starts rviz2 when asked.

    ``rviz:=true`` starts rviz2 with the package's ``rviz/p3dx.rviz`` on simulation time
    when the rviz2 package is installed, and says plainly in one line when it is not (the
    scenario runs the same either way). No robot_state_publisher is started: the simulator
    publishes the robot's TF and ``robot_description`` itself (see p3dx_sim.ros.robot_state).
    """
    return [
        DeclareLaunchArgument(
            'rviz', default_value='false',
            description='also start rviz2 with rviz/p3dx.rviz (when rviz2 is installed)'),
        OpaqueFunction(function=_start_rviz),
    ]


def _start_rviz(context):
    if LaunchConfiguration('rviz').perform(context).strip().lower() not in ('true', '1'):
        return []
    try:
        get_package_share_directory('rviz2')
    except PackageNotFoundError:
        return [LogInfo(msg='rviz:=true: rviz2 is not installed (on Ubuntu: sudo apt install '
                            'ros-jazzy-rviz2), so no rviz2 window; the scenario runs without '
                            'it')]
    config = os.path.join(get_package_share_directory('p3dx_kinematics'), 'rviz', 'p3dx.rviz')
    return [
        LogInfo(msg=f'rviz:=true: starting rviz2 with {config}; the simulator publishes TF '
                    'and robot_description itself (no robot_state_publisher needed)'),
        Node(package='rviz2', executable='rviz2', name='rviz2', output='log',
             arguments=['-d', config], parameters=[{'use_sim_time': True}]),
    ]
