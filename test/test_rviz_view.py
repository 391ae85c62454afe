"""
The rviz2 view: the config, its installation, and ``rviz:=true`` without rviz2.

The installed config shows what the simulator and go_to_pose publish; ``rviz:=true`` under
the real ``ros2 launch`` says rviz2 is absent and runs the scenario all the same.

There is no rviz2 on these machines; the launch test needs the ros2 CLI kit (skipped with
the way to get it otherwise).
"""

import json
from pathlib import Path
import subprocess

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent


def displays():
    config = yaml.safe_load((ROOT / 'rviz' / 'p3dx.rviz').read_text())
    manager = config['Visualization Manager']
    return manager, {display['Name']: display for display in manager['Displays']}


def test_the_view_is_in_the_odom_frame_with_the_robot_its_paths_and_the_goal():
    manager, by_name = displays()
    assert manager['Global Options']['Fixed Frame'] == 'odom'
    model = by_name['RobotModel']
    assert model['Class'] == 'rviz_default_plugins/RobotModel'
    assert model['Description Source'] == 'Topic'
    # robot_description is latched: only a transient-local reader gets it from a late start.
    assert model['Description Topic']['Value'] == '/robot_description'
    assert model['Description Topic']['Durability Policy'] == 'Transient Local'
    assert by_name['TF']['Class'] == 'rviz_default_plugins/TF'
    odometry = {d['Topic']['Value'] for d in by_name.values()
                if d['Class'] == 'rviz_default_plugins/Odometry'}
    assert odometry == {'/odom', '/ideal_odom'}
    markers = by_name['Goal and twin']
    assert markers['Class'] == 'rviz_default_plugins/MarkerArray'
    assert markers['Topic']['Value'] == '/goal_markers'
    goal_tool = next(tool for tool in manager['Tools']
                     if tool['Class'] == 'rviz_default_plugins/SetGoal')
    assert goal_tool['Topic']['Value'] == '/goal_pose'


def test_setup_installs_the_urdf_and_the_rviz_config():
    text = (ROOT / 'setup.py').read_text()
    assert "('share/' + package_name + '/urdf', glob('urdf/*.urdf'))" in text
    assert "('share/' + package_name + '/rviz', glob('rviz/*.rviz'))" in text


@pytest.mark.e2e
def test_rviz_true_without_rviz2_says_so_and_the_scenario_runs_to_its_end(ros2_env, tmp_path):
    share = Path(subprocess.run(
        ['ros2', 'pkg', 'prefix', 'p3dx_kinematics'], env=ros2_env, capture_output=True,
        text=True, check=True, timeout=60).stdout.strip()) / 'share' / 'p3dx_kinematics'
    assert (share / 'urdf' / 'p3dx.urdf').read_text() == (ROOT / 'urdf' / 'p3dx.urdf').read_text()
    assert (share / 'rviz' / 'p3dx.rviz').is_file()
    results = tmp_path / 'results'
    done = subprocess.run(
        ['ros2', 'launch', 'p3dx_kinematics', 'go_to_pose.launch.py', 'rviz:=true', 'x:=1.0',
         'y:=0.5', 'theta:=0.0', 'real_time_factor:=0', 'show:=false',
         f'results_dir:={results}'],
        env=ros2_env, capture_output=True, text=True, timeout=120)
    output = done.stdout + done.stderr
    assert done.returncode == 0, output
    absent = [line for line in output.splitlines() if 'rviz:=true' in line]
    assert len(absent) == 1 and 'rviz2 is not installed' in absent[0], output
    metrics = json.loads((results / 'go_to_pose_metrics.json').read_text())
    assert metrics['goal_reached'] is True
