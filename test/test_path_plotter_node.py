"""Specification of the path_plotter node, driven by synthetic streams through an executor."""

import contextlib
import csv
import json
import math
import os
from pathlib import Path
import signal
import threading

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
import matplotlib.image
from nav_msgs.msg import Odometry
import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.nodes import path_plotter
from p3dx_kinematics.nodes.path_plotter import main, PathPlotterNode
from p3dx_kinematics.ros.messages import make_odometry, yaw_to_quaternion
from p3dx_kinematics.ros.process import run_node
from p3dx_kinematics.ros.qos import IDEAL_ODOM_QOS, LATCHED_QOS, reliable_qos
from p3dx_kinematics.runs import run_keeper
from p3dx_kinematics.runs.run_folder import CSV_COLUMNS
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from ros_harness import latest_run, make_executor, sim_time_override, spin_until
from std_msgs.msg import String

GOAL = (2.0, 1.5, math.pi / 2)
STREAM_QOS = reliable_qos(1000)


def exact_pose(t):
    """Return the synthetic exact pose at t: a straight line and a steady turn."""
    return (0.3 * t, 0.05 * t, math.remainder(1.0 * t, 2 * math.pi))


def sim_pose(t):
    """Return the synthetic simulated pose: the exact one, drifting off by 0.02 m/s in x."""
    x, y, theta = exact_pose(t)
    return (x + 0.02 * t, y, math.remainder(theta + 0.01, 2 * math.pi))


def stamp(t):
    return Time(sec=int(math.floor(t)), nanosec=int(round((t - math.floor(t)) * 1e9)))


class FakeScenario(Node):
    """Publish what the simulator and a scenario node would: odom, ideal_odom, state, ..."""

    def __init__(self, context):
        super().__init__('fake_scenario', context=context)
        self.odom = self.create_publisher(Odometry, 'odom', STREAM_QOS)
        self.ideal = self.create_publisher(Odometry, 'ideal_odom', IDEAL_ODOM_QOS)
        self.state = self.create_publisher(String, 'p3dx_sim/state', LATCHED_QOS)
        self.info = self.create_publisher(String, 'scenario_info', LATCHED_QOS)
        self.goal = self.create_publisher(PoseStamped, 'goal_pose', LATCHED_QOS)

    def publishers_matched(self):
        return all(p.get_subscription_count() > 0
                   for p in (self.odom, self.ideal, self.state, self.info, self.goal))

    def publish_state(self, value):
        self.state.publish(String(data=value))

    def publish_info(self, title, metrics):
        self.info.publish(String(data=json.dumps(
            {'scenario': 'go_to_pose', 'title': title, 'metrics': metrics})))

    def publish_goal(self):
        msg = PoseStamped()
        msg.header.frame_id = 'odom'
        msg.pose.position.x, msg.pose.position.y = GOAL[0], GOAL[1]
        msg.pose.orientation = yaw_to_quaternion(GOAL[2])
        self.goal.publish(msg)


def make_plotter(context, results_dir, scenario='go_to_pose', overrides=()):
    return PathPlotterNode(context=context, parameter_overrides=[
        sim_time_override(),
        Parameter('scenario', Parameter.Type.STRING, scenario),
        Parameter('results_dir', Parameter.Type.STRING, str(results_dir)),
        Parameter('show', Parameter.Type.BOOL, False),
        *overrides,
    ])


def publish_run(executor, fake, sim_times, exact_times):
    """Publish both streams interleaved in stamp order, as they would arrive."""
    events = [(t, 'odom') for t in sim_times] + [(t, 'ideal') for t in exact_times]
    for t, kind in sorted(events):
        if kind == 'odom':
            fake.odom.publish(make_odometry(stamp(t), sim_pose(t)))
        else:
            fake.ideal.publish(make_odometry(stamp(t), exact_pose(t)))
        executor.spin_once(timeout_sec=0.0)


@pytest.fixture
def rig(ros_context, tmp_path):
    """Yield (executor, fake scenario, factory of plotter nodes added to the executor)."""
    fake = FakeScenario(ros_context)
    executor = make_executor(ros_context, fake)
    nodes = []

    def add_plotter(results_dir=tmp_path / 'results', scenario='go_to_pose', overrides=()):
        plotter = make_plotter(ros_context, results_dir, scenario, overrides)
        executor.add_node(plotter)
        nodes.append(plotter)
        assert spin_until(executor, fake.publishers_matched, 5.0)
        return plotter

    yield executor, fake, add_plotter
    for node in nodes + [fake]:
        executor.remove_node(node)
        node.destroy_node()


def received(plotter, sim_count, exact_count):
    snapshot = plotter.recording_snapshot()
    return len(snapshot.sim) == sim_count and len(snapshot.exact) == exact_count


@pytest.mark.e2e
def test_stopped_saves_files_whose_figures_equal_an_independent_computation(rig, tmp_path):
    executor, fake, add_plotter = rig
    plotter = add_plotter()
    fake.publish_goal()
    fake.publish_info('goal [2.0, 1.5, 90 deg], k_rho=0.3', {'time_to_goal_s': 7.5})
    fake.publish_state('running')
    sim_times = np.round(np.arange(0.01, 8.0, 0.04), 6)  # 25 Hz, 0.01 s offset
    exact_times = np.round(np.arange(0.0, 7.61, 0.1), 6)  # 10 Hz, ends before odom does
    publish_run(executor, fake, sim_times, exact_times)
    assert spin_until(executor, lambda: received(plotter, len(sim_times), len(exact_times)))
    assert spin_until(executor, lambda: plotter.recording_snapshot().goal is not None)
    fake.publish_state('stopped')
    assert spin_until(executor, lambda: len(plotter.saved_runs) == 1, 10.0)

    results = latest_run(tmp_path / 'results', 'go_to_pose')
    assert plotter.saved_runs[0].folder == results
    assert sorted(p.name for p in results.iterdir()) == [
        'bag', 'go_to_pose_controller.png', 'go_to_pose_error.png', 'go_to_pose_metrics.json',
        'go_to_pose_trajectory.csv', 'go_to_pose_trajectory.png']
    for name in ('go_to_pose_error.png', 'go_to_pose_trajectory.png'):
        assert matplotlib.image.imread(results / name).shape[:2] == (780, 1040)
    # The controller figure is taller: 8 x 10 in.
    assert matplotlib.image.imread(results / 'go_to_pose_controller.png').shape[:2] == (
        1300, 1040)

    # Independent calculation: the exact pose is known in closed form at every odom stamp.
    inside = sim_times <= exact_times[-1]
    sim = np.array([sim_pose(t) for t in sim_times])
    truth = np.array([exact_pose(t) for t in sim_times])
    error = np.hypot(sim[:, 0] - truth[:, 0], sim[:, 1] - truth[:, 1])[inside]
    heading = np.remainder(sim[:, 2] - truth[:, 2] + math.pi, 2 * math.pi) - math.pi

    metrics = json.loads((results / 'go_to_pose_metrics.json').read_text())
    assert metrics == plotter.saved_runs[0].metrics
    assert metrics['scenario'] == 'go_to_pose'
    assert metrics['title'] == 'goal [2.0, 1.5, 90 deg], k_rho=0.3'
    assert metrics['time_to_goal_s'] == 7.5
    assert metrics['samples'] == len(sim_times)
    assert metrics['error_samples'] == int(inside.sum())
    assert metrics['sim_duration_s'] == pytest.approx(sim_times[-1] - sim_times[0])
    assert metrics['final_position_error_m'] == pytest.approx(error[-1], abs=1e-7)
    assert metrics['max_position_error_m'] == pytest.approx(error.max(), abs=1e-7)
    assert metrics['rms_position_error_m'] == pytest.approx(np.sqrt(np.mean(error ** 2)),
                                                            abs=1e-7)
    assert metrics['final_heading_error_rad'] == pytest.approx(heading[inside][-1], abs=1e-6)
    assert metrics['final_heading_error_deg'] == pytest.approx(0.01 * 180 / math.pi, abs=1e-4)
    assert metrics['path_length_sim_m'] == pytest.approx(
        np.sum(np.hypot(np.diff(sim[:, 0]), np.diff(sim[:, 1]))), rel=1e-9)
    assert metrics['path_length_exact_m'] == pytest.approx(
        math.hypot(0.3, 0.05) * exact_times[-1], rel=1e-9)
    assert metrics['goal'] == pytest.approx(list(GOAL))
    assert metrics['final_distance_to_goal_m'] == pytest.approx(
        math.hypot(sim[-1, 0] - GOAL[0], sim[-1, 1] - GOAL[1]), abs=1e-9)

    with open(results / 'go_to_pose_trajectory.csv', newline='') as stream:
        rows = list(csv.reader(stream))
    assert tuple(rows[0]) == CSV_COLUMNS
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (len(sim_times), len(CSV_COLUMNS))
    np.testing.assert_allclose(table[:, 0], sim_times, atol=1e-9)
    np.testing.assert_allclose(table[inside, 4:6], truth[inside, :2], atol=1e-9)
    np.testing.assert_allclose(table[inside, 7], error, atol=1e-7)
    assert np.all(np.isnan(table[~inside, 7]))
    np.testing.assert_allclose(table[:, 9], np.hypot(sim[:, 0] - GOAL[0], sim[:, 1] - GOAL[1]),
                               atol=1e-9)

    # Nothing new since: neither a repeated stopped nor the shutdown writes again.
    fake.publish_state('stopped')
    spin_until(executor, lambda: False, 0.4)
    plotter.shutdown()
    assert len(plotter.saved_runs) == 1


@pytest.mark.e2e
def test_second_stopped_after_a_reset_writes_the_new_run_into_a_folder_of_its_own(rig,
                                                                                  tmp_path):
    executor, fake, add_plotter = rig
    plotter = add_plotter()
    fake.publish_state('running')
    first = np.round(np.arange(0.0, 3.0, 0.05), 6)
    publish_run(executor, fake, first, first)
    assert spin_until(executor, lambda: received(plotter, len(first), len(first)))
    fake.publish_state('stopped')
    assert spin_until(executor, lambda: len(plotter.saved_runs) == 1, 10.0)

    # Reset: time starts again from zero; a shorter second run.
    fake.publish_state('running')
    second = np.round(np.arange(0.0, 1.0, 0.05), 6)
    publish_run(executor, fake, second, second)
    assert spin_until(executor, lambda: received(plotter, len(second), len(second)))
    assert plotter.run_index == 1
    fake.publish_state('stopped')
    assert spin_until(executor, lambda: len(plotter.saved_runs) == 2, 10.0)

    saved = plotter.saved_runs[1]
    assert saved.run_index == 1 and saved.reason == 'stopped'
    assert saved.folder == latest_run(tmp_path / 'results', 'go_to_pose')
    metrics = json.loads((saved.folder / 'go_to_pose_metrics.json').read_text())
    assert metrics['samples'] == len(second)
    assert metrics['sim_duration_s'] == pytest.approx(second[-1])
    # The first run is still there, untouched, in its own folder.
    first_folder = plotter.saved_runs[0].folder
    assert first_folder != saved.folder and first_folder.parent == saved.folder.parent
    first_metrics = json.loads((first_folder / 'go_to_pose_metrics.json').read_text())
    assert first_metrics['samples'] == len(first)


@pytest.mark.e2e
def test_a_results_dir_that_becomes_unwritable_is_reported_and_nothing_crashes(rig, tmp_path):
    executor, fake, add_plotter = rig
    blocker = tmp_path / 'a_file'
    plotter = add_plotter(results_dir=blocker / 'results')
    # Writable at start-up (checked then); a file in the folder's place by the time it saves.
    (blocker / 'results').rmdir()
    blocker.rmdir()
    blocker.write_text('not a folder')
    times = np.round(np.arange(0.0, 1.0, 0.1), 6)
    publish_run(executor, fake, times, times)
    assert spin_until(executor, lambda: received(plotter, len(times), len(times)))
    fake.publish_state('stopped')
    assert spin_until(executor, lambda: len(plotter.failed_saves) == 1, 10.0)
    assert str(blocker / 'results') in plotter.failed_saves[0]
    assert plotter.saved_runs == []
    # Still recording, and the shutdown retries (and reports) without raising.
    fake.odom.publish(make_odometry(stamp(5.0), sim_pose(5.0)))
    assert spin_until(executor, lambda: len(plotter.recording_snapshot().sim) == len(times) + 1)
    plotter.shutdown()
    assert len(plotter.failed_saves) == 2


def test_an_impossible_results_dir_refuses_to_start(ros_context, tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a folder')
    with pytest.raises(InputError) as error:
        make_plotter(ros_context, blocker / 'results')
    assert str(blocker / 'results') in str(error.value)


def test_shutdown_saves_unsaved_teleop_data_without_error_plot(rig, tmp_path):
    executor, fake, add_plotter = rig
    plotter = add_plotter(scenario='teleop')
    times = np.round(np.arange(0.0, 0.5, 0.05), 6)
    publish_run(executor, fake, times, [])
    assert spin_until(executor, lambda: received(plotter, len(times), 0))
    plotter.shutdown()
    assert [run.reason for run in plotter.saved_runs] == ['shutdown']
    assert sorted(p.name for p in latest_run(tmp_path / 'results', 'teleop').iterdir()) == [
        'bag', 'teleop_metrics.json', 'teleop_trajectory.csv', 'teleop_trajectory.png']
    assert plotter.saved_runs[0].metrics['final_position_error_m'] is None


def test_a_single_sample_after_a_reset_does_not_replace_the_saved_run(rig, tmp_path):
    executor, fake, add_plotter = rig
    plotter = add_plotter(scenario='teleop')
    first = np.round(np.arange(1.0, 3.0, 0.05), 6)
    publish_run(executor, fake, first, [])
    assert spin_until(executor, lambda: received(plotter, len(first), 0))
    fake.odom.publish(make_odometry(stamp(0.0), sim_pose(0.0)))  # a reset
    assert spin_until(executor, lambda: len(plotter.saved_runs) == 1, 10.0)
    assert plotter.saved_runs[0].reason == 'reset' and plotter.run_index == 1
    plotter.shutdown()
    assert len(plotter.saved_runs) == 1
    run = latest_run(tmp_path / 'results', 'teleop')
    assert run == plotter.saved_runs[0].folder
    metrics = json.loads((run / 'teleop_metrics.json').read_text())
    assert metrics['samples'] == len(first)


def publish_word(executor, fake, plotter, check, **info):
    """Publish one scenario_info (the keys of ``info``) and spin until ``check()``."""
    info.setdefault('scenario', 'go_to_pose')
    fake.info.publish(String(data=json.dumps(info)))
    assert spin_until(executor, check, 5.0)


def event_list(plotter):
    return plotter.recording_snapshot().events


def test_events_sent_once_each_are_put_together_repeats_ignored_losses_counted(rig):
    executor, fake, add_plotter = rig
    plotter = add_plotter()
    publish_run(executor, fake, [0.0, 0.1], [])
    assert spin_until(executor, lambda: received(plotter, 2, 0))

    words = []

    def word(events_from, events, events_of='node-a'):
        # Each word has a title of its own: its arrival is seen even when it adds nothing.
        words.append(f'word {len(words)}')
        publish_word(executor, fake, plotter,
                     lambda: plotter.recording_snapshot().title == words[-1], title=words[-1],
                     events_from=events_from, events_of=events_of, t_s=0.1,
                     events=[{'t_s': t, 'label': label} for t, label in events])

    word(0, [(0.0, 'a')])
    word(1, [(0.02, 'b'), (0.04, 'c')])
    word(1, [(0.02, 'b'), (0.04, 'c')])  # the same message again: nothing new
    word(3, [])  # the title or metrics only
    word(5, [(0.1, 'f')])  # two events were lost before this one
    assert event_list(plotter) == [(0.0, 'a'), (0.02, 'b'), (0.04, 'c'), (0.1, 'f')]
    assert plotter.recording_snapshot().missing_events == 2
    # A restarted node counts from 0 again: its events are new, not repeats.
    word(0, [(0.06, 'again')], events_of='node-b')
    assert event_list(plotter)[3] == (0.06, 'again')
    assert len(event_list(plotter)) == 5
    plotter.shutdown()
    metrics = plotter.saved_runs[0].metrics
    assert metrics['missing_events'] == 2 and len(metrics['events']) == 5


def test_the_final_word_after_a_reset_goes_to_the_run_it_speaks_of(rig, tmp_path):
    executor, fake, add_plotter = rig
    plotter = add_plotter()
    fake.publish_state('running')
    publish_word(executor, fake, plotter, lambda: plotter.recording_snapshot().final is False,
                 title='goal A', metrics={}, final=False, t_s=None)
    first = np.round(np.arange(0.0, 3.0, 0.05), 6)
    publish_run(executor, fake, first, [])
    assert spin_until(executor, lambda: received(plotter, len(first), 0))
    # The reset's sample comes before the scenario node's word about it.
    fake.odom.publish(make_odometry(stamp(0.0), sim_pose(0.0)))
    assert spin_until(executor, lambda: plotter.run_index == 1 and plotter.holding_run)
    assert plotter.saved_runs == []  # the run waits for its word
    reason = 'the simulation was reset (sim time went back from 2.950 s to 0.000 s)'
    publish_word(executor, fake, plotter, lambda: len(plotter.saved_runs) == 1,
                 title='goal A', metrics={'aborted': reason}, final=True, t_s=2.95)
    saved = plotter.saved_runs[0]
    assert (saved.run_index, saved.reason) == (0, 'reset')
    assert saved.metrics['outcome'] == 'aborted' and saved.metrics['aborted'] == reason
    assert saved.metrics['samples'] == len(first)
    # The new run has no word of its own: its one sample is not saved, nor marked aborted.
    assert plotter.recording_snapshot().final is None
    plotter.shutdown()
    assert len(plotter.saved_runs) == 1


def test_a_run_ended_by_a_reset_is_saved_as_it_is_when_its_word_never_comes(
        rig, monkeypatch):
    monkeypatch.setattr(path_plotter, 'COMPLETE_WAIT_LIMIT_S', 0.2)
    executor, fake, add_plotter = rig
    plotter = add_plotter()
    publish_word(executor, fake, plotter, lambda: plotter.recording_snapshot().final is False,
                 title='goal A', metrics={}, final=False)
    first = np.round(np.arange(0.0, 1.0, 0.05), 6)
    publish_run(executor, fake, first, [])
    assert spin_until(executor, lambda: received(plotter, len(first), 0))
    fake.odom.publish(make_odometry(stamp(0.0), sim_pose(0.0)))
    # The scenario node died with the old run: the run is saved as it is, 'unfinished'.
    assert spin_until(executor, lambda: len(plotter.saved_runs) == 1, 10.0)
    assert plotter.saved_runs[0].metrics['outcome'] == 'unfinished'
    assert not plotter.holding_run


def test_a_word_from_after_a_reset_not_seen_yet_waits_for_that_run(rig):
    executor, fake, add_plotter = rig
    plotter = add_plotter(scenario='teleop')
    publish_word(executor, fake, plotter, lambda: plotter.recording_snapshot().title,
                 scenario='teleop', title='speed 0.50-1.00 m/s', metrics={}, t_s=None)
    first = np.round(np.arange(0.0, 5.0, 0.05), 6)
    publish_run(executor, fake, first, [])
    assert spin_until(executor, lambda: received(plotter, len(first), 0))
    # teleop saw the clock go back (Stop, Start) before path_plotter saw the new run.
    publish_word(executor, fake, plotter, lambda: plotter.runs.pending_info, scenario='teleop',
                 title='speed 1.00 m/s', metrics={'min_speed_m_s': 1.0}, t_s=0.0)
    assert plotter.recording_snapshot().title == 'speed 0.50-1.00 m/s'
    publish_run(executor, fake, [0.0, 0.05, 0.1], [])
    assert spin_until(executor, lambda: plotter.run_index == 1 and received(plotter, 3, 0))
    assert plotter.saved_runs[0].metrics['title'] == 'speed 0.50-1.00 m/s'
    assert plotter.recording_snapshot().title == 'speed 1.00 m/s'
    assert plotter.recording_snapshot().scenario_metrics == {'min_speed_m_s': 1.0}


def test_a_counted_word_held_up_for_seconds_of_sim_time_goes_to_its_own_run(rig):
    executor, fake, add_plotter = rig
    plotter = add_plotter(scenario='profile')
    publish_word(executor, fake, plotter, lambda: plotter.recording_snapshot().title,
                 scenario='profile', title='profile t.txt', t_s=None, events_from=0,
                 events_of='follower', clock_resets=0)
    samples = np.round(np.arange(0.0, 5.0, 0.05), 6)
    publish_run(executor, fake, samples, [])
    assert spin_until(executor, lambda: received(plotter, len(samples), 0))
    # The first segment's event at t = 0, delivered 5 s of sim time late (a loaded machine
    # at real_time_factor 0): the same clock resets as the word before, so the same run.
    publish_word(executor, fake, plotter, lambda: event_list(plotter), scenario='profile',
                 title='profile t.txt', t_s=0.0, events_from=0, events_of='follower',
                 clock_resets=0, events=[{'t_s': 0.0, 'label': 'line 2'}])
    assert event_list(plotter) == [(0.0, 'line 2')] and not plotter.runs.pending_info
    # teleop-like: a word with one more reset is the next run's, before its first sample.
    publish_word(executor, fake, plotter, lambda: plotter.runs.pending_info, scenario='profile',
                 title='after the reset', t_s=0.0, events_from=1, events_of='follower',
                 clock_resets=1)
    assert plotter.recording_snapshot().title == 'profile t.txt'


def test_a_single_sample_with_its_final_word_is_a_run_of_its_own(rig, tmp_path):
    executor, fake, add_plotter = rig
    plotter = add_plotter()
    fake.publish_goal()
    publish_run(executor, fake, [0.0], [0.0])
    assert spin_until(executor, lambda: received(plotter, 1, 1))
    publish_word(executor, fake, plotter, lambda: plotter.recording_snapshot().final,
                 title='goal at the start', metrics={'goal_reached': True}, final=True,
                 t_s=0.0)
    fake.publish_state('stopped')
    assert spin_until(executor, lambda: len(plotter.saved_runs) == 1, 10.0)
    run = latest_run(tmp_path / 'results', 'go_to_pose')
    metrics = json.loads((run / 'go_to_pose_metrics.json').read_text())
    assert metrics['samples'] == 1 and metrics['outcome'] == 'completed'
    assert metrics['sim_duration_s'] == 0.0 and metrics['path_length_sim_m'] == 0.0
    assert metrics['final_position_error_m'] == pytest.approx(
        math.hypot(*np.subtract(sim_pose(0.0)[:2], exact_pose(0.0)[:2])))
    assert len((run / 'go_to_pose_trajectory.csv').read_text().splitlines()) == 2
    for name in ('trajectory', 'error', 'controller'):
        assert matplotlib.image.imread(run / f'go_to_pose_{name}.png').shape[1] == 1040


def test_odom_stamps_further_apart_than_the_period_are_a_gap_in_the_record(rig):
    executor, fake, add_plotter = rig
    plotter = add_plotter(scenario='teleop')
    config = fake.create_publisher(String, 'p3dx_sim/config', LATCHED_QOS)
    assert spin_until(executor, lambda: config.get_subscription_count() > 0)
    config.publish(String(data=json.dumps({'publish_rate_hz': 50.0})))
    assert spin_until(executor, lambda: plotter.recording_snapshot().simulator)
    # 50 Hz, with the samples of 1.0 < t < 1.5 s and of 2.0 < t < 2.1 s lost.
    times = [t for t in np.round(np.arange(0.0, 3.0, 0.02), 6)
             if not (1.0 < t < 1.5 or 2.0 < t < 2.1)]
    publish_run(executor, fake, times, [])
    assert spin_until(executor, lambda: received(plotter, len(times), 0))
    plotter.shutdown()
    metrics = plotter.saved_runs[0].metrics
    assert metrics['gaps'] == [
        {'from_s': 1.0, 'to_s': 1.5, 'missing_samples': 24},
        {'from_s': 2.0, 'to_s': 2.1, 'missing_samples': 4}]
    assert metrics['missing_samples'] == 28


def test_ideal_odom_from_before_the_simulator_is_known_is_kept_for_the_run(rig):
    """A scenario node that knew the simulator first sends ideal_odom at t = 0 only once."""
    executor, fake, add_plotter = rig
    plotter = add_plotter(overrides=[Parameter('sim_id', value='mine')])
    assert not plotter.sim_identity.accepts_samples
    plotter._on_ideal_odom(make_odometry(stamp(0.0), exact_pose(0.0)))  # its config not in
    config = fake.create_publisher(String, 'p3dx_sim/config', LATCHED_QOS)
    config.publish(String(data=json.dumps({'sim_id': 'mine', 'publish_rate_hz': 25.0})))
    assert spin_until(executor, lambda: plotter.sim_identity.accepts_samples)
    publish_run(executor, fake, [0.0, 0.04], [0.04])
    assert spin_until(executor, lambda: received(plotter, 2, 2))
    assert list(plotter.recording_snapshot().exact.times_s) == [0.0, 0.04]


@pytest.mark.parametrize('name, value', [('show', 1), ('scenario', 1), ('results_dir', 5)])
def test_a_parameter_of_the_wrong_type_is_an_input_error(ros_context, name, value):
    with pytest.raises(InputError, match=f'parameter {name}: wrong type'):
        PathPlotterNode(context=ros_context, parameter_overrides=[Parameter(name, value=value)])


def test_show_without_a_usable_display_records_headless(ros_context, tmp_path, monkeypatch):
    monkeypatch.setattr(path_plotter, 'display_available', lambda: True)
    monkeypatch.setattr(path_plotter, 'qt_window_problem', lambda: 'Qt cannot open a window')
    plotter = PathPlotterNode(context=ros_context, parameter_overrides=[
        Parameter('show', value=True), Parameter('results_dir', value=str(tmp_path))])
    assert plotter.show is False
    plotter.destroy_node()


def bag_writer_children():
    """Return the pids of this process's bag writer children (ones still running)."""
    main = os.getpid()
    pids = Path(f'/proc/{main}/task/{main}/children').read_text().split()
    running = []
    for pid in pids:
        with contextlib.suppress(OSError):
            if b'bag_writer_process' in Path(f'/proc/{pid}/cmdline').read_bytes() \
                    and Path(f'/proc/{pid}/stat').read_text().split()[2] != 'Z':
                running.append(int(pid))
    return set(running)


def test_a_node_destroyed_without_shutdown_ends_its_bag_writer_process(ros_context, tmp_path):
    """An embedding process that destroys the node keeps no bag writer child running."""
    before = bag_writer_children()
    plotter = PathPlotterNode(context=ros_context, parameter_overrides=[
        Parameter('results_dir', value=str(tmp_path))])
    started = bag_writer_children() - before
    assert len(started) == 1, started
    plotter.destroy_node()
    assert not started & bag_writer_children()


def test_unknown_scenario_is_an_input_error(ros_context, tmp_path):
    with pytest.raises(InputError, match='scenario'):
        make_plotter(ros_context, tmp_path, scenario='race')


def test_main_exits_with_usage_code_on_a_bad_parameter(tmp_path):
    code = main(['path_plotter', '--ros-args', '-p', 'scenario:=race',
                 '-p', f'results_dir:={tmp_path}', '-p', 'show:=false'])
    assert code == 2


def test_live_mode_runs_the_window_in_this_thread_until_asked_to_stop(ros_context, tmp_path):
    plotter = PathPlotterNode(context=ros_context, parameter_overrides=[
        sim_time_override(),
        Parameter('scenario', Parameter.Type.STRING, 'teleop'),
        Parameter('results_dir', Parameter.Type.STRING, str(tmp_path)),
        Parameter('show', Parameter.Type.BOOL, True),
    ])
    executor = make_executor(ros_context, plotter)
    # A signal would set the latch that run_node passes as should_stop: here it is set once
    # both loops have asked it a few times, the window in this (the main) thread and the
    # executor's spinning in another.
    asked_from = []

    def should_stop():
        asked_from.append(threading.current_thread() is threading.main_thread())
        return asked_from.count(True) >= 3 and asked_from.count(False) >= 3

    plotter.run_in_main_thread(executor, should_stop)
    assert not any(thread.name == 'rclpy_spin' for thread in threading.enumerate())
    plotter.shutdown()
    assert plotter.saved_runs == []  # no data, nothing written
    plotter.destroy_node()


def test_a_third_signal_while_the_data_are_written_aborts_the_figures_never_the_data(
        tmp_path, monkeypatch):
    """
    run_node's SignalLatch with the real signals, raised in this process at known instants.

    The first Ctrl-C once the run has samples; the second and third while its CSV and JSON
    are being written: those are finished, the figures are not drawn, the exit code is 130.
    """
    write_data = run_keeper.write_run_data

    def write_data_then_two_more_ctrl_c(folder, recording, metrics):
        paths = write_data(folder, recording, metrics)
        signal.raise_signal(signal.SIGINT)  # noted: "still finishing"
        signal.raise_signal(signal.SIGINT)  # the third: abort once the data are written
        return paths

    monkeypatch.setattr(run_keeper, 'write_run_data', write_data_then_two_more_ctrl_c)

    def plotter_with_a_run(_args):
        plotter = PathPlotterNode(parameter_overrides=[
            Parameter('scenario', value='teleop'), Parameter('results_dir', value=str(tmp_path)),
            Parameter('show', value=False), Parameter('lockstep', value=False)])
        for k in range(20):
            odometry = make_odometry(stamp(0.02 * k), sim_pose(0.02 * k))
            plotter._on_odom(odometry, serialize_message(odometry))
        signal.raise_signal(signal.SIGINT)  # the first Ctrl-C: the run ends and is saved
        return plotter

    assert run_node(plotter_with_a_run, 'path_plotter', ['path_plotter']) == 130
    run = latest_run(tmp_path, 'teleop')
    assert sorted(path.name for path in run.iterdir()) == [
        'bag', 'teleop_metrics.json', 'teleop_trajectory.csv']  # no figure
    assert json.loads((run / 'teleop_metrics.json').read_text())['interrupted'] == 'SIGINT'
    assert len((run / 'teleop_trajectory.csv').read_text().splitlines()) == 21
