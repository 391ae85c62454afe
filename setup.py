"""Build script of the p3dx_kinematics ament_python package."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'p3dx_kinematics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'bench']),
    # The report's translations: .po catalogues, compiled by Babel when loaded.
    package_data={package_name: ['handin/locale/*/LC_MESSAGES/*.po']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/resources', glob('resources/*')),
        ('share/' + package_name + '/urdf', glob('urdf/*.urdf')),
        ('share/' + package_name + '/rviz', glob('rviz/*.rviz')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='p3dx_kinematics maintainers',
    maintainer_email='maintainers@p3dx-kinematics.invalid',
    description='Pioneer P3-DX kinematics, control and pymunk simulation on ROS 2 Jazzy.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'simulator = p3dx_kinematics.ros.executables:simulator',
            'teleop_keyboard = p3dx_kinematics.ros.executables:teleop_keyboard',
            'speed_gui = p3dx_kinematics.ros.executables:speed_gui',
            'profile_follower = p3dx_kinematics.ros.executables:profile_follower',
            'go_to_pose = p3dx_kinematics.ros.executables:go_to_pose',
            'path_plotter = p3dx_kinematics.ros.executables:path_plotter',
            'pose_calculator = p3dx_kinematics.apps.pose_calculator:main',
            'p3dx_demo = p3dx_kinematics.ros.executables:p3dx_demo',
            'p3dx_ctl = p3dx_kinematics.ros.executables:p3dx_ctl',
            'p3dx_replay = p3dx_kinematics.apps.p3dx_replay:main',
            'p3dx_report = p3dx_kinematics.apps.p3dx_report:main',
            'p3dx_compare = p3dx_kinematics.apps.p3dx_compare:main',
        ],
    },
)
