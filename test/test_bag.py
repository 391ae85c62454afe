"""
The bag of each run (path_plotter's bag/), read back by an independent reader.

Synthetic streams through an executor first (which messages go into which run's bag, with
which stamps), then whole runs: a default p3dx_demo go_to_pose, and runs ended by signals.
"""

import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from p3dx_kinematics.apps import p3dx_demo as demo
from p3dx_kinematics.nodes.path_plotter import PathPlotterNode
from p3dx_kinematics.ros.messages import make_odometry, yaw_to_quaternion
from p3dx_kinematics.ros.qos import IDEAL_ODOM_QOS, LATCHED_QOS, reliable_qos
from p3dx_kinematics.runs.bag_writer import is_bag_folder
from p3dx_kinematics.runs.run_folder import load_run
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_harness import latest_run, make_executor, sim_time_override, spin_until
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from bag_reading import bag_metadata, counts, distinct_odom_poses, metadata_counts, \
    read_bag, requires_bag_tools  # noqa: I100 - the test helpers after the package's imports

pytestmark = requires_bag_tools

STEP_NS = 20_000_000
GOAL = (2.0, 1.5, math.pi / 2)
URDF = '<robot name="p3dx_test"/>'


def sim_pose(t_s):
    return (0.3 * t_s, 0.05 * t_s * t_s, math.remainder(0.8 * t_s, 2 * math.pi))


def stamp(t_ns):
    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


class FakeSimulator(Node):
    """What the simulator and a scenario node publish, stepped by hand: clock first."""

    def __init__(self, context, namespace=''):
        super().__init__('fake_simulator', context=context, namespace=namespace)
        stream = reliable_qos(1000)
        self.clock = self.create_publisher(Clock, '/clock', stream)
        self.odom = self.create_publisher(Odometry, 'odom', stream)
        self.ideal = self.create_publisher(Odometry, 'ideal_odom', IDEAL_ODOM_QOS)
        self.joints = self.create_publisher(JointState, 'joint_states', stream)
        self.state = self.create_publisher(String, 'p3dx_sim/state', LATCHED_QOS)
        self.info = self.create_publisher(String, 'scenario_info', LATCHED_QOS)
        self.goal = self.create_publisher(PoseStamped, 'goal_pose', LATCHED_QOS)
        self.description = self.create_publisher(String, 'robot_description', LATCHED_QOS)

    def publishers(self):
        return (self.clock, self.odom, self.ideal, self.joints, self.state, self.info,
                self.goal, self.description)

    def publish_latched(self, info_title):
        self.description.publish(String(data=URDF))
        self.info.publish(String(data=json.dumps({'scenario': 'go_to_pose',
                                                  'title': info_title, 'metrics': {}})))
        goal = PoseStamped()
        goal.header.frame_id = 'odom'
        goal.pose.position.x, goal.pose.position.y = GOAL[0], GOAL[1]
        goal.pose.orientation = yaw_to_quaternion(GOAL[2])
        self.goal.publish(goal)
        self.state.publish(String(data='running'))


def step(executor, fake, plotter, t_ns):
    """Publish the clock of t, wait until path_plotter has it, then the sample of t."""
    fake.clock.publish(Clock(clock=stamp(t_ns)))
    recorder = plotter.bag_recorder
    assert spin_until(executor, lambda: plotter.get_clock().now().nanoseconds == t_ns
                      and (recorder.clock_ns == t_ns or not recorder.enabled))
    t_s = t_ns * 1e-9
    fake.odom.publish(make_odometry(stamp(t_ns), sim_pose(t_s)))
    fake.ideal.publish(make_odometry(stamp(t_ns), sim_pose(t_s)))
    joints = JointState(name=['left_wheel_joint', 'right_wheel_joint'], velocity=[1.0, 2.0])
    joints.header.stamp = stamp(t_ns)
    fake.joints.publish(joints)
    assert spin_until(executor, lambda: plotter.recording_snapshot().sim.last_time_s
                      == pytest.approx(t_s, abs=1e-12)
                      and plotter.recording_snapshot().exact.last_time_s
                      == pytest.approx(t_s, abs=1e-12))


@pytest.fixture
def rig(ros_context, tmp_path):
    """Yield ``start(namespace='', bag=True) -> (executor, fake, plotter)``."""
    made = []

    def start(namespace='', bag=True):
        fake = FakeSimulator(ros_context, namespace)
        plotter = PathPlotterNode(context=ros_context, namespace=namespace, parameter_overrides=[
            sim_time_override(), Parameter('scenario', value='go_to_pose'),
            Parameter('results_dir', value=str(tmp_path / 'results')),
            Parameter('show', value=False), Parameter('bag', value=bag),
            Parameter('lockstep', value=False)])
        executor = make_executor(ros_context, fake, plotter)
        made.append((executor, fake, plotter))
        # Without a bag nothing here subscribes robot_description.
        wanted = fake.publishers() if bag else (fake.odom, fake.ideal, fake.state, fake.goal)
        assert spin_until(executor, lambda: all(p.get_subscription_count() > 0 for p in wanted))
        return executor, fake, plotter
    yield start
    for executor, fake, plotter in made:
        for node in (plotter, fake):
            executor.remove_node(node)
            node.destroy_node()


def run_until_stopped(executor, fake, plotter, samples, first_ns=0):
    for index in range(samples):
        step(executor, fake, plotter, first_ns + index * STEP_NS)
    saves = len(plotter.saved_runs)
    fake.state.publish(String(data='stopped'))
    assert spin_until(executor, lambda: len(plotter.saved_runs) > saves)
    return plotter.saved_runs[-1]


def assert_odom_equals_csv(run_folder, bag_messages, topic='/odom'):
    """Every odom pose in the bag is the CSV row of its stamp, to 1e-12, and no row is missing."""
    run = load_run(run_folder)
    poses = distinct_odom_poses(bag_messages, topic)
    assert len(poses) == len(run.times_s)
    for (t_s, x, y, theta), t_csv, row in zip(poses, run.times_s, run.sim_poses):
        assert t_s == pytest.approx(t_csv, abs=1e-12)
        assert (x, y) == pytest.approx((row[0], row[1]), abs=1e-12)
        assert math.remainder(theta - row[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


def test_a_stopped_run_has_a_complete_bag_of_every_topic_stamped_in_sim_time(rig):
    executor, fake, plotter = rig()
    fake.publish_latched('first')
    saved = run_until_stopped(executor, fake, plotter, 30)
    bag = saved.folder / 'bag'
    assert saved.paths['bag'] == bag and is_bag_folder(bag)
    _, summary, messages = read_bag(bag)
    assert counts(messages) == metadata_counts(bag) == {
        '/clock': 30, '/odom': 30, '/ideal_odom': 30, '/joint_states': 30,
        '/robot_description': 1, '/scenario_info': 1, '/goal_pose': 1, '/p3dx_sim/state': 2}
    assert_odom_equals_csv(saved.folder, messages)
    # Received at the sim time of the last /clock: each sample at its own stamp.
    for message in messages:
        if message.topic in ('/odom', '/ideal_odom', '/joint_states'):
            header = message.ros.header.stamp
            assert message.log_time_ns == header.sec * 10**9 + header.nanosec
    latched = [m for m in messages if m.topic in ('/robot_description', '/goal_pose')]
    assert all(m.log_time_ns == 0 for m in latched)
    assert next(m.ros.data for m in messages if m.topic == '/robot_description') == URDF
    states = [m.ros.data for m in messages if m.topic == '/p3dx_sim/state']
    assert states == ['running', 'stopped']
    info = bag_metadata(bag)
    assert info['starting_time']['nanoseconds_since_epoch'] == 0
    assert info['duration']['nanoseconds'] == 29 * STEP_NS


def test_each_run_after_a_reset_has_its_own_bag_that_starts_with_the_latched_state(rig):
    executor, fake, plotter = rig()
    fake.publish_latched('first')
    for index in range(20):
        step(executor, fake, plotter, index * STEP_NS)
    # A reset: time goes back to 0 and a new run begins in a folder of its own.
    second = run_until_stopped(executor, fake, plotter, 15, first_ns=0)
    first = plotter.saved_runs[0]
    assert (first.reason, second.reason) == ('reset', 'stopped')
    assert first.folder != second.folder
    _, _, first_messages = read_bag(first.folder / 'bag')
    _, _, second_messages = read_bag(second.folder / 'bag')
    assert counts(first_messages)['/odom'] == 20
    assert counts(second_messages)['/odom'] == 15
    assert_odom_equals_csv(first.folder, first_messages)
    assert_odom_equals_csv(second.folder, second_messages)
    # The second bag is complete in itself: the robot model, goal and info come first.
    assert {m.topic for m in second_messages[:4]} == {
        '/robot_description', '/scenario_info', '/goal_pose', '/p3dx_sim/state'}
    assert all(m.log_time_ns == 0 for m in second_messages[:4])
    # Nothing of the first run in the second bag: it never goes past 14 steps.
    assert max(m.log_time_ns for m in second_messages) == 14 * STEP_NS
    assert max(m.log_time_ns for m in first_messages) == 19 * STEP_NS


def test_topics_of_a_namespaced_run_are_recorded_with_their_names_in_the_graph(rig):
    executor, fake, plotter = rig(namespace='robot1')
    fake.publish_latched('namespaced')
    saved = run_until_stopped(executor, fake, plotter, 5)
    topics = set(metadata_counts(saved.folder / 'bag'))
    assert {'/robot1/odom', '/robot1/ideal_odom', '/robot1/robot_description',
            '/robot1/p3dx_sim/state', '/clock'} <= topics
    assert not any(topic in topics for topic in ('/odom', '/ideal_odom'))


def test_the_type_hash_of_each_topic_is_the_one_the_ros_graph_announces(rig):
    executor, fake, plotter = rig()
    fake.publish_latched('hashes')
    saved = run_until_stopped(executor, fake, plotter, 3)
    for entry in bag_metadata(saved.folder / 'bag')['topics_with_message_count']:
        topic = entry['topic_metadata']
        publishers = plotter.get_publishers_info_by_topic(topic['name'])
        assert publishers, topic['name']
        assert {str(info.topic_type_hash) for info in publishers} \
            == {topic['type_description_hash']}, topic['name']
        assert {info.topic_type for info in publishers} == {topic['type']}


def test_bag_false_writes_no_bag(rig):
    executor, fake, plotter = rig(bag=False)
    fake.publish_latched('no bag')
    saved = run_until_stopped(executor, fake, plotter, 5)
    assert not (saved.folder / 'bag').exists()
    assert 'bag' not in saved.paths


# ---- whole runs ------------------------------------------------------------------------

@pytest.mark.e2e
def test_a_default_go_to_pose_run_has_a_bag_that_agrees_with_its_csv(tmp_path):
    results = tmp_path / 'R'
    assert demo.main(['p3dx_demo', 'go_to_pose', 'real_time_factor:=0', 'show:=false',
                      f'results_dir:={results}']) == 0
    folder = latest_run(results, 'go_to_pose')
    bag = folder / 'bag'
    _, summary, messages = read_bag(bag)
    found = counts(messages)
    assert found == metadata_counts(bag)
    expected = {'/clock', '/odom', '/ideal_odom', '/joint_states', '/robot_description',
                '/scenario_info', '/goal_pose', '/p3dx_sim/state', '/p3dx_sim/config',
                '/p3dx_sim/lockstep/answer'}
    try:
        import tf2_msgs.msg  # noqa: F401 - without it (pip route) the simulator has no TF
        expected |= {'/tf', '/tf_static'}
    except ImportError:
        pass
    assert set(found) == expected
    assert_odom_equals_csv(folder, messages)
    # The commands: go_to_pose's lockstep answers, one per sample, as the CSV has them.
    run = load_run(folder)
    commands = {}
    for message in messages:
        answer = message.ros
        if message.topic == '/p3dx_sim/lockstep/answer' and answer.header.frame_id \
                == '/go_to_pose':
            commands[answer.header.stamp.sec + answer.header.stamp.nanosec * 1e-9] = \
                tuple(answer.velocity)
    csv_commands = dict(zip(run.times_s, zip(run.column('left_wheel_cmd_rad_s'),
                                             run.column('right_wheel_cmd_rad_s'))))
    matched = [t for t in csv_commands if t in commands]
    assert len(matched) >= len(run.times_s) - 1
    for t in matched:
        assert commands[t] == pytest.approx(csv_commands[t], abs=1e-12)
    assert '<robot' in next(m.ros.data for m in messages if m.topic == '/robot_description')
    info = bag_metadata(bag)
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['message_count'] == summary.statistics.message_count == len(messages)


def run_process(tmp_path, *arguments):
    log = open(tmp_path / f'{arguments[0]}_{time.monotonic_ns()}.err', 'w')
    process = subprocess.Popen([str(Path(sys.executable).parent / arguments[0]),
                                *arguments[1:]], stdin=subprocess.DEVNULL,
                               stdout=subprocess.DEVNULL, stderr=log)
    process.log = Path(log.name)
    return process


def wait_for(process, text, limit_s=60.0):
    """Wait until ``text`` is in the process's stderr (a safety limit, not a measurement)."""
    deadline = time.monotonic() + limit_s
    while text not in process.log.read_text(errors='replace'):
        assert process.poll() is None, process.log.read_text()
        assert time.monotonic() < deadline, process.log.read_text()
        time.sleep(0.05)


@pytest.fixture
def processes():
    started = []
    yield started
    for process in started:
        if process.poll() is None:
            process.kill()
            process.wait()


@pytest.mark.e2e
def test_a_run_ended_by_two_ctrl_c_has_a_complete_bag_ending_at_the_last_csv_row(
        tmp_path, processes):
    results = tmp_path / 'R'
    process = run_process(tmp_path, 'p3dx_demo', 'go_to_pose', 'show:=false',
                          f'results_dir:={results}')
    processes.append(process)
    wait_for(process, 'start [')
    time.sleep(1.0)  # a second of driving: a bag with something in it
    process.send_signal(signal.SIGINT)
    time.sleep(0.3)
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=60) == 130
    folder = latest_run(results, 'go_to_pose')
    assert json.loads((folder / 'go_to_pose_metrics.json').read_text())['interrupted'] \
        == 'SIGINT'
    bag = folder / 'bag'
    assert is_bag_folder(bag)
    _, _, messages = read_bag(bag)
    assert counts(messages) == metadata_counts(bag)
    assert_odom_equals_csv(folder, messages)
    run = load_run(folder)
    assert len(run.times_s) > 10
    assert distinct_odom_poses(messages)[-1][0] == pytest.approx(run.times_s[-1], abs=1e-12)


@pytest.mark.e2e
@pytest.mark.parametrize('number', [signal.SIGTERM, signal.SIGHUP])
def test_a_standalone_namespaced_path_plotter_ended_by_a_signal_completes_its_bag(
        tmp_path, processes, number):
    results = tmp_path / 'R'
    ros = ['--ros-args', '-r', f'__ns:=/bag_{number.name.lower()}']
    simulator = run_process(tmp_path, 'simulator', *ros)
    processes.append(simulator)
    plotter = run_process(tmp_path, 'path_plotter', *ros, '-p', 'scenario:=teleop',
                          '-p', f'results_dir:={results}', '-p', 'show:=false')
    processes.append(plotter)
    wait_for(plotter, 'recording scenario')
    wait_for(simulator, 'running')
    deadline = time.monotonic() + 60.0  # a safety limit, not a measurement
    while not list(results.glob('teleop/*/bag')):  # its bag opened: the run is under way
        assert plotter.poll() is None and time.monotonic() < deadline, plotter.log.read_text()
        time.sleep(0.1)
    time.sleep(0.5)
    plotter.send_signal(number)
    assert plotter.wait(timeout=60) == 0
    simulator.send_signal(signal.SIGINT)
    assert simulator.wait(timeout=60) == 0
    folder = latest_run(results, 'teleop')
    bag = folder / 'bag'
    _, _, messages = read_bag(bag)
    prefix = f'/bag_{number.name.lower()}'
    assert counts(messages) == metadata_counts(bag)
    assert {f'{prefix}/odom', f'{prefix}/joint_states', f'{prefix}/robot_description',
            '/clock'} <= set(counts(messages))
    assert_odom_equals_csv(folder, messages, topic=f'{prefix}/odom')
    assert os.path.getsize(folder / 'teleop_trajectory.csv') > 0
