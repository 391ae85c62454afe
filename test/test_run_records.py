"""
Every way a run ends leaves a record that says so (issue 26): real processes, real signals.

A goal at the start pose ends at once and saves its one-sample run; a run the user stops or
resets with ``p3dx_ctl`` is ``aborted``, with the reason, in p3dx_demo as in separate
processes; a path_plotter paused by SIGSTOP says which samples its record lacks. Each test
starts the console scripts as a user does and waits on what they print (the sim time read
with ``p3dx_ctl odom``, a log line), never on a stretch of wall time; the limits are
safety nets against a hang.
"""

import json
import math
from pathlib import Path
import re
import signal
import subprocess
import sys
import time

from console_process import ConsoleProcess
import numpy as np
import pytest
from ros_harness import latest_run

BIN = Path(sys.executable).parent
pytestmark = pytest.mark.e2e
LIMIT_S = 90.0
"""Safety net [s of wall time] of every wait here."""
ODOM_LINE = re.compile(r'^t\s+(-?[\d.]+) s')


@pytest.fixture
def start(tmp_path):
    """Return a function that starts a Process; kill whatever a failed test left running."""
    started = []

    def start_process(name, *arguments):
        started.append(ConsoleProcess(tmp_path, name, *arguments))
        return started[-1]
    yield start_process
    for process in reversed(started):
        process.close()


class OdomWatcher:
    """
    ``p3dx_ctl odom`` in a process of its own: the simulator's sim time, as a user reads it.

    It ends as a user ends it, with Ctrl-C: exit 0, and not a word about a robot that it
    never drove (issue 26, case 11).
    """

    def __init__(self, namespace):
        self.popen = subprocess.Popen(
            [str(BIN / 'p3dx_ctl'), 'odom', '--ros-args', '-r', f'__ns:=/{namespace}'],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def until(self, time_s):
        """Read odom lines until sim time ``time_s`` [s]; return the time read."""
        deadline = time.monotonic() + LIMIT_S
        for line in self.popen.stdout:
            match = ODOM_LINE.match(line)
            if match and float(match.group(1)) >= time_s:
                return float(match.group(1))
            assert time.monotonic() < deadline, f'sim time never reached {time_s} s'
        raise AssertionError(f'p3dx_ctl odom ended ({self.popen.wait()}) before sim time '
                             f'{time_s} s: {self.popen.stderr.read()}')

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        try:
            if exc_info[0] is None:
                self.popen.send_signal(signal.SIGINT)
                assert self.popen.wait(timeout=LIMIT_S) == 0
                said = self.popen.stderr.read()
                assert 'robot' not in said and 'Traceback' not in said, said
        finally:
            if self.popen.poll() is None:
                self.popen.kill()
                self.popen.wait()
            self.popen.stdout.close()
            self.popen.stderr.close()


def wait_for_sim_time(namespace, time_s):
    """Wait until the simulator's odom reaches ``time_s`` [s]; return the time read."""
    with OdomWatcher(namespace) as watcher:
        return watcher.until(time_s)


def ctl(namespace, verb):
    done = subprocess.run([str(BIN / 'p3dx_ctl'), verb, '--ros-args', '-r',
                           f'__ns:=/{namespace}'], capture_output=True, text=True,
                          timeout=LIMIT_S)
    assert done.returncode == 0, done.stderr
    return done.stdout


def run_files(folder, scenario):
    """Return the metrics and the CSV rows of the run in ``folder``."""
    metrics = json.loads((folder / f'{scenario}_metrics.json').read_text())
    rows = np.genfromtxt(folder / f'{scenario}_trajectory.csv', delimiter=',',
                         skip_header=1, ndmin=2)
    return metrics, rows


def saved_run(results, scenario):
    """Return the newest run folder of ``scenario``, its metrics and its CSV rows."""
    folder = latest_run(results, scenario)
    return (folder, *run_files(folder, scenario))


# ---- case 1: a goal where the robot stands ----------------------------------------------

@pytest.mark.parametrize('arguments, pose', [
    (('x:=0', 'y:=0', 'theta:=0', 'start:=0,0,0'), (0.0, 0.0, 0.0)),
    (('x:=0', 'y:=0', 'theta:=-pi'), (0.0, 0.0, math.pi)),  # the default start 0,0,-pi
])
def test_a_goal_at_the_start_pose_ends_at_once_and_saves_its_one_sample_run(
        tmp_path, arguments, pose):
    results = tmp_path / 'R'
    # timeout:= is the wall-clock safety net: a run that hung would exit 1 after it.
    done = subprocess.run([str(BIN / 'p3dx_demo'), 'go_to_pose', *arguments,
                           'real_time_factor:=0', 'show:=false', 'timeout:=60',
                           f'results_dir:={results}', '--ros-args', '-r',
                           '__ns:=/records_goal_at_start'],
                          capture_output=True, text=True, timeout=LIMIT_S)
    assert done.returncode == 0, done.stderr
    assert 'goal reached in 0.00 s' in done.stderr
    folder, metrics, rows = saved_run(results, 'go_to_pose')
    # The whole run is the one sample at t = 0, where the goal already is.
    assert rows.shape[0] == 1 and rows[0, 0] == 0.0
    assert rows[0, 1:4] == pytest.approx(pose, abs=1e-12)
    assert metrics['samples'] == 1 and metrics['outcome'] == 'completed'
    assert metrics['goal_reached'] is True and metrics['time_to_goal_s'] == 0.0
    assert metrics['final_distance_to_goal_m'] == 0.0 and metrics['sim_duration_s'] == 0.0
    for figure in ('trajectory', 'error', 'controller'):
        assert (folder / f'go_to_pose_{figure}.png').stat().st_size > 0


# ---- case 9: stop or reset by the user, in both layouts ---------------------------------

def user_ends_the_run(start, tmp_path, layout, scenario, verb):
    """Run ``scenario`` in ``layout``, end it with ``p3dx_ctl verb``; return results, codes."""
    results = tmp_path / 'R'
    namespace = f'records_{layout}_{scenario}_{verb}'
    ros = ['--ros-args', '-r', f'__ns:=/{namespace}']
    command = {'go_to_pose': ['go_to_pose', '40', '40', '1.57'],
               'profile': ['profile_follower']}[scenario]
    if layout == 'demo':
        nodes = [start('p3dx_demo', scenario, 'real_time_factor:=1', 'show:=false',
                       f'results_dir:={results}', *ros)]
    else:
        nodes = [start(*command, *ros),
                 start('path_plotter', *ros, '-p', f'scenario:={scenario}',
                       '-p', f'results_dir:={results}', '-p', 'show:=false'),
                 start('simulator', *ros, '-p', 'wait_for_clients:=2')]
    wait_for_sim_time(namespace, 1.0)
    ctl(namespace, verb)
    codes = [nodes[0].end()]
    if layout == 'terminals':
        nodes[1].wait_for(' saved (')
        for node in nodes[1:]:
            node.popen.send_signal(signal.SIGINT)
            codes.append(node.end())
    return results, codes, nodes


@pytest.mark.parametrize('layout, scenario, verb, reason', [
    ('demo', 'go_to_pose', 'stop', 'the simulation was stopped before the goal was reached'),
    ('demo', 'go_to_pose', 'reset', 'the simulation was reset'),
    ('demo', 'profile', 'stop', 'the simulation was stopped at t='),
    ('terminals', 'go_to_pose', 'stop', 'the simulation was stopped before the goal was reached'),
    ('terminals', 'go_to_pose', 'reset', 'the simulation was reset'),
])
def test_a_run_the_user_stops_or_resets_is_saved_as_aborted_with_the_reason(
        start, tmp_path, layout, scenario, verb, reason):
    results, codes, nodes = user_ends_the_run(start, tmp_path, layout, scenario, verb)
    # The task failed (exit 1); path_plotter and the simulator end quietly on Ctrl-C.
    assert codes == [1] if layout == 'demo' else codes == [1, 0, 0]
    assert all('Traceback' not in node.stderr for node in nodes)
    folders = sorted(path for path in (results / scenario).iterdir()
                     if path.is_dir() and not path.is_symlink())
    metrics, rows = run_files(folders[0], scenario)
    assert metrics['outcome'] == 'aborted' and metrics['aborted'].startswith(reason)
    assert metrics['samples'] == rows.shape[0] > 40 and rows[0, 0] == 0.0
    if verb == 'reset':
        # The reason names the sim time the run ended at: its last sample.
        went_back = re.search(r'went back from ([\d.]+) s', metrics['aborted'])
        assert float(went_back.group(1)) == pytest.approx(rows[-1, 0], abs=1e-9)
    if layout == 'demo':
        # One run: p3dx_demo stops the simulation with the failed task (a lone sample
        # after the reset is not saved).
        assert len(folders) == 1
    else:
        # After a reset, path_plotter goes on recording the robot standing at the start,
        # until its Ctrl-C: a run of no scenario node, which does not claim its word.
        for later in folders[1:]:
            assert run_files(later, scenario)[0]['outcome'] == 'interrupted'


# ---- case 9: a record with a gap says so ------------------------------------------------

def test_a_path_plotter_paused_by_sigstop_lists_the_gap_in_its_record_and_log(
        start, tmp_path, monkeypatch):
    results = tmp_path / 'R'
    # UDP only between these processes: on Fast DDS's shared-memory transport a writer that
    # opens the port of a frozen reader meanwhile finds it failing its health check, and
    # makes it anew; the reader, resumed, never reads the new one, and that writer's streams
    # (here profile_follower's ideal_odom and final word) are lost for good (1 run of 6;
    # docs/path_plotter.md, "Gaps in the record"). The gap in the record is this test's.
    monkeypatch.setenv('FASTDDS_BUILTIN_TRANSPORTS', 'UDPv4')
    # Long enough after the pause for the scenario node's reliable streams (ideal_odom, its
    # final word) to be repaired before it ends: a node that exits at once takes what the
    # stopped reader has not acknowledged with it (issue 27's race, not this one).
    profile = tmp_path / 'sixteen_seconds.txt'
    profile.write_text('2\n4 4 8\n2 4 8\n')
    namespace = 'records_sigstop'
    ros = ['--ros-args', '-r', f'__ns:=/{namespace}']
    simulator = start('simulator', *ros, '-p', 'wait_for_clients:=2',
                      '-p', 'lockstep_timeout:=1.0')
    plotter = start('path_plotter', *ros, '-p', 'scenario:=profile',
                    '-p', f'results_dir:={results}', '-p', 'show:=false')
    follower = start('profile_follower', str(profile), *ros)
    with OdomWatcher(namespace) as watcher:
        stopped_at_s = watcher.until(1.0)
        plotter.popen.send_signal(signal.SIGSTOP)
        # The simulator gives up on the silent recorder and goes on without it...
        simulator.wait_for('/path_plotter within lockstep_timeout')
        # ...for a second of sim time, whose samples the small odom queue cannot keep.
        watcher.until(stopped_at_s + 3.0)
        plotter.popen.send_signal(signal.SIGCONT)
    assert follower.end() == 0
    plotter.wait_for(' saved (stopped)')
    for process in (plotter, simulator):
        process.popen.send_signal(signal.SIGINT)
        assert process.end() == 0
    _, metrics, rows = saved_run(results, 'profile')
    # The profile was driven to its end: completed, and the record says what it lacks.
    assert metrics['outcome'] == 'completed'
    steps = np.diff(rows[:, 0])
    period_s = 1.0 / metrics['simulator']['publish_rate_hz']
    jumps = np.flatnonzero(steps > 1.5 * period_s)
    expected = [{'from_s': rows[i, 0], 'to_s': rows[i + 1, 0],
                 'missing_samples': round(steps[i] / period_s) - 1} for i in jumps]
    assert len(expected) >= 1 and metrics['gaps'] == expected
    assert metrics['missing_samples'] == sum(gap['missing_samples'] for gap in expected) > 10
    first = expected[0]
    assert (f'none between t={first["from_s"]:.3f} s and t={first["to_s"]:.3f} s '
            f'({first["missing_samples"]} missing)') in plotter.stderr
    assert 'gap(s) in its record' in plotter.stderr
    # Apart from the gaps, every sample of the 17 s run (16 s profile, 1 s settling) is there.
    assert rows[0, 0] == 0.0 and rows[-1, 0] == pytest.approx(17.0)
    assert len(rows) + metrics['missing_samples'] == round(17.0 / period_s) + 1


# ---- case 10: a long profile ------------------------------------------------------------

def write_long_profile(path, segments, duration_s=0.02):
    lines = [str(segments)] + [f'{1 + i % 7} {1 + (3 * i) % 5} {duration_s:g}'
                               for i in range(segments)]
    path.write_text('\n'.join(lines) + '\n')


def test_a_long_profile_is_recorded_whole_with_one_event_per_segment(tmp_path):
    segments = 1200
    profile = tmp_path / 'long.txt'
    write_long_profile(profile, segments)
    results = tmp_path / 'R'
    done = subprocess.run([str(BIN / 'p3dx_demo'), 'profile', f'profile:={profile}',
                           'real_time_factor:=0', 'show:=false', f'results_dir:={results}',
                           '--ros-args', '-r', '__ns:=/records_long'],
                          capture_output=True, text=True, timeout=LIMIT_S)
    assert done.returncode == 0, done.stderr
    folder, metrics, rows = saved_run(results, 'profile')
    # Every segment starts on its own sample (0.02 s = the odom period), then the end.
    times = [event['t_s'] for event in metrics['events']]
    assert times == pytest.approx([0.02 * k for k in range(segments + 1)], abs=1e-9)
    assert metrics['events'][1]['label'] == 'line 3: R 2, L 4 rad/s for 0.02 s'
    assert metrics['missing_events'] == 0 and metrics['gaps'] == []
    assert rows[:, -1].max() == segments + 1  # the CSV phase column numbers them
    # The table of a profile longer than 1000 segments stays out of the metrics (its file
    # and the events say what was driven); the JSON grows by an event's line per segment.
    assert 'profile_segments' not in metrics and metrics['segments'] == segments
    size = (folder / 'profile_metrics.json').stat().st_size
    assert size < 10_000 + 120 * segments
    log = done.stderr
    assert log.count('] [records_long.profile_follower]: segment ') == 20
    assert f'segments after the 20th are not logged (the profile has {segments})' in log


def test_ctrl_c_of_a_long_profile_saves_the_events_so_far_in_a_small_json(start, tmp_path):
    segments = 20000
    profile = tmp_path / 'very_long.txt'
    write_long_profile(profile, segments)
    results = tmp_path / 'R'
    demo = start('p3dx_demo', 'profile', f'profile:={profile}', 'real_time_factor:=0',
                 'show:=false', f'results_dir:={results}', '--ros-args', '-r',
                 '__ns:=/records_long_ctrl_c')
    wait_for_sim_time('records_long_ctrl_c', 10.0)
    demo.popen.send_signal(signal.SIGINT)
    assert demo.end() == 130
    folder, metrics, rows = saved_run(results, 'profile')
    assert metrics['outcome'] == 'interrupted'
    events = metrics['events']
    # One event per segment started, in order, none after the last sample: all of them,
    # or all but the very last one's (sent as the signal came, and not yet read when the
    # run is saved).
    assert round(rows[-1, 0] / 0.02) <= len(events) <= round(rows[-1, 0] / 0.02) + 1
    assert [event['t_s'] for event in events] == pytest.approx(
        [0.02 * k for k in range(len(events))], abs=1e-9)
    assert (folder / 'profile_metrics.json').stat().st_size < 10_000 + 120 * len(events)


# ---- case 8: numbers beyond what a pose or a motion can carry ---------------------------

@pytest.mark.parametrize('command, fragment', [
    (['pose_calculator', '--motion', 'R', '1e308', '1e308', '1e308', '1e308'],
     'motion velocity x_dot_R = 1e+308 m/s is beyond ±1000 m/s'),
    (['pose_calculator', '--motion', 'I', '1e308', '1e308', '0', '10'],
     'motion velocity x_dot_I = 1e+308 m/s is beyond ±1000 m/s'),
    (['pose_calculator', '--motion', 'R', '1', '0', '0', '1e7'],
     'motion duration = 1e+07 s is beyond ±1e+06 s'),
    (['pose_calculator', '--initial-pose', '0', '2e6', '0'],
     '--initial-pose y = 2e+06 m is beyond ±1e+06 m'),
    (['p3dx_demo', 'go_to_pose', 'x:=1e308', 'y:=1e308'],
     'x:=1e308: x = 1e+308 m is beyond ±1e+06 m'),
    (['p3dx_demo', 'go_to_pose', 'start:=0,0,1e9'], 'start:=0,0,1e9: theta = 1e+09 rad'),
    (['go_to_pose', '1e308', '1e308', '0'],
     'the goal on the command line x = 1e+308 m is beyond ±1e+06 m'),
    (['go_to_pose', '--ros-args', '-p', 'goal:=[0.0, -1e7, 0.0]'],
     'parameter goal y = -1e+07 m is beyond ±1e+06 m'),
])
def test_a_number_beyond_what_the_calculation_carries_is_one_error_line_and_exit_2(
        command, fragment):
    done = subprocess.run([str(BIN / command[0]), *command[1:]], capture_output=True,
                          text=True, timeout=LIMIT_S)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count('\n') == 1 and fragment in done.stderr, done.stderr
    assert ' inf ' not in done.stdout and 'Traceback' not in done.stderr


def test_a_goal_pose_at_1e308_is_ignored_with_one_line_and_the_run_goes_on(
        start, tmp_path, ros_context):
    from geometry_msgs.msg import PoseStamped
    from p3dx_kinematics.ros.qos import LATCHED_QOS
    import rclpy
    from ros_harness import make_executor, spin_until

    results = tmp_path / 'R'
    ros = ['--ros-args', '-r', '__ns:=/records_hostile_goal']
    # Paused until told: the hostile goal comes before the run starts.
    simulator = start('simulator', *ros, '-p', 'autostart:=false')
    plotter = start('path_plotter', *ros, '-p', 'scenario:=go_to_pose',
                    '-p', f'results_dir:={results}', '-p', 'show:=false')
    controller = start('go_to_pose', '1.0', '0.0', '0.0', *ros)
    controller.wait_for('waiting for odom')
    node = rclpy.create_node('hostile', namespace='/records_hostile_goal', context=ros_context)
    # Latched, so that both go_to_pose and path_plotter (a transient-local reader) get it.
    publisher = node.create_publisher(PoseStamped, 'goal_pose', LATCHED_QOS)
    executor = make_executor(ros_context, node)
    assert spin_until(executor, lambda: publisher.get_subscription_count() >= 2, LIMIT_S)
    goal = PoseStamped()
    goal.header.frame_id = 'odom'
    goal.pose.position.x = goal.pose.position.y = 1e308
    goal.pose.orientation.w = 1.0
    publisher.publish(goal)
    controller.wait_for('goal_pose x = 1e+308 m is beyond ±1e+06 m')
    plotter.wait_for('goal_pose x = 1e+308 m is beyond ±1e+06 m')
    ctl('records_hostile_goal', 'start')
    # The run goes to the goal it had, and path_plotter draws it.
    assert controller.end() == 0
    plotter.wait_for(' saved (stopped)')
    for process in (plotter, simulator):
        process.popen.send_signal(signal.SIGINT)
        assert process.end() == 0
    assert all('Traceback' not in process.stderr and 'Overflow' not in process.stderr
               for process in (controller, plotter, simulator))
    folder, metrics, _ = saved_run(results, 'go_to_pose')
    assert metrics['goal'] == [1.0, 0.0, 0.0] and metrics['goal_reached'] is True
    assert (folder / 'go_to_pose_trajectory.png').stat().st_size > 0


# ---- case 11: each teleop run says the speeds it was driven at ---------------------------

def test_teleop_speed_range_starts_again_with_the_run_after_stop_and_start(tmp_path):
    from test_teleop_terminal import PtyProcess, status

    namespace = 'records_teleop_speeds'
    results = tmp_path / 'R'
    demo = PtyProcess([str(BIN / 'p3dx_demo'), 'teleop', 'show:=false',
                       f'results_dir:={results}', '--ros-args', '-r', f'__ns:=/{namespace}'])
    try:
        assert demo.read_until(lambda screen: status(screen).startswith('running'))
        demo.type_keys(b'd')  # run 0: driven at 0.5 m/s, then at 1.0 m/s
        assert demo.read_until(lambda screen: 'turn right ' in status(screen))
        done = subprocess.run([str(BIN / 'p3dx_ctl'), 'speed', '1.0', '--ros-args', '-r',
                               f'__ns:=/{namespace}'], capture_output=True, text=True,
                              timeout=LIMIT_S)
        assert done.returncode == 0, done.stderr
        wait_for_sim_time(namespace, 2.0)
        ctl(namespace, 'stop')
        # Saved at the stop (read on, so that the terminal never fills).
        assert demo.read_until(lambda _screen: any(results.glob('teleop/2*/*_metrics.json')))
        ctl(namespace, 'start')  # run 1, from time 0: driven at 1.0 m/s only
        assert demo.read_until(lambda screen: status(screen).startswith('running'))
        demo.type_keys(b'd')
        assert demo.read_until(lambda screen: 'turn right ' in status(screen))
        assert demo.read_until(lambda screen: 'stopped ' in status(screen))
        assert demo.finish() == 0, '\n'.join(demo.screen.lines())
    finally:
        demo.close()
    folders = sorted(path for path in (results / 'teleop').iterdir() if not path.is_symlink())
    first, second = (run_files(folder, 'teleop')[0] for folder in folders)
    assert first['title'] == 'speed 0.50-1.00 m/s'
    assert (first['min_speed_m_s'], first['max_speed_m_s']) == (0.5, 1.0)
    assert second['title'] == 'speed 1.00 m/s'
    assert (second['min_speed_m_s'], second['max_speed_m_s']) == (1.0, 1.0)
    assert second['sim_start_time_s'] == 0.0
