"""
What the package's launch files share (imported by ``launch/*.launch.py`` only).

A launch file holds its scenario alone: its node, its own arguments and their defaults.
``scenario_launch`` adds the rest, the same for the three: the common arguments, the
simulator, path_plotter, rviz2 on request, and the handlers that end the launch. The product
needs no ``launch`` package: only a launch file imports this module.
"""

import os
import secrets
from typing import List

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, LogInfo, OpaqueFunction, \
    RegisterEventHandler, SetEnvironmentVariable
from launch.event_handlers import OnProcessExit, OnProcessIO
from launch.events import Shutdown
from launch.substitution import Substitution
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.gui.qt_display import display_available
from p3dx_kinematics.number_expressions import parse_number
from p3dx_kinematics.ros.launch_parent import INTERRUPTED_LINE, LAUNCH_PID_VARIABLE
from p3dx_kinematics.ros.launch_sigint import guard_sigint_in_event_loop
from p3dx_kinematics.ros.teleop_terminal import teleop_terminal_problem


REAL_TIME_FACTOR_DESCRIPTION = 'simulation speed: 1.0 real time, 0 as fast as possible'
"""What ``real_time_factor`` means, where the scenario does not say more."""


def scenario_launch(scenario, scenario_node, *, sim_id, start_default, arguments=(),
                    checks=(), other_nodes=(), scenario_in_lockstep=True,
                    real_time_factor_description=REAL_TIME_FACTOR_DESCRIPTION):
    """
    Return the LaunchDescription of one scenario: its part and the part all three share.

    ``scenario`` is path_plotter's ``scenario`` (the run folder's name), ``scenario_node``
    the node whose end ends the launch, ``sim_id`` the one ``new_sim_id`` gave it (the
    simulator and path_plotter get it too), ``start_default`` the default text of ``start``
    (e.g. ``'0,0,-pi'``). ``arguments`` are the scenario's own launch arguments, declared
    first; ``checks`` run before any node starts (they may refuse the launch);
    ``other_nodes`` start after path_plotter. The simulator holds time 0 until
    path_plotter has joined its lockstep, and the scenario node too where
    ``scenario_in_lockstep`` (a node that drives by the samples; not a keyboard).
    """
    simulator = Node(
        package='p3dx_kinematics', executable='simulator', name='p3dx_sim', output='screen',
        parameters=[{
            'initial_pose': start_pose_parameter(),
            'real_time_factor': launch_parameter('real_time_factor', float),
            'motor_model': launch_parameter('motor_model', str),
            'sim_id': sim_id,
            'wait_for_clients': 2 if scenario_in_lockstep else 1,
        }])
    path_plotter = Node(
        package='p3dx_kinematics', executable='path_plotter', output='screen',
        parameters=[{
            'use_sim_time': True,
            'sim_id': sim_id,
            'scenario': scenario,
            'results_dir': launch_parameter('results_dir', str),
            'run_name': launch_parameter('run_name', str),
            'show': launch_parameter('show', bool),
            'video': launch_parameter('video', bool),
            'bag': launch_parameter('bag', bool),
        }],
        sigterm_timeout=PLOTTER_SIGTERM_TIMEOUT)
    return LaunchDescription([
        process_environment(),
        sigint_guard(),
        *arguments,
        start_pose_argument(start_default),
        DeclareLaunchArgument('real_time_factor', default_value='1.0',
                              description=real_time_factor_description),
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
        DeclareLaunchArgument('show', default_value='true' if display_available() else 'false',
                              description='open the live plot window'),
        *checks,
        simulator,
        scenario_node,
        path_plotter,
        *other_nodes,
        *rviz_actions(),
        *end_launch_with(scenario_node),
        end_launch_with_simulator(simulator),
    ])


def sigint_guard():
    """
    Return the action that keeps one Ctrl-C from leaving ``ros2 launch`` waiting for ever.

    Run in the launch process, first: Python's KeyboardInterrupt no longer strikes inside
    launch's event loop, which reads SIGINT by itself (``ros.launch_sigint``).
    """
    def guard(context):
        guard_sigint_in_event_loop()
        return []
    return OpaqueFunction(function=guard)


def launch_parameter(name, value_type):
    """
    Return launch argument ``name`` as a node parameter value of ``value_type``.

    The type is explicit: launch_ros would read a bare value as YAML, so that
    ``results_dir:=''`` became None and ``profile:=123`` an integer.
    """
    return ParameterValue(LaunchConfiguration(name), value_type=value_type)


def process_environment():
    """
    Return the action that names this launch to every process it starts, put first.

    ``P3DX_LAUNCH_PID`` is the launch's process id (a launch file runs inside ``ros2
    launch``): a node of the package that finds it ends when that process is gone
    (``ros.launch_parent``), as upstream launch stopped by SIGTERM leaves its processes
    running, and it exits 0 after a signal that interrupted its task, which launch would
    otherwise log as an error.
    """
    return SetEnvironmentVariable(LAUNCH_PID_VARIABLE, str(os.getpid()))


def new_sim_id():
    """
    Return a fresh ``sim_id`` for the simulator of one launch and for its clients.

    A client given it records and drives that simulator only (``ros.sim_identity``), never
    another one that runs on the same ROS domain. A string parameter value that starts with
    letters: launch writes it unquoted into the node's parameter file, where rcl reads a hex
    id of digits alone (``26879800``) or of digits and an ``e`` (``58826e43``, 5.8826e+43:
    once in CI) as a number, and the node refused it.
    """
    return ParameterValue(f'sim-{secrets.token_hex(4)}', value_type=str)


def end_launch_with(scenario_node):
    """
    Return the handlers that end the launch when ``scenario_node`` ends.

    A clean exit (code 0) shuts the launch down, so the simulator and path_plotter get
    SIGINT and ``ros2 launch`` returns 0; when the node says it was interrupted (Ctrl-C:
    it exits 0 under these launch files, its run saved as interrupted), the launch's last
    line says so. Any other code is raised as an error in the launch, which then shuts
    down and returns 1 (launch's own failure code; the node's code is in the error line).
    """
    interrupted = []

    def on_stderr(event):
        if not interrupted and INTERRUPTED_LINE.encode() in event.text:
            interrupted.append(True)

    def on_exit(event, context):
        name = event.action.name
        if event.returncode != 0:
            raise RuntimeError(f'{name} exited with code {event.returncode}: ending the launch')
        if interrupted:
            return [LogInfo(msg=f'{name} was interrupted: the robot is stopped and what it '
                                'recorded is saved, as interrupted (exit code 0)')]
        if context.is_shutdown:
            return []
        return [EmitEvent(event=Shutdown(reason=f'{name} finished'))]
    return [RegisterEventHandler(OnProcessIO(target_action=scenario_node, on_stderr=on_stderr)),
            RegisterEventHandler(OnProcessExit(target_action=scenario_node, on_exit=on_exit))]


def end_launch_with_simulator(simulator_node):
    """
    Return the handler that ends the launch when the simulator ends first.

    A simulator that refuses to run (exit code 2: another simulator on the ROS domain, a
    bad parameter) ends the launch with an error before any client records or drives
    anything; one stopped by itself (a signal to it alone) ends it cleanly.
    """
    def on_exit(event, context):
        if context.is_shutdown:
            return []
        if event.returncode != 0:
            raise RuntimeError(f'the simulator exited with code {event.returncode} (its '
                               'error line is above): ending the launch')
        return [EmitEvent(event=Shutdown(reason='the simulator ended'))]
    return RegisterEventHandler(OnProcessExit(target_action=simulator_node, on_exit=on_exit))


def teleop_terminal_check():
    """
    Return the action that refuses the launch, in one line, when teleop would get no terminal.

    Run before any node starts: with ``teleop:=true``, a ``prefix`` whose program is missing
    (no xterm) or cannot open its window (no display) ends the launch with that line and
    exit code 1, instead of launch's traceback and a run without a keyboard.
    """
    def check(context):
        if LaunchConfiguration('teleop').perform(context).strip().lower() in ('true', '1'):
            problem = teleop_terminal_problem(LaunchConfiguration('prefix').perform(context))
            if problem is not None:
                raise InputError(problem)
        return []
    return OpaqueFunction(function=check)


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
