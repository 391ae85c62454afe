"""
Every way a run can end (issue 26), as a user meets it: real processes, real signals.

Each test starts the console scripts (and ``ros2 launch`` where the real command line is
installed) as a user does, ends them the way the issue found broken (Ctrl-C at any moment,
a terminal that closes, ``kill`` of the launch alone, a second simulator, the driver
quitting teleop), and reads what is on disk and what the processes said. Every wait is on
an event (a log line, a file, a process's exit, a library being loaded); the limits are
safety nets against a hang, never what makes a test pass.
"""

import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

from p3dx_kinematics.runs.folders import latest_run_folder
import pytest
from ros_harness import latest_run
from test_two_hosts import end, start_on, two_hosts  # noqa: F401 - two_hosts is a fixture

BIN = Path(sys.executable).parent
HERE = Path(__file__).resolve().parent
LIMIT_S = 120.0
"""Safety net [s] of every wait of this file."""
ABORT_LINES = ('Traceback', 'terminate called', 'Fatal Python error', 'error_already_set')
pytestmark = pytest.mark.e2e


class Process:
    """A command in a process group of its own; its output goes to a file we can read."""

    def __init__(self, tmp_path, command, env=None):
        self.log = tmp_path / f'{Path(command[0]).name}_{time.monotonic_ns()}.log'
        self._stream = open(self.log, 'w')
        self.popen = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=self._stream,
                                      stderr=subprocess.STDOUT, env=env,
                                      start_new_session=True)

    @property
    def pid(self):
        return self.popen.pid

    @property
    def output(self):
        return self.log.read_text(errors='replace')

    def wait_for(self, text, limit_s=LIMIT_S, or_end=False):
        """
        Wait until ``text`` is in the output; fail if the process ends first.

        With ``or_end``, its end without ``text`` is no failure: return whether it came.
        """
        deadline = time.monotonic() + limit_s
        while text not in self.output:
            if self.popen.poll() is not None:
                assert or_end, f'ended with {self.popen.returncode}:\n{self.output}'
                return text in self.output
            assert time.monotonic() < deadline, f'no {text!r} in:\n{self.output}'
            time.sleep(0.02)
        return True

    def interrupt_group(self, number=signal.SIGINT):
        """Send ``number`` to the whole process group, as Ctrl-C in its terminal does."""
        os.killpg(self.pid, number)

    def end(self, limit_s=LIMIT_S):
        """Wait for the process to end; return its exit code (fail with what still runs)."""
        try:
            return self.popen.wait(timeout=limit_s)
        except subprocess.TimeoutExpired:
            tree = subprocess.run(['ps', '-o', 'pid,ppid,stat,etime,args', '-s', str(self.pid)],
                                  capture_output=True, text=True).stdout
            raise AssertionError(f'still running after {limit_s:g} s:\n{tree}\n'
                                 f'its output:\n{self.output[-6000:]}') from None
        finally:
            self.close()

    def close(self):
        if self.popen.poll() is None:
            os.killpg(self.pid, signal.SIGKILL)
            self.popen.wait()
        self._stream.close()


@pytest.fixture
def processes(tmp_path):
    """Return a starter of Processes; whatever a failed test left running is killed."""
    started = []

    def start(*command, env=None):
        process = Process(tmp_path, [str(part) for part in command], env=env)
        started.append(process)
        return process
    yield start
    for process in reversed(started):
        process.close()


def script(name):
    return BIN / name


def metrics(results, scenario):
    return json.loads((latest_run(results, scenario) / f'{scenario}_metrics.json').read_text())


def assert_no_abort(output):
    for line in ABORT_LINES:
        assert line not in output, output


def wait_until(predicate, what, limit_s=LIMIT_S):
    """Wait until ``predicate()``; fail with ``what`` after the safety net."""
    deadline = time.monotonic() + limit_s
    while not predicate():
        assert time.monotonic() < deadline, f'no {what}'
        time.sleep(0.01)


def loaded(pid, library):
    """Return whether process ``pid`` has mapped a file whose name holds ``library``."""
    try:
        return library in Path(f'/proc/{pid}/maps').read_text()
    except OSError:
        return False


def wait_for_sim_time(context, seconds):
    """Wait until ``/clock`` (the domain's one simulator) has passed ``seconds`` [s]."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock
    latest = [0.0]
    node = Node('endings_clock_watch', context=context)
    node.create_subscription(Clock, '/clock', lambda msg: latest.__setitem__(
        0, msg.clock.sec + msg.clock.nanosec * 1e-9), 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    deadline = time.monotonic() + LIMIT_S
    try:
        while latest[0] < seconds:
            assert time.monotonic() < deadline, f'sim time stayed at {latest[0]} s'
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.shutdown()
        node.destroy_node()


def storm(process, number=signal.SIGINT):
    """Send ``number`` to ``process`` every millisecond or so until it ends; return the count."""
    sent = 0
    while process.popen.poll() is None:
        try:
            os.kill(process.pid, number)
        except ProcessLookupError:
            break
        sent += 1
        time.sleep(0.001)
    return sent


# ---- case 3: no signal at any moment of a node's life ends in a traceback or an abort ----

@pytest.mark.parametrize('executable, code', [('simulator', 0), ('go_to_pose', 130)])
def test_ctrl_c_while_the_executable_still_imports_ends_it_in_one_line(
        processes, executable, code):
    node = processes(script(executable), '--ros-args', '-r', '__ns:=/endings_imports')
    # rclpy's library maps early in the imports; pymunk, numpy and the rest follow it.
    wait_until(lambda: loaded(node.pid, '_rclpy_pybind11'), 'rclpy loaded')
    os.kill(node.pid, signal.SIGINT)
    assert node.end() == code  # 0 for a node that runs until stopped, else 128 + 2
    assert f'{executable}: SIGINT during start-up: nothing was started' in node.output
    assert_no_abort(node.output)


@pytest.mark.parametrize('executable, parameters, ready', [
    ('simulator', [], 'simulator running'),
    ('path_plotter', ['show:=false', 'scenario:=teleop', 'results_dir:={results}'],
     'recording scenario'),
])
def test_a_storm_of_signals_from_the_first_to_the_exit_never_aborts_a_node(
        processes, tmp_path, executable, parameters, ready):
    node = processes(script(executable), '--ros-args', '-r', '__ns:=/endings_storm',
                     *(word for parameter in parameters for word in
                       ('-p', parameter.format(results=tmp_path / 'R'))))
    node.wait_for(ready)
    sent = storm(node)
    # Three or more before main() returns end what is left, 130; a node that runs until
    # stopped and had nothing left to end may be through with fewer, 0. Either way it
    # lived to say so, however many came while rclpy was torn down and Python finalised,
    # and none was taken for the default action (exit code -2).
    assert node.end() in (0, 130), f'{sent} signals:\n{node.output}'
    assert_no_abort(node.output)


def test_a_storm_of_signals_during_a_p3dx_demo_run_leaves_its_data_files(
        processes, tmp_path, ros_context):
    results = tmp_path / 'R'
    demo = processes(script('p3dx_demo'), 'go_to_pose', 'show:=false', f'results_dir:={results}',
                     '--ros-args', '-r', '__ns:=/endings_demo_storm')
    demo.wait_for('start [')
    # go_to_pose says so at its first sample, which path_plotter may not hold yet: a run of
    # one sample that a signal ends is not saved. In lockstep, the clock has passed 0.5 s
    # once path_plotter has answered every sample before it.
    wait_for_sim_time(ros_context, 0.5)
    storm(demo)
    assert demo.end() == 130  # a task node: interrupted, 128 + SIGINT however many came
    assert_no_abort(demo.output)
    assert latest_run_folder(results, 'go_to_pose') is not None, demo.output
    assert metrics(results, 'go_to_pose')['interrupted'] == 'SIGINT'
    assert (latest_run(results, 'go_to_pose') / 'go_to_pose_trajectory.csv').stat().st_size > 0


# ---- case 2: in lockstep a command holds until the client's next answer -----------------

def test_a_1_hz_odom_drives_table_1_exactly_as_50_hz_does(processes, tmp_path):
    """The sample period changes when commands can switch, never whether they hold."""
    finals = {}
    for rate_hz in (1, 50):
        results = tmp_path / f'R{rate_hz}'
        demo = processes(script('p3dx_demo'), 'profile', 'real_time_factor:=0', 'show:=false',
                         f'results_dir:={results}', '--ros-args', '-r',
                         f'__ns:=/endings_rate_{rate_hz}', '-p', f'publish_rate:={rate_hz}')
        assert demo.end() == 0, demo.output
        assert 'no command for' not in demo.output  # cmd_timeout never cut a held command
        saved = metrics(results, 'profile')
        assert saved['outcome'] == 'completed'
        finals[rate_hz] = saved
    # Table 1's switches fall on whole seconds, samples of both rates: the same commands at
    # the same instants, so the same physics, to the last bit of the pose.
    assert finals[1]['final_pose_sim'] == finals[50]['final_pose_sim']
    assert finals[1]['final_position_error_m'] == finals[50]['final_position_error_m']
    assert finals[1]['samples'] == 40 and finals[50]['samples'] == 1951  # 39 s + t = 0


# ---- case 4: one simulator per ROS domain, the running one goes on ----------------------

def test_a_simulator_started_during_a_p3dx_demo_run_stops_at_once_and_the_run_completes(
        processes, tmp_path):
    results = tmp_path / 'R'
    demo = processes(script('p3dx_demo'), 'go_to_pose', 'x:=3', 'y:=1', 'theta:=0',
                     'show:=false', f'results_dir:={results}')
    demo.wait_for('start [')
    for extra in ([], ['-r', '__ns:=/robot2']):  # the same namespace, then another one
        newcomer = processes(script('simulator'), '--ros-args', *extra)
        assert newcomer.end() == 2
        assert 'runs on this machine' in newcomer.output and 'stops' in newcomer.output
        assert 'Traceback' not in newcomer.output
    assert demo.end() == 0, demo.output
    assert 'went back' not in demo.output and 'reset' not in demo.output
    saved = metrics(results, 'go_to_pose')
    assert saved['outcome'] == 'completed' and saved['goal_reached'] is True


def test_a_second_simulator_at_real_time_factor_1_refuses_and_the_first_runs_on(processes):
    first = processes(script('simulator'), '--ros-args', '-r', '__ns:=/robot1')
    first.wait_for('simulator running')
    second = processes(script('simulator'), '--ros-args', '-r', '__ns:=/robot2', '-p',
                       'real_time_factor:=1')
    assert second.end() == 2
    assert '/robot1/p3dx_sim (pid' in second.output
    assert f'ROS_DOMAIN_ID {os.environ["ROS_DOMAIN_ID"]}' in second.output
    first.interrupt_group()
    assert first.end() == 0  # it never refused: it would have exited 2
    assert 'another simulator' not in first.output


@pytest.mark.parametrize('launch_file', ['profile.launch.py', 'go_to_pose.launch.py'])
def test_a_launch_beside_a_running_simulator_ends_with_its_refusal_and_records_nothing(
        processes, tmp_path, ros2_env, launch_file):
    results = tmp_path / 'R'
    first = processes(script('simulator'), env=ros2_env)
    first.wait_for('simulator running')
    launch = processes('ros2', 'launch', 'p3dx_kinematics', launch_file, 'show:=false',
                       'real_time_factor:=0', f'results_dir:={results}', env=ros2_env)
    assert launch.end() == 1
    assert 'the simulator exited with code 2' in launch.output
    assert 'runs on this machine' in launch.output
    # Its clients neither joined the running simulator nor recorded it.
    assert 'joined' not in first.output
    assert latest_run_folder(results, launch_file.split('.')[0]) is None
    first.interrupt_group()
    assert first.end() == 0
    assert 'reset' not in first.output and 'another simulator' not in first.output


# ---- cases 5, 6, 7: how a launch ends ---------------------------------------------------

@pytest.mark.parametrize('launch_file, scenario, ready', [
    ('profile.launch.py', 'profile', 'profile starts'),
    ('go_to_pose.launch.py', 'go_to_pose', 'start ['),
])
def test_ctrl_c_of_a_launch_returns_0_says_interrupted_and_logs_no_error(
        processes, tmp_path, ros2_env, ros_context, launch_file, scenario, ready):
    results = tmp_path / 'R'
    launch = processes('ros2', 'launch', 'p3dx_kinematics', launch_file, 'show:=false',
                       f'results_dir:={results}', env=ros2_env)
    launch.wait_for(ready)
    wait_for_sim_time(ros_context, 0.5)  # a run of some samples, under way
    launch.interrupt_group()  # Ctrl-C: SIGINT to launch and to every node
    assert launch.end() == 0
    assert 'was interrupted' in launch.output
    assert '[ERROR]' not in launch.output, launch.output
    assert_no_abort(launch.output)
    saved = metrics(results, scenario)
    assert saved['outcome'] == 'interrupted' and saved['interrupted'] == 'SIGINT'


def test_ctrl_c_twice_of_a_launch_still_saves_the_figures(
        processes, tmp_path, ros2_env, ros_context):
    results = tmp_path / 'R'
    launch = processes('ros2', 'launch', 'p3dx_kinematics', 'profile.launch.py', 'show:=false',
                       f'results_dir:={results}', env=ros2_env)
    launch.wait_for('profile starts')
    wait_for_sim_time(ros_context, 0.5)
    launch.interrupt_group()
    # On a loaded machine the scenario node can end, and the launch with it, before launch
    # has run its own SIGINT handler (both wake its event loop at once): no second Ctrl-C.
    if launch.wait_for('user interrupted with ctrl-c', or_end=True) \
            and launch.popen.poll() is None:
        launch.interrupt_group()  # each node has had three: launch's copy, and the user's two
    assert launch.end() == 0
    assert '[ERROR]' not in launch.output and 'aborted' not in launch.output
    assert (latest_run(results, 'profile') / 'profile_trajectory.png').is_file()


def children(pid):
    return [int(child) for child in
            Path(f'/proc/{pid}/task/{pid}/children').read_text().split()]


def test_ctrl_c_hammered_on_a_launch_never_leaves_it_waiting_once_its_nodes_have_ended(
        processes, tmp_path, ros2_env):
    """
    SIGINT to ``ros2 launch`` every 2 ms until its nodes are gone: it still returns 0.

    Each one raised Python's KeyboardInterrupt somewhere in launch's event loop, which once
    dropped a callback there and left a launch waiting after its nodes had ended (CI, one
    Ctrl-C); this storm did it to 8 launches of 10 (ros.launch_sigint). The signals go to
    the launch alone: its nodes get its one SIGINT, not the storm.
    """
    launch = processes('ros2', 'launch', 'p3dx_kinematics', 'teleop.launch.py',
                       'teleop:=false', 'gui:=false', 'show:=false',
                       f'results_dir:={tmp_path / "R"}', env=ros2_env)
    launch.wait_for('running')
    nodes = children(launch.pid)
    assert len(nodes) == 2, nodes  # the simulator and path_plotter
    deadline = time.monotonic() + LIMIT_S
    while launch.popen.poll() is None and any(Path(f'/proc/{pid}').exists() for pid in nodes):
        assert time.monotonic() < deadline, f'nodes still running:\n{launch.output[-3000:]}'
        os.kill(launch.pid, signal.SIGINT)
        time.sleep(0.002)
    assert launch.end() == 0, launch.output[-3000:]
    assert launch.output.count('process has finished cleanly') == 2, launch.output[-3000:]
    assert_no_abort(launch.output)


def test_nodes_whose_launch_is_killed_end_by_themselves_and_save(
        processes, tmp_path, ros2_env, ros_context):
    results = tmp_path / 'R'
    launch = processes('ros2', 'launch', 'p3dx_kinematics', 'profile.launch.py', 'show:=false',
                       f'results_dir:={results}', env=ros2_env)
    launch.wait_for('profile starts')
    wait_for_sim_time(ros_context, 0.5)
    nodes = children(launch.pid)
    assert len(nodes) == 3
    os.kill(launch.pid, signal.SIGTERM)  # the launch alone: upstream launch orphans them
    launch.end()
    for pid in nodes:  # each one notices that its launch is gone, and ends
        wait_until(lambda: not Path(f'/proc/{pid}').exists()
                   or Path(f'/proc/{pid}/stat').read_text().split()[2] == 'Z',
                   f'end of node {pid}')
    wait_until(lambda: latest_run_folder(results, 'profile') is not None
               and (latest_run_folder(results, 'profile') / 'profile_metrics.json').exists(),
               'saved run')
    saved = metrics(results, 'profile')
    assert saved['outcome'] == 'interrupted' and saved['interrupted'] == 'SIGHUP'


def test_a_node_watches_only_the_launch_named_in_its_environment():
    """A node started by hand (no P3DX_LAUNCH_PID) never ends because a launch went away."""
    from p3dx_kinematics.ros.launch_parent import LAUNCH_PID_VARIABLE, LaunchParentWatch
    assert not LaunchParentWatch({}).active
    sleeper = subprocess.Popen(['sleep', '600'])
    try:
        watch = LaunchParentWatch({LAUNCH_PID_VARIABLE: str(sleeper.pid)})
        assert watch.active and not watch.gone()
    finally:
        sleeper.kill()
        sleeper.wait()
    assert watch.gone()


TMUX = shutil.which('tmux')


class Tmux:
    """
    A tmux server of its own with one session running ``command``: the command's terminal.

    Its own server (``-L``): a tmux server that runs already has its own environment and,
    maybe, its own network namespace; this one starts with ``env``.
    """

    def __init__(self, name, command, env=None):
        self._tmux = [TMUX, '-L', name]
        subprocess.run([*self._tmux, 'new-session', '-d', '-s', name, '-x', '120', '-y', '40',
                        command], check=True, env=env)

    def screen(self):
        done = subprocess.run([*self._tmux, 'capture-pane', '-p'], capture_output=True,
                              text=True)
        return done.stdout

    def keys(self, *keys):
        subprocess.run([*self._tmux, 'send-keys', *keys], check=True)

    def kill(self):
        """Close the terminal: kill the session, as closing its window does."""
        subprocess.run([*self._tmux, 'kill-server'], capture_output=True)


@pytest.fixture
def tmux():
    """Return a starter of Tmux terminals; they are closed at the end."""
    if TMUX is None:
        pytest.skip('tmux is not installed')
    sessions = []

    def start(name, command, env=None):
        session = Tmux(f'p3dx_{name}_{os.getpid()}', command, env=env)
        sessions.append(session)
        return session
    yield start
    for session in sessions:
        session.kill()


def status_line(session):
    """Return teleop's status line (the last line that ends in 'h keys'), or ''."""
    lines = [line.rstrip() for line in session.screen().splitlines()]
    return next((line for line in reversed(lines) if line.endswith('h keys')), '')


def drive_a_tap_forward(session):
    """Tap w in the teleop terminal; return once that motion has run out (key_timeout)."""
    wait_until(lambda: status_line(session).startswith('running'), 'teleop, running')
    session.keys('w')
    wait_until(lambda: 'v +0.50' in status_line(session), 'driving forward')
    wait_until(lambda: 'v +0.00' in status_line(session), 'the tap run out')


def test_teleop_launch_ends_when_the_driver_quits_and_the_run_is_saved(
        tmux, tmp_path, ros2_env):
    results, exit_file, log = tmp_path / 'R', tmp_path / 'exit', tmp_path / 'launch.log'
    session = tmux('teleop_launch', (
        f'ros2 launch p3dx_kinematics teleop.launch.py show:=false gui:=false '
        f'prefix:={HERE / "terminal_prefix.sh"} results_dir:={results} > {log} 2>&1; '
        f'echo $? > {exit_file}.part; mv {exit_file}.part {exit_file}'), env=ros2_env)
    drive_a_tap_forward(session)
    session.keys('C-c')  # the driver quits teleop_keyboard, in its terminal
    wait_until(exit_file.exists, 'the end of the launch')
    output = log.read_text()
    assert exit_file.read_text().strip() == '0', output
    assert 'saved (stopped)' in output and '[ERROR]' not in output
    saved = metrics(results, 'teleop')
    assert saved['ended_by_user'] == 'the driver quit teleop_keyboard'
    assert saved['path_length_sim_m'] > 0.05


@pytest.mark.parametrize('arguments, environment, reason', [
    (['prefix:=no-such-terminal -e'], {}, 'no-such-terminal is not installed'),
    ([], {'DISPLAY': ''}, 'xterm opens a window, and there is no display'),
])
def test_teleop_launch_without_a_terminal_for_teleop_refuses_in_one_line(
        processes, ros2_env, arguments, environment, reason):
    if 'xterm' in reason and shutil.which('xterm', path=ros2_env['PATH']) is None:
        pytest.skip('xterm is not installed: the missing program is the first case')
    launch = processes('ros2', 'launch', 'p3dx_kinematics', 'teleop.launch.py', *arguments,
                       env={**ros2_env, **environment})
    assert launch.end() == 1
    errors = [line for line in launch.output.splitlines() if 'ERROR' in line]
    assert len(errors) == 1 and reason in errors[0] and 'teleop:=false' in errors[0]
    assert 'Traceback' not in launch.output and 'process started' not in launch.output


def test_teleop_launch_without_a_display_starts_no_speed_gui(processes, ros2_env, tmp_path):
    launch = processes('ros2', 'launch', 'p3dx_kinematics', 'teleop.launch.py', 'teleop:=false',
                       'show:=false', f'results_dir:={tmp_path / "R"}',
                       env={**ros2_env, 'DISPLAY': '', 'QT_QPA_PLATFORM': ''})
    launch.wait_for('): running')
    launch.interrupt_group()
    assert launch.end() == 0
    assert 'speed_gui' not in launch.output and '[ERROR]' not in launch.output


# ---- case 9: exit codes that follow docs/reliability.md ---------------------------------

@pytest.mark.parametrize('number', [signal.SIGINT, signal.SIGTERM])
def test_one_signal_during_the_video_of_a_finished_run_lets_it_finish_and_exits_0(
        processes, tmp_path, number):
    results = tmp_path / 'R'
    demo = processes(script('p3dx_demo'), 'go_to_pose', 'x:=2', 'y:=1', 'theta:=0',
                     'real_time_factor:=0', 'show:=false', 'video:=true',
                     f'results_dir:={results}')
    wait_until(lambda: list(results.glob('go_to_pose/*/.run.mp4.*.tmp')), 'video rendering')
    os.kill(demo.pid, number)
    assert demo.end() == 0, demo.output  # the scenario had ended: its own code
    run = latest_run(results, 'go_to_pose')
    assert (run / 'run.mp4').stat().st_size > 0
    assert metrics(results, 'go_to_pose')['outcome'] == 'completed'


HUP_WRAPPER = ('import os, signal, subprocess, sys; '
               'signal.signal(signal.SIGHUP, signal.SIG_IGN); '
               'log = open(sys.argv[2], "w"); code = subprocess.call(sys.argv[3:], stderr=log); '
               'open(sys.argv[1] + ".part", "w").write(str(code)); '
               'os.replace(sys.argv[1] + ".part", sys.argv[1])')
"""
Run a command on this terminal and write its exit code to a file, outliving a hang-up.

The file appears whole (renamed into place): a test that waits for it reads the code.
"""


@pytest.mark.parametrize('with_demo', [True, False])
def test_a_terminal_that_closes_under_teleop_saves_the_run_and_exits_129(
        tmux, processes, tmp_path, with_demo):
    results, exit_file, errors = tmp_path / 'R', tmp_path / 'exit', tmp_path / 'errors'
    namespace = f'/endings_hup_{int(with_demo)}'
    if with_demo:
        command = [script('p3dx_demo'), 'teleop', 'show:=false', f'results_dir:={results}',
                   '--ros-args', '-r', f'__ns:={namespace}']
    else:
        ros = ['--ros-args', '-r', f'__ns:={namespace}']
        processes(script('simulator'), *ros, '-p', 'wait_for_clients:=1')
        plotter = processes(script('path_plotter'), *ros, '-p', 'scenario:=teleop',
                            '-p', f'results_dir:={results}', '-p', 'show:=false')
        plotter.wait_for('recording scenario')
        command = [script('teleop_keyboard'), *ros]
    session = tmux('teleop_hup', ' '.join(
        [sys.executable, '-c', f"'{HUP_WRAPPER}'", str(exit_file), str(errors),
         *map(str, command)]))
    drive_a_tap_forward(session)
    session.kill()  # the terminal closes: SIGHUP, and reads fail with EIO
    wait_until(exit_file.exists, 'the exit code')
    assert exit_file.read_text() == '129', errors.read_text()
    assert 'Traceback' not in errors.read_text()
    if not with_demo:
        plotter.interrupt_group()  # path_plotter of its own terminal: saved on Ctrl-C
        assert plotter.end() == 0
    saved = metrics(results, 'teleop')
    assert saved['interrupted'] == ('SIGHUP' if with_demo else 'SIGINT')
    assert saved['path_length_sim_m'] > 0.05


# ---- issue 27, 1: the final record reaches path_plotter before the scenario node exits ----

def test_go_to_pose_exits_only_once_path_plotter_holds_its_final_record(processes, tmp_path):
    """
    path_plotter is frozen through the run and stopped the moment go_to_pose exits.

    go_to_pose is started as the launch files start it (``P3DX_LAUNCH_PID``, here this
    process): it then waits for path_plotter even if discovery has not shown it yet.
    """
    results = tmp_path / 'R'
    ros = ['--ros-args', '-r', '__ns:=/endings_final_record']
    processes(script('simulator'), *ros, '-p', 'wait_for_clients:=1', '-p',
              'real_time_factor:=0')
    plotter = processes(script('path_plotter'), *ros, '-p', 'scenario:=go_to_pose',
                        '-p', 'lockstep:=false', '-p', 'show:=false',
                        '-p', f'results_dir:={results}')
    plotter.wait_for('recording scenario')
    node = processes(script('go_to_pose'), '3', '1', '0', *ros,
                     env={**os.environ, 'P3DX_LAUNCH_PID': str(os.getpid())})
    node.wait_for('start [')
    os.kill(plotter.pid, signal.SIGSTOP)  # it falls behind the whole run
    node.wait_for('goal reached')
    os.kill(plotter.pid, signal.SIGCONT)
    assert node.end() == 0
    plotter.interrupt_group()  # what ros2 launch does when the scenario node has ended
    assert plotter.end() == 0
    saved = metrics(results, 'go_to_pose')
    assert saved['goal_reached'] is True and saved['outcome'] == 'completed'
    assert 'interrupted' not in saved and saved['samples'] > 1
    # Frozen, it may lose odom samples that the simulator's writer queue could not keep
    # (ideal_odom is transient local and has them all): then the record says so.
    assert saved['samples'] == saved['exact_samples'] or saved['gaps'], saved


def test_across_hosts_the_younger_simulator_stops_and_the_running_one_goes_on(
        two_hosts):  # noqa: F811 - the fixture
    """No lock file is shared by two hosts: the graph and the simulators' ages decide."""
    first = start_on(two_hosts['A'], 'simulator', '--ros-args', '-r', '__ns:=/robot1')
    try:
        deadline = time.monotonic() + LIMIT_S
        while 'simulator running' not in first.stderr.readline():
            assert first.poll() is None and time.monotonic() < deadline, 'no first simulator'
        second = start_on(two_hosts['B'], 'simulator', '--ros-args', '-r', '__ns:=/robot2')
        code, errors = end(second, timeout_s=LIMIT_S, interrupt=False)
        assert code == 2, errors
        assert '/robot1/p3dx_sim' in errors and 'namespace /robot2' in errors
    finally:
        code, errors = end(first)
    assert code == 0, errors  # it was never the one to stop
    assert 'another simulator on ROS_DOMAIN_ID' not in errors
