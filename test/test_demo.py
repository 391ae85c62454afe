"""p3dx_demo end to end: whole scenarios in one process, headless, as fast as possible."""

import json
import math

import numpy as np
from optional_imports import imageio_ffmpeg
from p3dx_kinematics.apps import demo_arguments, p3dx_demo as demo
from p3dx_kinematics.teleop.keys import KEY_CTRL_C, KEY_UP
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from ros_harness import latest_run
from std_srvs.srv import Trigger

FAST_HEADLESS = ['real_time_factor:=0', 'show:=false']


def run_demo(results_dir, *arguments, key_source=None):
    """Run p3dx_demo in-process; return its exit code."""
    argv = ['p3dx_demo', *arguments, *FAST_HEADLESS, f'results_dir:={results_dir}']
    return demo.main(argv, key_source=key_source)


def read_metrics(results_dir, scenario):
    return json.loads((latest_run(results_dir, scenario) / f'{scenario}_metrics.json')
                      .read_text())


class StopStartKeys:
    """
    Drive up, stop the simulation (speed_gui's Stop), start it again, drive, then quit.

    The stop and start go through the services from a node of its own (its own context),
    asynchronously, spun from poll(): poll() runs in the demo's executor and must not block.
    """

    def __init__(self):
        self.polls = 0
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node('stop_start_keys', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.clients = {name: self.node.create_client(Trigger, f'p3dx_sim/{name}')
                        for name in ('stop', 'start')}
        self.pending = ['stop', 'start']
        self.future = None
        self.quiet_polls = 0

    def poll(self):
        self.polls += 1
        self.executor.spin_once(timeout_sec=0.0)
        if self.polls > 3000:  # a safety net: quit whatever happened
            return [KEY_CTRL_C]
        if self.future is not None and not self.future.done():
            return []
        if self.future is not None:
            self.future, self.quiet_polls = None, 0
        self.quiet_polls += 1
        if self.pending and self.quiet_polls > 25 and \
                self.clients[self.pending[0]].service_is_ready():
            self.future = self.clients[self.pending.pop(0)].call_async(Trigger.Request())
            return []
        if not self.pending and self.quiet_polls > 25:
            return [KEY_CTRL_C]
        return [KEY_UP]

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


class ScriptedKeys:
    """A key source for the teleop scenario: ``up`` on ``hold_polls`` polls, then Ctrl-C."""

    def __init__(self, hold_polls):
        self.polls = 0
        self.hold_polls = hold_polls

    def poll(self):
        self.polls += 1
        if self.polls <= self.hold_polls:
            return [KEY_UP]
        return [KEY_CTRL_C]


def test_launch_style_arguments_are_kept_away_from_rcl():
    own, ros = demo_arguments.split_ros_arguments(
        ['p3dx_demo', 'go_to_pose', 'x:=10', '--ros-args', '-p', 'k_rho:=1.0', '--',
         'y:=5'])
    assert own == ['go_to_pose', 'x:=10', 'y:=5']
    assert ros == ['--ros-args', '-p', 'k_rho:=1.0', '--']
    options = demo_arguments.build_argument_parser().parse_args(
        demo_arguments.launch_style_to_options(own + ['--theta', '1.5']))
    demo_arguments.check_options(options)  # the goal's texts become numbers
    assert (options.x, options.y, options.theta) == (10.0, 5.0, 1.5)


@pytest.mark.e2e
def test_profile_and_go_to_pose_write_their_results_and_sane_metrics(tmp_path, capsys):
    assert run_demo(tmp_path, 'profile', 'go_to_pose') == 0
    for scenario in ('profile', 'go_to_pose'):
        for suffix in ('trajectory.png', 'error.png', 'trajectory.csv', 'metrics.json'):
            assert (latest_run(tmp_path, scenario) / f'{scenario}_{suffix}').stat().st_size > 0
    profile = read_metrics(tmp_path, 'profile')
    # Table 1 lasts 38 s; the default motor model (vrep) ends within 0.04 m of the model.
    assert 38.0 < profile['sim_duration_s'] < 42.0
    assert profile['final_position_error_m'] < 0.04
    assert profile['simulator']['motor_model'] == 'vrep' and profile['outcome'] == 'completed'
    assert profile['simulator']['physical_parameters']['max_acceleration_m_s2'] == 20.0
    go_to_pose = read_metrics(tmp_path, 'go_to_pose')
    assert go_to_pose['goal_reached'] is True
    assert go_to_pose['final_distance_to_goal_m'] < 0.05
    assert abs(go_to_pose['final_heading_error_to_goal_deg']) < 2.0
    assert go_to_pose['time_to_goal_s'] < 1.2 * math.hypot(40.0, 40.0) / 1.2
    table = capsys.readouterr().out
    assert f'Results in {tmp_path}' in table
    assert 'profile' in table and 'go_to_pose' in table


@pytest.mark.e2e
def test_teleop_stop_saves_the_run_and_start_begins_a_new_one_in_a_new_folder(tmp_path):
    keys = StopStartKeys()
    try:
        assert run_demo(tmp_path, 'teleop', 'speed:=0.5', key_source=keys) == 0
    finally:
        keys.close()
    assert not keys.pending  # both services were called, and the demo ran on after Stop
    runs = sorted(path for path in (tmp_path / 'teleop').iterdir() if path.name != 'latest')
    assert len(runs) == 2, runs
    first, second = (json.loads((run / 'teleop_metrics.json').read_text()) for run in runs)
    assert first['samples'] > 10 and second['samples'] >= 2
    assert second['sim_start_time_s'] == 0.0  # a new run from initial_pose at time 0


@pytest.mark.e2e
def test_teleop_drives_with_injected_keys_and_saves_on_quit(tmp_path):
    keys = ScriptedKeys(hold_polls=10)
    assert run_demo(tmp_path, 'teleop', 'speed:=0.5', key_source=keys) == 0
    assert keys.polls > keys.hold_polls
    run = latest_run(tmp_path, 'teleop')
    assert (run / 'teleop_trajectory.png').stat().st_size > 0
    assert (run / 'teleop_trajectory.csv').stat().st_size > 0
    assert not (run / 'teleop_error.png').exists()
    metrics = read_metrics(tmp_path, 'teleop')
    assert metrics['path_length_sim_m'] > 0.1


class SpeedWindowUser:
    """
    A person at the speed window of ``p3dx_demo teleop gui:=true``: sets 0.9 m/s, then drives.

    ``operate`` runs in the Qt thread (a QTimer): it finds the window and types the speed
    once the controls are alive. ``poll`` is the key source, in the executor's thread: no
    key until the teleop node has confirmed the new speed, then ``up``, then Ctrl-C.
    """

    def __init__(self, speed_m_s=0.9, drive_polls=40):
        self.speed_m_s, self.drive_polls = speed_m_s, drive_polls
        self.window = None
        self.polls = self.driven = 0

    def operate(self):
        from p3dx_kinematics.gui.speed_window import SpeedWindow
        from PyQt5.QtWidgets import QApplication
        if self.window is None:
            windows = [widget for widget in QApplication.topLevelWidgets()
                       if isinstance(widget, SpeedWindow) and widget.isVisible()]
            if windows and windows[0].speed_controls_enabled:
                self.window = windows[0]
                self.window.spin_box.setValue(self.speed_m_s)

    def poll(self):
        self.polls += 1
        if self.polls > 5000:  # a safety net: quit whatever happened
            return [KEY_CTRL_C]
        if self.window is None or self.window.confirmed_speed != self.speed_m_s:
            return []
        self.driven += 1
        return [KEY_UP] if self.driven <= self.drive_polls else [KEY_CTRL_C]


@pytest.mark.e2e
def test_teleop_with_gui_drives_at_the_speed_set_in_the_window(tmp_path, qt_app):
    from PyQt5.QtCore import QTimer
    user = SpeedWindowUser()
    timer = QTimer()
    timer.timeout.connect(user.operate)
    timer.start(50)
    try:
        assert run_demo(tmp_path, 'teleop', 'gui:=true', 'speed:=0.3', key_source=user) == 0
    finally:
        timer.stop()
    assert user.driven > user.drive_polls, 'the window never set the speed'
    assert not user.window.isVisible()  # closed with the scenario
    trajectory = latest_run(tmp_path, 'teleop') / 'teleop_trajectory.csv'
    header = trajectory.read_text().splitlines()[0].split(',')
    speeds = np.genfromtxt(trajectory, delimiter=',', skip_header=1)[:, header.index('sim_v_m_s')]
    assert np.nanmax(speeds) == pytest.approx(0.9, abs=0.01)


def test_gui_without_the_teleop_scenario_is_refused(tmp_path, capsys):
    assert run_demo(tmp_path, 'profile', 'gui:=true') == 2
    assert 'gui:=true: the speed GUI changes the teleop speed' in capsys.readouterr().err
    assert not (tmp_path / 'profile').exists()


def test_a_bad_profile_exits_2_before_anything_runs(tmp_path, capsys):
    profile = tmp_path / 'bad_profile.txt'
    profile.write_text('2\n1 1 1\n')
    assert run_demo(tmp_path / 'results', 'profile', f'profile:={profile}') == 2
    error = capsys.readouterr().err
    assert 'bad_profile.txt' in error and 'line' in error
    assert not (tmp_path / 'results').exists() or not any((tmp_path / 'results').iterdir())


def test_teleop_without_a_terminal_says_so_and_exits_2(tmp_path, capsys):
    assert run_demo(tmp_path, 'teleop') == 2
    assert 'interactive terminal' in capsys.readouterr().err


def test_an_unwritable_results_dir_exits_2_before_anything_runs(tmp_path, capsys):
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a folder')
    assert run_demo(blocker / 'results', 'profile') == 2
    assert str(blocker / 'results') in capsys.readouterr().err


def test_goal_and_start_take_number_expressions_and_errors_name_the_argument(capsys):
    options = demo_arguments.build_argument_parser().parse_args(
        demo_arguments.launch_style_to_options(
            ['go_to_pose', 'theta:=-3*pi/4', 'x:=2', 'start:=1,-0.5,pi']))
    demo_arguments.check_options(options)
    assert (options.x, options.y, options.theta) == pytest.approx((2.0, 40.0, -3 * math.pi / 4))
    assert options.start == pytest.approx((1.0, -0.5, math.pi))
    assert demo.main(['p3dx_demo', 'go_to_pose', 'theta:=pj', 'show:=false']) == 2
    assert 'theta:=pj' in capsys.readouterr().err
    assert demo.main(['p3dx_demo', 'go_to_pose', 'start:=1,2', 'show:=false']) == 2
    assert 'start:=1,2: expected x,y,theta' in capsys.readouterr().err


def test_video_true_writes_run_mp4_after_the_data_files_and_figures(tmp_path):
    # A goal 1.5 m behind the start (0, 0, -pi): a run of a few seconds.
    assert run_demo(tmp_path, 'go_to_pose', 'x:=1.5', 'y:=0', 'theta:=0', 'video:=true') == 0
    folder = latest_run(tmp_path, 'go_to_pose')
    video_path = folder / 'run.mp4'
    metrics = read_metrics(tmp_path, 'go_to_pose')
    data = [folder / f'go_to_pose_{kind}' for kind in
            ('trajectory.csv', 'metrics.json', 'trajectory.png', 'error.png')]
    assert all(path.stat().st_mtime_ns <= video_path.stat().st_mtime_ns for path in data)
    meta = next(imageio_ffmpeg().read_frames(str(video_path)))
    assert meta['codec'] == 'h264' and meta['size'] == (1280, 720)
    # 20 fps, real speed: the sim duration plus at most two frames.
    # the run, then its last frame held for 2 s
    assert metrics['sim_duration_s'] + 2.0 < meta['duration'] <= metrics['sim_duration_s'] + 2.1
    assert not list(folder.glob('.*.tmp'))
