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
from ros_harness import latest_run
import yaml

ROOT = Path(__file__).resolve().parent.parent
LAUNCH_HINT = ('the launch package is not installed in this venv (no wheel on PyPI): run '
               '../shared/ros2-cli-kit/install.sh .venv (make test does it when the kit is '
               'there), or use a ROS 2 Jazzy install')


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


def start_rviz(monkeypatch, value, installed):
    """Run the rviz action of the launch files with ``rviz:=value``; return its actions."""
    pytest.importorskip('launch_ros', reason=LAUNCH_HINT)
    from ament_index_python.packages import PackageNotFoundError
    from launch import LaunchContext
    from p3dx_kinematics.ros import launch_support

    def share(package):
        if package == 'rviz2' and not installed:
            raise PackageNotFoundError(package)
        return f'/opt/ros/jazzy/share/{package}'
    monkeypatch.setattr(launch_support, 'get_package_share_directory', share)
    context = LaunchContext()
    context.launch_configurations['rviz'] = value
    return launch_support._start_rviz(context)


def text_of(log_info):
    return ''.join(part.text for part in log_info.msg)


def test_rviz_true_starts_rviz2_with_the_view_when_it_is_installed(monkeypatch):
    log, node = start_rviz(monkeypatch, 'true', installed=True)
    assert (node.node_package, node.node_executable) == ('rviz2', 'rviz2')
    text = text_of(log)
    assert '/opt/ros/jazzy/share/p3dx_kinematics/rviz/p3dx.rviz' in text
    assert 'no robot_state_publisher' in text


def test_rviz_true_without_rviz2_logs_one_line_and_starts_nothing(monkeypatch):
    (log,) = start_rviz(monkeypatch, 'true', installed=False)
    assert 'rviz2 is not installed' in text_of(log)


def test_rviz_false_starts_nothing(monkeypatch):
    assert start_rviz(monkeypatch, 'false', installed=True) == []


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
    metrics = json.loads((latest_run(results, 'go_to_pose') / 'go_to_pose_metrics.json')
                         .read_text())
    assert metrics['goal_reached'] is True
