"""
The same scenario gives the same samples in every process layout, run after run (lockstep).

Each layout runs as a user starts it, in processes of its own: ``p3dx_demo`` (one process),
three terminals (simulator, path_plotter, the scenario node), and ``ros2 launch`` where the
real ROS 2 command line is installed. Every run has a namespace of its own; they run one
after the other, so only one simulator publishes /clock at a time.
"""

import json
import math
from pathlib import Path
import re
import signal
import subprocess
import sys
import time

import numpy as np
from optional_imports import imageio_ffmpeg
from p3dx_kinematics.runs.folders import latest_run_folder
import pytest
from ros_harness import latest_run

BIN = Path(sys.executable).parent
SHORT_PROFILE = '3\n4 2 0.5\n-1 1 0.3   # a pivot\n6 6 0.2\n'
RUN_TIMEOUT_S = 120.0
pytestmark = pytest.mark.e2e


def read_csv(path):
    """Return the trajectory CSV as an array (NaN for missing values)."""
    return np.genfromtxt(path, delimiter=',', skip_header=1)


def same_samples(first, second):
    """Return whether two trajectory CSVs hold the same samples, to 1e-9."""
    a, b = read_csv(first), read_csv(second)
    return a.shape == b.shape and np.allclose(a, b, rtol=0.0, atol=1e-9, equal_nan=True)


def run(command, env=None, timeout_s=RUN_TIMEOUT_S):
    """Run a command to its end; return the CompletedProcess (output captured)."""
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=timeout_s)


@pytest.fixture
def profile_file(tmp_path):
    path = tmp_path / 'short.txt'
    path.write_text(SHORT_PROFILE)
    return path


def demo_profile(profile_file, results, namespace, real_time_factor=0.0):
    done = run([str(BIN / 'p3dx_demo'), 'profile', f'profile:={profile_file}',
                f'real_time_factor:={real_time_factor}', 'show:=false',
                f'results_dir:={results}', '--ros-args', '-r', f'__ns:=/{namespace}'])
    assert done.returncode == 0, done.stderr
    return latest_run(results, 'profile') / 'profile_trajectory.csv'


def three_terminals(scenario_command, scenario, results, namespace, real_time_factor=0.0,
                    initial_pose=None):
    """Start the simulator and path_plotter, then run the scenario node to its end."""
    ros_args = ['--ros-args', '-r', f'__ns:=/{namespace}']
    sim_args = ['-p', 'wait_for_clients:=2', '-p', f'real_time_factor:={real_time_factor}']
    if initial_pose is not None:
        sim_args += ['-p', f'initial_pose:={list(initial_pose)}']
    background = [
        subprocess.Popen([str(BIN / 'simulator')] + ros_args + sim_args,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True),
        subprocess.Popen([str(BIN / 'path_plotter')] + ros_args + [
            '-p', f'scenario:={scenario}', '-p', f'results_dir:={results}', '-p', 'show:=false'],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)]
    try:
        done = run(scenario_command + ros_args)
        assert done.returncode == 0, done.stderr

        def saved():
            folder = latest_run_folder(results, scenario)
            return folder is not None and (folder / f'{scenario}_metrics.json').exists()

        deadline = time.monotonic() + 30.0
        while not saved() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert saved(), 'path_plotter saved nothing'
    finally:
        for process in background:
            process.send_signal(signal.SIGINT)
        for process in background:
            assert process.wait(timeout=20) == 0
            assert 'Traceback' not in process.stderr.read()
            process.stderr.close()
    return latest_run(results, scenario) / f'{scenario}_trajectory.csv'


def test_profile_is_the_same_in_one_process_three_processes_and_at_real_time(
        tmp_path, profile_file):
    demo_first = demo_profile(profile_file, tmp_path / 'demo1', 'layout_demo1')
    demo_second = demo_profile(profile_file, tmp_path / 'demo2', 'layout_demo2')
    paced = demo_profile(profile_file, tmp_path / 'paced', 'layout_paced', 1.0)
    terminals = three_terminals([str(BIN / 'profile_follower'), str(profile_file)], 'profile',
                                tmp_path / 'terminals', 'layout_terminals')
    samples = read_csv(demo_first)
    # Every published sample from time 0: 50 Hz over the 1 s profile and 1 s of settling.
    assert len(samples) == 101 and samples[0, 0] == 0.0 and samples[-1, 0] == 2.0
    assert same_samples(demo_first, demo_second)
    assert same_samples(demo_first, paced)
    assert same_samples(demo_first, terminals)


def test_go_to_pose_is_the_same_in_one_process_and_three_processes(tmp_path):
    done = run([str(BIN / 'p3dx_demo'), 'go_to_pose', 'x:=1.0', 'y:=0.5', 'theta:=0.0',
                'real_time_factor:=0', 'show:=false', f'results_dir:={tmp_path / "demo"}',
                '--ros-args', '-r', '__ns:=/layout_goal_demo'])
    assert done.returncode == 0, done.stderr
    terminals = three_terminals(
        [str(BIN / 'go_to_pose'), '1.0', '0.5', '0.0'], 'go_to_pose', tmp_path / 'terminals',
        'layout_goal_terminals', initial_pose=(0.0, 0.0, -math.pi))
    demo = latest_run(tmp_path / 'demo', 'go_to_pose')
    assert same_samples(demo / 'go_to_pose_trajectory.csv', terminals)
    metrics = json.loads((demo / 'go_to_pose_metrics.json').read_text())
    assert metrics['goal_reached'] is True and metrics['sim_start_time_s'] == 0.0
    # The run ends on the sample on which go_to_pose decided: the file and its log agree.
    assert f'distance {metrics["final_distance_to_goal_m"]:.4f} m' in done.stderr
    assert metrics['sim_end_time_s'] == pytest.approx(metrics['time_to_goal_s'], abs=1e-9)


NAMESPACED_LAUNCH = """
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import GroupAction, IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch_ros.actions import PushRosNamespace


def generate_launch_description():
    share = get_package_share_directory('p3dx_kinematics')
    return LaunchDescription([GroupAction([
        PushRosNamespace({namespace!r}),
        IncludeLaunchDescription(
            PythonLaunchDescriptionSource(share + '/launch/{launch_file}'),
            launch_arguments={arguments!r}.items()),
    ])])
"""


def ros2_launch_namespaced(ros2_env, tmp_path, namespace, launch_file, **arguments):
    """Run one of the package's launch files inside PushRosNamespace(namespace)."""
    wrapper = tmp_path / f'{namespace}.launch.py'
    wrapper.write_text(NAMESPACED_LAUNCH.format(
        namespace=namespace, launch_file=launch_file,
        arguments={name: str(value) for name, value in arguments.items()}))
    return run(['ros2', 'launch', str(wrapper)], env=ros2_env)


def test_profile_under_ros2_launch_ends_by_itself_with_the_p3dx_demo_samples(
        ros2_env, tmp_path, profile_file):
    demo = demo_profile(profile_file, tmp_path / 'demo', 'launch_ref')
    done = ros2_launch_namespaced(
        ros2_env, tmp_path, 'launch_profile', 'profile.launch.py', profile=profile_file,
        real_time_factor=0, show='false', results_dir=tmp_path / 'launched')
    assert done.returncode == 0, done.stdout + done.stderr
    assert same_samples(demo, latest_run(tmp_path / 'launched', 'profile')
                        / 'profile_trajectory.csv')


def test_namespaced_go_to_pose_launch_reaches_its_goal_with_the_p3dx_demo_samples(
        ros2_env, tmp_path):
    """The same goal and start pose, typed as expressions, give the same run in both."""
    done = run([str(BIN / 'p3dx_demo'), 'go_to_pose', 'x:=1.0', 'y:=0.5', 'theta:=0.0',
                'start:=0.5,-0.5,3*pi/4', 'real_time_factor:=0', 'show:=false',
                f'results_dir:={tmp_path / "demo"}', '--ros-args', '-r', '__ns:=/launch_goal_ref'])
    assert done.returncode == 0, done.stderr
    done = ros2_launch_namespaced(
        ros2_env, tmp_path, 'robot1', 'go_to_pose.launch.py', x=1.0, y=0.5, theta=0.0,
        start='0.5,-0.5,3*pi/4', real_time_factor=0, show='false',
        results_dir=tmp_path / 'launched')
    assert done.returncode == 0, done.stdout + done.stderr
    # The launch's end is the event: it stops path_plotter only once go_to_pose has ended,
    # and go_to_pose ends only once path_plotter has its final record.
    launched = latest_run(tmp_path / 'launched', 'go_to_pose')
    metrics = json.loads((launched / 'go_to_pose_metrics.json').read_text())
    assert metrics.get('goal_reached') is True, (metrics, done.stdout[-3000:])
    first_pose = read_csv(launched / 'go_to_pose_trajectory.csv')[0, 1:4]
    assert first_pose.tolist() == pytest.approx([0.5, -0.5, 3 * math.pi / 4], abs=1e-12)
    assert same_samples(latest_run(tmp_path / 'demo', 'go_to_pose') / 'go_to_pose_trajectory.csv',
                        launched / 'go_to_pose_trajectory.csv')


def multi_host_sketch():
    """Return the PushRosNamespace launch file that docs/multi_host.md prints, as printed."""
    text = (Path(__file__).resolve().parents[1] / 'docs' / 'multi_host.md').read_text()
    (sketch,) = [block for block in re.findall(r'```python\n(.*?)```', text, flags=re.S)
                 if 'PushRosNamespace' in block]
    return sketch


def test_the_namespaced_launch_of_docs_multi_host_runs_as_printed(ros2_env, tmp_path):
    """Its include of profile.launch.py in /robot1, with the usual launch arguments."""
    wrapper = tmp_path / 'robot1.launch.py'
    wrapper.write_text(multi_host_sketch())
    results = tmp_path / 'results'
    done = run(['ros2', 'launch', str(wrapper), 'real_time_factor:=0', 'show:=false',
                f'results_dir:={results}'], env=ros2_env)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    output = done.stdout + done.stderr
    for node in ('p3dx_sim', 'profile_follower', 'path_plotter'):
        assert f'[robot1.{node}]' in output, node
    metrics = json.loads((latest_run(results, 'profile') / 'profile_metrics.json').read_text())
    assert metrics['outcome'] == 'completed' and metrics['profile_completed'] is True


def test_a_bad_start_pose_ends_the_launch_naming_it_as_typed(ros2_env, tmp_path):
    results = tmp_path / 'results'
    done = run(['ros2', 'launch', 'p3dx_kinematics', 'go_to_pose.launch.py', 'start:=1,2,pj',
                'real_time_factor:=0', 'show:=false', f'results_dir:={results}'],
               env=ros2_env, timeout_s=60.0)
    assert done.returncode == 1
    assert 'start:=1,2,pj: expected a number' in done.stdout + done.stderr
    assert not results.exists()


def test_a_bad_profile_ends_the_launch_non_zero_and_writes_no_results(ros2_env, tmp_path):
    results = tmp_path / 'results'
    done = run(['ros2', 'launch', 'p3dx_kinematics', 'profile.launch.py',
                'profile:=no_such_profile.txt', 'real_time_factor:=0', 'show:=false',
                f'results_dir:={results}'], env=ros2_env, timeout_s=60.0)
    assert done.returncode != 0
    assert 'no_such_profile.txt' in done.stdout + done.stderr
    assert not results.exists() or not any(results.iterdir())


def test_video_true_under_ros2_launch_writes_the_whole_video_before_the_launch_ends(
        ros2_env, tmp_path):
    """The SIGINT of launch at its end must not cut path_plotter's rendering short."""
    done = run(['ros2', 'launch', 'p3dx_kinematics', 'go_to_pose.launch.py', 'x:=-1.5',
                'y:=0', 'theta:=pi', 'video:=true', 'real_time_factor:=0', 'show:=false',
                f'results_dir:={tmp_path}'], env=ros2_env)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    folder = latest_run(tmp_path, 'go_to_pose')
    metrics = json.loads((folder / 'go_to_pose_metrics.json').read_text())
    meta = next(imageio_ffmpeg().read_frames(str(folder / 'run.mp4')))
    # the run, then its last frame held for 2 s
    assert metrics['sim_duration_s'] + 2.0 < meta['duration'] <= metrics['sim_duration_s'] + 2.1
