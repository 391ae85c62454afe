"""
Assignment point 3: the simulator, profile_follower and path_plotter.

ros2 launch p3dx_kinematics profile.launch.py profile:=taller2_profile.txt real_time_factor:=1.0
The arguments, nodes and endings all three launch files share: ros.launch_support.
"""

from launch.actions import DeclareLaunchArgument
from launch_ros.actions import Node
from p3dx_kinematics.ros.launch_support import launch_parameter, new_sim_id, scenario_launch


def generate_launch_description():
    sim_id = new_sim_id()  # the simulator of this launch, which its clients work with
    profile_follower = Node(
        package='p3dx_kinematics', executable='profile_follower', output='screen',
        parameters=[{
            'use_sim_time': True,
            'sim_id': sim_id,
            'profile': launch_parameter('profile', str),
        }])
    profile = DeclareLaunchArgument(
        'profile', default_value='taller2_profile.txt',
        description='wheel-speed profile: a file name in the package resources/ or a path')
    return scenario_launch('profile', profile_follower, sim_id=sim_id, start_default='0,0,0',
                           arguments=[profile])
