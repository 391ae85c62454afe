"""
Never lose a run, refuse every bad input (issue 15), as a user meets it: real processes.

Each test starts the console scripts as a user does, sends real signals to the real
process (Ctrl-C is SIGINT, closing the terminal SIGHUP, ``kill`` SIGTERM) once the run is
under way, and reads what is on disk afterwards. The runs are real time, so that a signal
finds them in the middle. Each signal is sent when the process is in the state it is meant
for, as the process or the ROS graph shows it (a log line, the simulator's /clock, a
lockstep membership): the waits are on events, and their limits are safety nets.
"""

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from console_process import ConsoleProcess
from p3dx_kinematics.ros.lockstep import MEMBERSHIP_TOPIC
from p3dx_kinematics.ros.qos import LATCHED_QOS
from p3dx_sim.ros.clock_guard import WINDOW_S
import pytest
import rclpy
from ros_harness import clock_listener, latest_run, Listener, make_executor, sim_time_s
from std_msgs.msg import String
from std_srvs.srv import Trigger

BIN = Path(sys.executable).parent
pytestmark = pytest.mark.e2e
# Each of these seconds of wall time is a safety net against a hung process.
START_LIMIT_S = 60.0
END_LIMIT_S = 60.0
UNDER_WAY_S = 1.0
"""Sim time [s] driven before the first signal: a run with something to save."""
STILL_FINISHING = 'still finishing'
"""What the SignalLatch says of a second signal: the process counted it and goes on saving."""


@pytest.fixture
def processes():
    """Collect Process objects; kill whatever a failed test left running."""
    started = []
    yield started
    for process in reversed(started):
        process.close()


def start(processes, tmp_path, name, *arguments):
    process = ConsoleProcess(tmp_path, name, *arguments)
    processes.append(process)
    return process


def wait_for_sim_time(context, time_s):
    """Return once the simulator's /clock has reached ``time_s`` (assert it does)."""
    clock = clock_listener(context)
    assert clock.wait_for(lambda clocks: clocks and sim_time_s(clocks[-1]) >= time_s), \
        'the simulation did not get under way'


def send_signals(process, signals, saving):
    """
    Send ``signals`` to ``process`` one by one, each in the state it is meant for.

    The first ends the run. Each further one is meant for a process that is saving, and goes
    once the one before has shown its effect: ``saving()`` true after the first, the latch's
    "still finishing" line after the second; two of the same signal that reach a busy
    process together count as one. A process that has ended meanwhile gets no more.
    """
    process.signal(signals[0])
    for sent, number in enumerate(signals[1:], start=1):
        shown = saving if sent == 1 else (
            lambda sent=sent: process.stderr.count(STILL_FINISHING) >= sent - 1)
        if not process.ended_or(shown):
            return
        process.signal(number)


def demo_go_to_pose(processes, tmp_path, results, context):
    """Start p3dx_demo go_to_pose at real time; return it once the robot has driven a while."""
    demo = start(processes, tmp_path, 'p3dx_demo', 'go_to_pose', 'show:=false',
                 'real_time_factor:=1', f'results_dir:={results}')
    demo.wait_for('start [')
    # In lockstep: every node of the demo has answered each sample up to this time.
    wait_for_sim_time(context, UNDER_WAY_S)
    return demo


def demo_is_saving(demo):
    """Return the condition that p3dx_demo logs once a signal has ended its run."""
    return lambda: 'interrupted, saving what was recorded' in demo.stderr


def metrics(results, scenario):
    return json.loads((latest_run(results, scenario) / f'{scenario}_metrics.json').read_text())


def assert_no_traceback(process):
    assert 'Traceback' not in process.stderr and 'rosout' not in process.stderr, process.stderr


# ---- 1, 2 and SIGTERM: p3dx_demo saves after any signal, data first ----------------------

@pytest.mark.parametrize('signals, code', [
    ((signal.SIGINT, signal.SIGINT), 130),  # Ctrl-C twice, the second while it saves
    ((signal.SIGHUP,), 129),                # the terminal closed
    ((signal.SIGTERM,), 143),               # kill
])
def test_p3dx_demo_saves_the_whole_run_after_signals_and_exits_128_plus_the_signal(
        processes, tmp_path, ros_context, signals, code):
    results = tmp_path / 'R'
    demo = demo_go_to_pose(processes, tmp_path, results, ros_context)
    send_signals(demo, signals, demo_is_saving(demo))
    assert demo.end() == code
    assert_no_traceback(demo)
    for suffix in ('trajectory.csv', 'metrics.json', 'trajectory.png', 'error.png'):
        assert (latest_run(results, 'go_to_pose') / f'go_to_pose_{suffix}').stat().st_size > 0
    saved = metrics(results, 'go_to_pose')
    assert saved['interrupted'] == signal.Signals(signals[0]).name
    assert saved['outcome'] == 'interrupted'
    assert saved['samples'] > 10


def test_a_third_ctrl_c_aborts_the_figures_but_the_csv_and_json_are_on_disk(
        processes, tmp_path, ros_context):
    results = tmp_path / 'R'
    demo = demo_go_to_pose(processes, tmp_path, results, ros_context)
    send_signals(demo, (signal.SIGINT,) * 3, demo_is_saving(demo))
    assert demo.end() == 130
    assert_no_traceback(demo)
    assert metrics(results, 'go_to_pose')['interrupted'] == 'SIGINT'
    run = latest_run(results, 'go_to_pose')
    lines = (run / 'go_to_pose_trajectory.csv').read_text().splitlines()
    assert len(lines) > 10 and lines[0].startswith('t_s')
    assert not list(run.glob('.*.tmp')), 'a half-written file was left'


# ---- 1, 2: standalone path_plotter -----------------------------------------------------

@pytest.mark.parametrize('signals', [
    (signal.SIGINT, signal.SIGINT),
    (signal.SIGHUP,),
    (signal.SIGINT, signal.SIGINT, signal.SIGINT),
])
def test_standalone_path_plotter_saves_the_data_whatever_signals_come(
        processes, tmp_path, ros_context, signals):
    results = tmp_path / 'R'
    namespace = '/plotter_signals'
    ros = ['--ros-args', '-r', f'__ns:={namespace}']
    # The simulator waits for path_plotter, a lockstep client: it records every sample.
    simulator = start(processes, tmp_path, 'simulator', *ros, '-p', 'wait_for_clients:=1')
    plotter = start(processes, tmp_path, 'path_plotter', *ros, '-p', 'scenario:=teleop',
                    '-p', f'results_dir:={results}', '-p', 'show:=false')
    membership = Listener(ros_context, String, f'{namespace}/{MEMBERSHIP_TOPIC}',
                          LATCHED_QOS)
    wait_for_sim_time(ros_context, UNDER_WAY_S)
    # Its shutdown leaves lockstep, then saves: the state the second signal is meant for.
    send_signals(plotter, signals, lambda: membership.wait_for(
        lambda said: any(msg.data.startswith('leave ') for msg in said), 0.01))
    code = plotter.end()
    simulator.signal(signal.SIGINT)
    assert simulator.end() == 0
    assert_no_traceback(plotter)
    # A node that runs until it is stopped exits 0 on a signal, unless a third one, counted
    # while it saves, aborts the rest: then 130, and the figures may be missing.
    aborted = 'aborting once the data files are written' in plotter.stderr \
        or ': aborted' in plotter.stderr
    assert aborted <= (len(signals) == 3)
    assert code == (130 if aborted else 0), plotter.stderr
    assert metrics(results, 'teleop')['samples'] >= UNDER_WAY_S * 50  # 50 Hz of sim time
    run = latest_run(results, 'teleop')
    assert (run / 'teleop_trajectory.csv').stat().st_size > 0
    if not aborted:
        assert (run / 'teleop_trajectory.png').stat().st_size > 0


# ---- 5: standalone scenario nodes say they were interrupted ------------------------------

@pytest.mark.parametrize('scenario, command, started, number', [
    ('go_to_pose', ['go_to_pose', '40', '40', '1.57'], 'start [', signal.SIGINT),
    ('go_to_pose', ['go_to_pose', '40', '40', '1.57'], 'start [', signal.SIGHUP),
    ('profile', ['profile_follower'], 'profile starts', signal.SIGTERM),
    ('profile', ['profile_follower'], 'profile starts', signal.SIGHUP),
])
def test_an_interrupted_scenario_node_exits_128_plus_the_signal_and_the_metrics_say_so(
        processes, tmp_path, ros_context, scenario, command, started, number):
    results = tmp_path / 'R'
    namespace = f'/interrupted_{scenario}'
    ros = ['--ros-args', '-r', f'__ns:={namespace}']
    simulator = start(processes, tmp_path, 'simulator', *ros, '-p', 'wait_for_clients:=2')
    plotter = start(processes, tmp_path, 'path_plotter', *ros, '-p', f'scenario:={scenario}',
                    '-p', f'results_dir:={results}', '-p', 'show:=false')
    node = start(processes, tmp_path, *command, *ros)
    node.wait_for(started)
    wait_for_sim_time(ros_context, UNDER_WAY_S)
    # Its record is out on the graph (latched). path_plotter may not have discovered the
    # node yet (discovery takes seconds on a loaded machine): the node then waits for it.
    record = Listener(ros_context, String, f'{namespace}/scenario_info', LATCHED_QOS)
    assert record.wait_for(lambda infos: infos), 'no scenario_info from the scenario node'
    node.signal(number)
    assert node.end() == 128 + number
    assert 'interrupted' in node.stderr
    assert_no_traceback(node)
    # The user then stops the simulation (p3dx_ctl stop): path_plotter saves the run once
    # the scenario's final record is in, which it waits for, at once: the record's end_s
    # says where ideal_odom ended, while odom went on until the stop.
    stop_simulation(ros_context, namespace)
    plotter.wait_for(' saved (stopped)', END_LIMIT_S)
    assert 'saving the run as it is' not in plotter.stderr, plotter.stderr
    plotter.signal(signal.SIGINT)
    assert plotter.end() == 0
    simulator.signal(signal.SIGINT)
    assert simulator.end() == 0
    assert metrics(results, scenario).get('interrupted') == signal.Signals(number).name, \
        plotter.stderr


def stop_simulation(context, namespace):
    """Call ``namespace/p3dx_sim/stop`` from the test process, as ``p3dx_ctl stop`` does."""
    node = rclpy.create_node('test_stopper', context=context)
    client = node.create_client(Trigger, f'{namespace}/p3dx_sim/stop')
    assert client.wait_for_service(timeout_sec=START_LIMIT_S)
    future = client.call_async(Trigger.Request())
    make_executor(context, node).spin_until_future_complete(future, timeout_sec=END_LIMIT_S)
    assert future.done() and future.result().success


# ---- 3, 4, 6, 8: p3dx_demo refuses before anything runs ---------------------------------

def run_demo(*arguments):
    return subprocess.run([str(BIN / 'p3dx_demo'), 'go_to_pose', 'show:=false', *arguments],
                          capture_output=True, text=True, timeout=120)


def test_p3dx_demo_refuses_ros_args_results_dir_with_one_line_naming_it(tmp_path):
    wanted = tmp_path / 'X'
    done = run_demo(f'results_dir:={tmp_path / "R"}', '--ros-args', '-p',
                    f'results_dir:={wanted}')
    assert done.returncode == 2
    errors = [line for line in done.stderr.splitlines() if 'error' in line]
    assert len(errors) == 1 and f'results_dir:={wanted}' in errors[0], done.stderr
    assert 'running' not in done.stderr  # the simulator never ran
    assert not wanted.exists() and not any((tmp_path / 'R').iterdir())


def test_p3dx_demo_refuses_a_misspelt_parameter_and_names_the_right_one(tmp_path):
    done = run_demo(f'results_dir:={tmp_path}', '--ros-args', '-p', 'kalpha:=20')
    assert done.returncode == 2
    assert 'kalpha:=20' in done.stderr and 'did you mean k_alpha?' in done.stderr
    assert 'Traceback' not in done.stderr


@pytest.mark.parametrize('value', ['-1', '0', 'nan'])
def test_p3dx_demo_refuses_a_timeout_that_is_not_positive_before_anything_starts(
        tmp_path, value):
    done = run_demo(f'results_dir:={tmp_path}', f'timeout:={value}')
    assert done.returncode == 2
    assert f'timeout:={value}' in done.stderr
    assert 'p3dx_sim' not in done.stderr  # no node was made


@pytest.mark.skipif(os.geteuid() != 0,
                    reason='the case of root, to whom the permission bits of /proc say yes')
def test_an_impossible_results_dir_is_refused_before_the_run_even_for_root():
    done = run_demo('results_dir:=/proc/forbidden')
    assert done.returncode == 2
    assert '/proc/forbidden' in done.stderr and 'running' not in done.stderr


def test_standalone_path_plotter_with_an_impossible_results_dir_exits_2(tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a folder')
    done = subprocess.run([str(BIN / 'path_plotter'), '--ros-args', '-p',
                           f'results_dir:={blocker / "R"}', '-p', 'show:=false'],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert str(blocker / 'R') in done.stderr and 'Traceback' not in done.stderr


# ---- 8: every node warns about a parameter it does not declare ---------------------------

@pytest.mark.parametrize('command, given, closest', [
    (['simulator'], 'wheel_radiu:=0.1', 'wheel_radius'),
    (['path_plotter', '--ros-args', '-p', 'show:=false'], 'results_dri:=/tmp/x',
     'results_dir'),
])
def test_a_misspelt_parameter_is_warned_about_with_the_closest_declared_name(
        processes, tmp_path, command, given, closest):
    arguments = command[1:] if '--ros-args' in command else ['--ros-args']
    node = start(processes, tmp_path, command[0], *arguments, '-p', given,
                 '-r', '__ns:=/misspelt')
    name = given.split(':=')[0]
    node.wait_for(f'did you mean {closest}?')
    node.signal(signal.SIGINT)
    assert node.end() == 0
    assert node.stderr.count(f'parameter {name} ') == 1


# ---- 7: one simulator per ROS domain ---------------------------------------------------

def test_a_second_simulator_exits_2_naming_both_and_the_domain_and_the_first_runs_on(
        processes, tmp_path):
    first = start(processes, tmp_path, 'simulator', '--ros-args', '-r', '__ns:=/robot1')
    first.wait_for('simulator running')
    # Past its own watch: the first one now knows that whoever appears is the newcomer.
    time.sleep(WINDOW_S + 0.5)
    domain = os.environ['ROS_DOMAIN_ID']
    for namespace, extra in (('/robot2', ['-p', 'real_time_factor:=0', '-p',
                                          'wait_for_clients:=2']),
                             ('/robot1', [])):
        second = start(processes, tmp_path, 'simulator', '--ros-args', '-r',
                       f'__ns:={namespace}', *extra)
        assert second.end() == 2
        message = second.stderr
        assert f'ROS_DOMAIN_ID {domain}' in message and '/robot1/p3dx_sim' in message
        assert f'namespace {namespace}' in message and 'Traceback' not in message
    assert first.popen.poll() is None, first.stderr
    first.signal(signal.SIGINT)
    assert first.end() == 0
    assert 'another simulator' not in first.stderr


@pytest.mark.e2e
def test_a_third_signal_to_path_plotter_stops_its_video_between_frames(tmp_path):
    """Standalone path_plotter renders in its main thread: no traceback, no partial video."""
    def start(*argv):
        return subprocess.Popen([str(BIN / argv[0]), *argv[1:]], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True)
    simulator = start('simulator', '--ros-args', '-p', 'wait_for_clients:=2', '-p',
                      'real_time_factor:=0', '-p', 'initial_pose:=[0.0, 0.0, -3.14159]')
    plotter = start('path_plotter', '--ros-args', '-p', 'scenario:=go_to_pose', '-p',
                    'show:=false', '-p', 'video:=true', '-p', f'results_dir:={tmp_path}')
    try:
        # The default task: 53 s of sim time, a video of some seconds to render.
        assert subprocess.run([str(BIN / 'go_to_pose')], capture_output=True,
                              timeout=END_LIMIT_S).returncode == 0
        deadline = time.monotonic() + END_LIMIT_S  # a safety net, not a measured time
        while not list(tmp_path.glob('go_to_pose/*/.run.mp4.*.tmp')):
            assert time.monotonic() < deadline and plotter.poll() is None, 'no video started'
            time.sleep(0.01)
        # Three signals while it renders (seconds of it). Two different ones cannot merge
        # into one on the way, as two of the same kind can; the third goes once the latch
        # has said it counted the second.
        plotter.send_signal(signal.SIGINT)
        plotter.send_signal(signal.SIGTERM)
        said = ''
        while STILL_FINISHING not in said:
            line = plotter.stdout.readline()
            assert line, f'ended before the third signal:\n{said}'
            said += line
        plotter.send_signal(signal.SIGINT)
        output, _ = plotter.communicate(timeout=END_LIMIT_S)
        output = said + output
    finally:
        for process in (plotter, simulator):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
            process.communicate(timeout=END_LIMIT_S)
    assert plotter.returncode == 130, output
    assert 'Traceback' not in output and 'Exception in' not in output, output
    assert 'aborted by a signal' in output
    run = latest_run(tmp_path, 'go_to_pose')
    assert {path.name for path in run.iterdir()} == {
        'go_to_pose_trajectory.csv', 'go_to_pose_metrics.json', 'go_to_pose_trajectory.png',
        'go_to_pose_error.png', 'go_to_pose_controller.png', 'bag'}
