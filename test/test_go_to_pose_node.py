"""Specification of the go_to_pose node, against a tiny kinematic fake of the simulator."""

import json
import math
import os
import signal
import subprocess
import sys
import time

from fakes import FakeSimulator, STEP_S
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.nodes.go_to_pose import GoToPoseNode, main, positional_goal
from p3dx_kinematics.ros.messages import pose_from_odometry, quaternion_to_yaw
import pytest
from rclpy.parameter import Parameter
from ros_harness import end_process, latest_run, make_executor, sim_time_override, \
    spin_until


def run_scenario(ros_context, node_kwargs, start=(0.0, 0.0, 0.0), max_steps=3000,
                 serve_stop=True):
    """
    Step the fake until the node finishes; return (node, fake).

    ``serve_stop``: True, False (no p3dx_sim/stop) or 'refuse' (it answers success false).
    """
    fake = FakeSimulator(ros_context, node_kwargs.get('namespace', ''), initial_pose=start,
                         services=('stop',) if serve_stop else (),
                         refused=('stop',) if serve_stop == 'refuse' else ())
    overrides = [sim_time_override()] + node_kwargs.pop('parameter_overrides', [])
    node = GoToPoseNode(context=ros_context, parameter_overrides=overrides, **node_kwargs)
    executor = make_executor(ros_context, fake, node)
    assert spin_until(executor, lambda: fake.count_subscribers('odom') > 0
                      and fake.count_publishers('cmd_vel') > 0, 5.0)
    for _ in range(max_steps):
        seen = fake.answers
        fake.step()
        # The last sample gets no answer: the node calls p3dx_sim/stop instead.
        spin_until(executor, lambda: fake.answers > seen or node.finished.done(), 1.0)
        if node.finished.done():
            break
    spin_until(executor, lambda: node.finished.done() and fake.infos
               and fake.infos[-1]['metrics'], 7.0)
    for _ in range(5):
        executor.spin_once(timeout_sec=0.01)
    executor.shutdown()
    return node, fake


def test_reaches_a_goal_stops_the_sim_and_reports_metrics(ros_context):
    goal = Parameter('goal', Parameter.Type.DOUBLE_ARRAY, [1.5, 1.0, math.pi / 2])
    node, fake = run_scenario(ros_context, {'parameter_overrides': [goal]}, (0.2, -0.1, 0.3))
    assert node.finished.done() and node.exit_code == 0
    assert fake.stop_calls == 1
    assert math.hypot(fake.pose[0] - 1.5, fake.pose[1] - 1.0) < 0.05
    assert abs(fake.pose[2] - math.pi / 2) < math.radians(2.0)
    assert fake.twist == (0.0, 0.0)
    metrics = fake.infos[-1]['metrics']
    assert fake.infos[-1]['scenario'] == 'go_to_pose'
    assert '1.5' in fake.infos[-1]['title'] and 'k_rho' in fake.infos[-1]['title']
    assert metrics['goal_reached'] is True and metrics['timed_out'] is False
    assert metrics['final_distance_to_goal_m'] < 0.05
    assert abs(metrics['final_heading_error_to_goal_deg']) < 2.0
    assert 0.0 < metrics['time_to_goal_s'] < 20.0
    # The goal pose is latched in the odom frame.
    goal_msg = fake.goal_poses[-1]
    assert goal_msg.header.frame_id == 'odom'
    assert (goal_msg.pose.position.x, goal_msg.pose.position.y) == (1.5, 1.0)
    assert quaternion_to_yaw(goal_msg.pose.orientation) == pytest.approx(math.pi / 2)


def test_ideal_odom_starts_at_the_first_odom_and_tracks_the_exact_model(ros_context):
    goal = Parameter('goal', Parameter.Type.DOUBLE_ARRAY, [1.0, 0.5, 0.0])
    node, fake = run_scenario(ros_context, {'parameter_overrides': [goal]}, (0.3, 0.2, -0.5))
    first = pose_from_odometry(fake.ideal[0])
    assert first == pytest.approx((0.3, 0.2, -0.5), abs=1e-9)
    assert node.start_pose == pytest.approx((0.3, 0.2, -0.5))
    # The fake integrates the same commands exactly: the ideal pose equals the odom one.
    last = pose_from_odometry(fake.ideal[-1])
    assert last[:2] == pytest.approx(fake.pose[:2], abs=1e-6)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in fake.ideal]
    assert stamps == sorted(stamps) and stamps[0] == pytest.approx(STEP_S)


def test_replay_ideal_model_replays_the_commands_open_loop(ros_context):
    params = [Parameter('goal', Parameter.Type.DOUBLE_ARRAY, [1.0, 0.5, 0.0]),
              Parameter('ideal_model', value='replay')]
    node, fake = run_scenario(ros_context, {'parameter_overrides': params}, (0.3, 0.2, -0.5))
    assert node.twin is None
    assert fake.infos[-1]['exact_label'].startswith('open-loop replay')
    assert fake.infos[-1]['metrics']['ideal_model'] == 'replay'
    # The fake robot follows its commands exactly, so the replay is its own path.
    last = pose_from_odometry(fake.ideal[-1])
    assert last[:2] == pytest.approx(fake.pose[:2], abs=1e-6)


def test_timeout_stops_the_robot_and_exits_1(ros_context):
    params = [Parameter('goal', Parameter.Type.DOUBLE_ARRAY, [30.0, 0.0, 0.0]),
              Parameter('timeout', Parameter.Type.DOUBLE, 1.0)]
    node, fake = run_scenario(ros_context, {'parameter_overrides': params})
    assert node.exit_code == 1
    assert fake.stop_calls == 1 and fake.twist == (0.0, 0.0)
    metrics = fake.infos[-1]['metrics']
    assert metrics['timed_out'] is True and metrics['goal_reached'] is False
    assert fake.time_s == pytest.approx(1.0, abs=0.1)


def start_driving(ros_context, steps=30):
    """Return (node, fake, executor) after ``steps`` steps towards a goal 5 m ahead."""
    fake = FakeSimulator(ros_context)
    node = GoToPoseNode(context=ros_context, parameter_overrides=[
        sim_time_override(), Parameter('goal', value=[5.0, 0.0, 0.0])])
    executor = make_executor(ros_context, fake, node)
    assert spin_until(executor, lambda: fake.count_subscribers('odom') > 0, 5.0)
    fake.set_state('running')
    for _ in range(steps):
        seen = fake.answers
        fake.step()
        spin_until(executor, lambda: fake.answers > seen, 1.0)
    assert fake.twist[0] > 0.1  # driving
    return node, fake, executor


@pytest.mark.parametrize('event', ['stopped', 'reset'])
def test_a_sim_stop_or_reset_mid_run_stops_the_robot_and_exits_1(ros_context, event):
    node, fake, executor = start_driving(ros_context)
    if event == 'stopped':
        fake.set_state('stopped')
    else:
        fake.reset((0.0, 0.0, 0.0))
        fake.step()
    try:
        assert spin_until(executor, node.finished.done, 5.0)
        assert spin_until(executor, lambda: fake.twist == (0.0, 0.0), 5.0)
        assert node.exit_code == 1 and fake.stop_calls == 0
        assert spin_until(executor, lambda: 'aborted' in fake.infos[-1]['metrics'], 5.0)
        metrics = fake.infos[-1]['metrics']
        assert metrics['goal_reached'] is False and metrics['timed_out'] is False
        assert ('stopped' if event == 'stopped' else 'reset') in metrics['aborted']
    finally:
        executor.shutdown()


def test_ctrl_c_sends_a_zero_twist_before_the_process_exits(ros_context):
    fake = FakeSimulator(ros_context, '/sigint')
    executor = make_executor(ros_context, fake)
    script = os.path.join(os.path.dirname(sys.executable), 'go_to_pose')
    process = subprocess.Popen([script, '5', '0', '0', '--ros-args', '-r', '__ns:=/sigint'],
                               stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30.0
        while fake.twist[0] < 0.1 and time.monotonic() < deadline:
            fake.step()
            spin_until(executor, lambda: False, 0.01)
        assert fake.twist[0] > 0.1, 'go_to_pose never drove'
        process.send_signal(signal.SIGINT)
        assert spin_until(executor, lambda: fake.twist == (0.0, 0.0), 10.0)
        assert process.wait(timeout=10) == 130  # interrupted: 128 + SIGINT
        assert 'Traceback' not in process.stderr.read()
    finally:
        end_process(process)
        executor.shutdown()


def test_parameters_cannot_change_after_start(ros_context):
    node = GoToPoseNode(context=ros_context, parameter_overrides=[sim_time_override()])
    for name, value in (('k_rho', -5.0), ('goal', [1.0, 2.0, 3.0]), ('use_sim_time', False)):
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful and 'read-only' in result.reason
    assert node.get_parameter('k_rho').value == pytest.approx(node.gains.k_rho)
    node.destroy_node()


def test_missing_stop_service_only_warns_and_finishes(ros_context):
    goal = Parameter('goal', Parameter.Type.DOUBLE_ARRAY, [0.0, 0.0, 0.5])
    # A namespace of its own, so no stop service of another test can be discovered.
    node, fake = run_scenario(ros_context, {'parameter_overrides': [goal],
                                            'namespace': 'no_sim_stop'}, serve_stop=False)
    assert node.finished.done() and node.exit_code == 0
    assert fake.infos[-1]['metrics']['goal_reached'] is True


def test_a_refused_stop_is_a_warning_and_the_robot_is_left_standing(ros_context, capfd):
    # Out of time while driving: the last command is not zero.
    overrides = [Parameter('goal', Parameter.Type.DOUBLE_ARRAY, [5.0, 0.0, 0.0]),
                 Parameter('timeout', Parameter.Type.DOUBLE, 0.5)]
    node, fake = run_scenario(ros_context, {'parameter_overrides': overrides,
                                            'namespace': 'refused_sim_stop'},
                              serve_stop='refuse')
    assert fake.stop_calls == 1
    assert node.finished.done() and node.exit_code == 1
    # The simulation goes on: the answer to the last sample is the zero command.
    assert fake.twist == (0.0, 0.0)
    assert 'p3dx_sim/stop refused: not now; finishing anyway' in capfd.readouterr().err


def test_positional_goal_overrides_the_parameter(ros_context):
    params = [sim_time_override(),
              Parameter('goal', Parameter.Type.DOUBLE_ARRAY, [9.0, 9.0, 0.0])]
    node = GoToPoseNode(goal_override=positional_goal(['go_to_pose', '10', '5', '1.57']),
                        context=ros_context, parameter_overrides=params)
    assert node.goal == pytest.approx((10.0, 5.0, 1.57))
    node.destroy_node()


@pytest.mark.parametrize('argv', [
    ['go_to_pose', '1', '2'], ['go_to_pose', '1', 'x', '2'], ['go_to_pose', '1', '2', 'nan'],
    ['go_to_pose', '1', '2', '3', '4']])
def test_bad_positional_goal_is_an_input_error(argv):
    with pytest.raises(InputError, match='goal'):
        positional_goal(argv)


def test_positional_goal_ignores_ros_arguments():
    argv = ['go_to_pose', '1', '-2', '0.5', '--ros-args', '-p', 'k_rho:=2.0']
    assert positional_goal(argv) == pytest.approx((1.0, -2.0, 0.5))
    assert positional_goal(['go_to_pose', '--ros-args', '-p', 'k_rho:=2.0']) is None


@pytest.mark.parametrize('name, value, fragment', [
    ('ideal_model', 'exact', 'twin, replay'),
    ('k_beta', 0.5, 'k_beta < 0'),
    ('k_alpha', 0.5, 'k_alpha - k_rho'),
    ('goal', [1.0, 2.0], 'goal'),
])
def test_bad_parameters_are_refused_before_moving(ros_context, name, value, fragment):
    param = Parameter(name, value=value)
    with pytest.raises(InputError, match=fragment):
        GoToPoseNode(context=ros_context,
                     parameter_overrides=[sim_time_override(), param])


def test_integer_goal_parameter_is_accepted(ros_context):
    node = GoToPoseNode(context=ros_context, parameter_overrides=[
        sim_time_override(), Parameter('goal', Parameter.Type.INTEGER_ARRAY, [10, 5, 0])])
    assert node.goal == (10.0, 5.0, 0.0)
    node.destroy_node()


@pytest.mark.parametrize('goal', [[1.0, 2.0], 'far away', [1.0, float('nan'), 0.0]])
def test_goal_parameter_that_is_not_three_finite_numbers_is_refused(ros_context, goal):
    with pytest.raises(InputError, match='parameter goal'):
        GoToPoseNode(context=ros_context, parameter_overrides=[
            sim_time_override(), Parameter('goal', value=goal)])


def test_wrong_parameter_type_is_an_input_error(ros_context):
    with pytest.raises(InputError, match='k_rho'):
        GoToPoseNode(context=ros_context, parameter_overrides=[
            sim_time_override(), Parameter('k_rho', Parameter.Type.STRING, 'fast')])


def test_main_with_a_bad_goal_returns_2(capsys):
    assert main(['go_to_pose', '1', '2']) == 2
    assert 'three numbers' in capsys.readouterr().err


def test_console_script_with_a_bad_goal_exits_2():
    script = os.path.join(os.path.dirname(sys.executable), 'go_to_pose')
    if not os.path.exists(script):
        pytest.skip('go_to_pose console script not installed')
    completed = subprocess.run([script, '1', '2'], capture_output=True, text=True, timeout=30)
    assert completed.returncode == 2
    assert 'goal' in completed.stderr and 'Traceback' not in completed.stderr


def _run_with_simulator(ros_context, tmp_path, goal_override=None, goal_parameter=None,
                        wall_timeout_s=120.0):
    """Run SimulatorNode + GoToPoseNode + PathPlotterNode in one executor until saved."""
    simulator_node = pytest.importorskip('p3dx_sim.ros.simulator_node')
    path_plotter = pytest.importorskip('p3dx_kinematics.nodes.path_plotter')
    sim = simulator_node.SimulatorNode(context=ros_context, parameter_overrides=[
        Parameter('initial_pose', value=[0.0, 0.0, -math.pi]),
        Parameter('real_time_factor', value=0.0)])
    overrides = [sim_time_override()]
    if goal_parameter is not None:
        overrides.append(Parameter('goal', value=list(goal_parameter)))
    node = GoToPoseNode(goal_override=goal_override, context=ros_context,
                        parameter_overrides=overrides)
    plotter = path_plotter.PathPlotterNode(context=ros_context, parameter_overrides=[
        sim_time_override(), Parameter('scenario', value='go_to_pose'),
        Parameter('results_dir', value=str(tmp_path)), Parameter('show', value=False)])
    executor = make_executor(ros_context, sim, node, plotter)
    try:
        assert spin_until(executor, lambda: node.finished.done() and plotter.saved_runs,
                          wall_timeout_s)
    finally:
        executor.shutdown()
        # A live simulator would keep its latched `stopped` for the next run's go_to_pose.
        for ended in (sim, node, plotter):
            ended.destroy_node()
    return sim, node, plotter


@pytest.mark.e2e
def test_default_task_reaches_the_goal_on_the_simulator(ros_context, tmp_path):
    sim, node, plotter = _run_with_simulator(ros_context, tmp_path)
    assert node.goal == pytest.approx((40.0, 40.0, math.pi / 2))
    start_x, start_y, start_theta = node.start_pose
    assert (start_x, start_y) == pytest.approx((0.0, 0.0), abs=1e-6)
    assert abs(math.remainder(start_theta + math.pi, 2 * math.pi)) < 1e-6
    assert node.exit_code == 0
    x, y, theta = sim.physics.pose
    assert math.hypot(x - 40.0, y - 40.0) < 0.05
    assert abs(math.remainder(theta - math.pi / 2, 2 * math.pi)) < math.radians(2.0)
    assert sim.state == 'stopped'
    run = latest_run(tmp_path, 'go_to_pose')
    metrics = json.loads((run / 'go_to_pose_metrics.json').read_text())
    assert metrics['goal_reached'] is True and metrics['timed_out'] is False
    assert metrics['final_distance_to_goal_m'] < 0.05
    assert abs(metrics['final_heading_error_to_goal_deg']) < 2.0
    # The benchmark target: at most 1.2 times the straight-line bound.
    assert metrics['time_to_goal_s'] <= 1.2 * math.hypot(40.0, 40.0) / 1.2
    assert (run / 'go_to_pose_trajectory.png').exists()
    assert (run / 'go_to_pose_error.png').exists()
    assert (run / 'go_to_pose_controller.png').exists()
    # ideal_odom is the closed-loop twin: it reaches the goal too, and the robot ends
    # within centimetres of it (measured 0.003 m under the default motor model vrep).
    assert metrics['ideal_model'] == 'twin' and metrics['twin_goal_reached'] is True
    assert metrics['twin_final_distance_to_goal_m'] < 0.05
    assert metrics['exact_model'].startswith('ideal twin')
    assert metrics['final_position_error_m'] < 0.05
    # The events mark the phases: reverse approach from the start, then the final turn.
    labels = [event['label'] for event in metrics['events']]
    assert labels[0] == 'approach, driving backwards' and 'turn in place' in labels[-1]


@pytest.mark.e2e
def test_positional_arguments_and_goal_parameter_give_the_same_goal(ros_context, tmp_path):
    goal = ('2', '1', '1.57')
    _, by_args, _ = _run_with_simulator(
        ros_context, tmp_path / 'args', goal_override=positional_goal(['go_to_pose', *goal]))
    _, by_param, _ = _run_with_simulator(
        ros_context, tmp_path / 'param', goal_parameter=[float(v) for v in goal])
    assert by_args.goal == by_param.goal == pytest.approx((2.0, 1.0, 1.57))
    for node in (by_args, by_param):
        assert node.result['goal_reached'] is True
        assert node.result['final_distance_to_goal_m'] < 0.05
