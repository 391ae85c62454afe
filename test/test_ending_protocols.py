"""
The small protocols behind the endings, in one process.

Acknowledged final records, the simulator's identity, the domain lock, the launch's
terminal check.

The nodes talk over a real ROS context (the test's private domain); nothing is mocked but
the environment a launch file would see.
"""

import json
import os
from pathlib import Path
import stat
import subprocess
import tempfile
import time

from p3dx_kinematics.ros.final_record import ACK_TOPIC, FinalRecord, FinalRecordReceipt
from p3dx_kinematics.ros.launch_parent import LAUNCH_PID_VARIABLE
from p3dx_kinematics.ros.lockstep import LockstepClient, MEMBERSHIP_TOPIC
from p3dx_kinematics.ros.qos import LATCHED_QOS
from p3dx_kinematics.ros.scenario_info import ScenarioInfo
from p3dx_kinematics.ros.sim_identity import CONFIG_TOPIC, SimulatorIdentity
from p3dx_kinematics.ros.teleop_terminal import teleop_terminal_problem
from p3dx_sim.ros.clock_guard import holder_description
from p3dx_sim.ros.domain_lock import DomainLock, record_is_current
from p3dx_sim.ros.simulator_node import SimulatorNode
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_harness import make_executor, spin_until
from std_msgs.msg import String


def test_a_final_record_needs_no_acknowledgement_when_no_recorder_is_there(ros_context):
    scenario = Node('scenario', context=ros_context)
    record = FinalRecord(scenario, discovery_wait_s=0.0)  # it has looked long enough
    assert record.acknowledgement().done()


def test_a_young_node_waits_for_a_recorder_that_discovery_shows_it_late(ros_context):
    # Separate terminals on a loaded machine: a signal within the node's first seconds,
    # before discovery has shown it path_plotter, must not end it without the receipt.
    scenario = Node('scenario', context=ros_context)
    record = FinalRecord(scenario)
    executor = make_executor(ros_context, scenario)
    acknowledged = record.acknowledgement(after_signal=True)
    assert not acknowledged.done()
    recorder = Node('recorder', context=ros_context)
    receipt = FinalRecordReceipt(recorder)
    executor.add_node(recorder)
    receipt.note_info(ScenarioInfo(final=True, record=record.record_id))
    assert spin_until(executor, acknowledged.done) and acknowledged.result() is True


def test_the_wait_ends_without_a_warning_when_the_recorder_leaves(ros_context, capfd):
    scenario = Node('scenario', context=ros_context)
    recorder = Node('recorder', context=ros_context)
    FinalRecordReceipt(recorder)
    record = FinalRecord(scenario)
    executor = make_executor(ros_context, scenario, recorder)
    assert spin_until(executor, lambda: scenario.count_publishers(ACK_TOPIC) == 1)
    acknowledged = record.acknowledgement()  # it sees the recorder
    executor.remove_node(recorder)
    recorder.destroy_node()  # path_plotter ended (its own Ctrl-C) before it had the record
    assert spin_until(executor, acknowledged.done) and acknowledged.result() is False
    assert 'no recorder acknowledged' not in capfd.readouterr().err  # not ACK_WAIT_S's end


def test_under_launch_a_signal_needs_no_acknowledgement(ros_context, monkeypatch):
    # launch signals path_plotter too: it records the interruption itself.
    monkeypatch.setenv(LAUNCH_PID_VARIABLE, str(os.getpid()))
    scenario = Node('scenario', context=ros_context)
    record = FinalRecord(scenario)
    assert record.acknowledgement(after_signal=True).done()


def test_a_final_record_is_acknowledged_once_every_sample_it_covers_is_in(ros_context):
    scenario = Node('scenario', context=ros_context)
    recorder = Node('recorder', context=ros_context)
    record = FinalRecord(scenario)
    receipt = FinalRecordReceipt(recorder)
    executor = make_executor(ros_context, scenario, recorder)
    assert spin_until(executor, lambda: scenario.count_publishers(ACK_TOPIC) == 1)
    acknowledged = record.acknowledgement()
    info = ScenarioInfo(final=True, record=record.record_id, end_s=7.24)
    receipt.note_sample('odom', 7.24)
    receipt.note_info(info)  # the last ideal_odom sample is still on its way
    assert not spin_until(executor, acknowledged.done, timeout_s=0.3)
    receipt.note_sample('ideal_odom', 7.22)
    receipt.note_sample('ideal_odom', 7.24)
    assert spin_until(executor, acknowledged.done) and acknowledged.result() is True


def test_a_final_record_without_samples_is_acknowledged_as_it_comes(ros_context):
    scenario = Node('teleop', context=ros_context)
    recorder = Node('recorder', context=ros_context)
    record = FinalRecord(scenario)
    receipt = FinalRecordReceipt(recorder)
    executor = make_executor(ros_context, scenario, recorder)
    assert spin_until(executor, lambda: scenario.count_publishers(ACK_TOPIC) == 1)
    acknowledged = record.acknowledgement()
    receipt.note_info(ScenarioInfo(final=False, record=record.record_id))  # not the last
    receipt.note_info(ScenarioInfo(final=True, record='another node#1'))
    assert not spin_until(executor, acknowledged.done, timeout_s=0.3)
    receipt.note_info(ScenarioInfo(final=True, record=record.record_id))
    assert spin_until(executor, acknowledged.done)


def publish_config(node, sim_id):
    publisher = node.create_publisher(String, CONFIG_TOPIC, LATCHED_QOS)
    publisher.publish(String(data=json.dumps({'sim_id': sim_id, 'motor_model': 'vrep'})))
    return publisher


def test_a_client_given_a_sim_id_takes_samples_from_that_simulator_only(ros_context):
    client = Node('client', context=ros_context, parameter_overrides=[
        Parameter('sim_id', value='mine')])
    identity = SimulatorIdentity(client)
    other = Node('other_simulator', context=ros_context)
    executor = make_executor(ros_context, client, other)
    publish_config(other, 'theirs')
    assert spin_until(executor, lambda: 'theirs' in identity._ignored)
    assert not identity.accepts_samples and identity.sim_id is None
    own = Node('own_simulator', context=ros_context, namespace='/')
    executor.add_node(own)
    known = []
    identity.when_known(known.append)
    other.destroy_node()  # one config on the topic at a time, as one latched publisher keeps
    publish_config(own, 'mine')
    assert spin_until(executor, lambda: identity.accepts_samples)
    assert known == ['mine'] and identity.sim_id == 'mine'


def test_a_client_started_by_hand_takes_whichever_simulator_is_there(ros_context):
    client = Node('client', context=ros_context)
    identity = SimulatorIdentity(client)
    assert identity.expected == '' and identity.accepts_samples


def test_a_simulator_waits_only_for_clients_that_name_it(ros_context):
    sim = SimulatorNode(context=ros_context, parameter_overrides=[
        Parameter('sim_id', value='abc123'), Parameter('wait_for_clients', value=1),
        Parameter('real_time_factor', value=0.0)])
    stranger = Node('stranger', context=ros_context)
    membership = stranger.create_publisher(String, MEMBERSHIP_TOPIC, LATCHED_QOS)
    executor = make_executor(ros_context, sim, stranger)
    membership.publish(String(data='join /stranger ffff00'))  # a client of another one
    assert spin_until(executor, lambda: '/stranger' in sim._lockstep._foreign)
    assert sim.state == 'paused' and len(sim._lockstep.roster) == 0
    client = Node('client', context=ros_context, parameter_overrides=[
        Parameter('sim_id', value='abc123')])
    LockstepClient(client, identity=SimulatorIdentity(client))  # joins once it has the config
    executor.add_node(client)
    assert spin_until(executor, lambda: sim.state == 'running')
    assert sim._lockstep.roster.members == ['/client']
    assert json.loads(json.dumps(sim.config()))['sim_id'] == 'abc123'


def test_the_domain_lock_is_held_by_one_simulator_and_names_it(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, 'tempdir', str(tmp_path))
    first, second = DomainLock(250), DomainLock(250)
    record = {'node': '/robot1/p3dx_sim', 'pid': os.getpid(), 'started_unix_s': time.time()}
    assert first.acquire(record) is None
    try:
        assert second.acquire({'node': '/robot2/p3dx_sim'}) == record
    finally:
        first.release()
    assert second.acquire({'node': '/robot2/p3dx_sim'}) is None  # released: the next one
    second.release()
    assert stat.S_IMODE(os.stat(first.path).st_mode) == 0o666  # any user's simulator writes it


def test_a_record_left_by_an_earlier_holder_names_nobody(tmp_path):
    gone = subprocess.Popen(['true'])
    gone.wait()
    assert not record_is_current({'node': '/old/p3dx_sim', 'pid': gone.pid})
    # a pid that a process started later reuses
    assert not record_is_current({'pid': os.getpid(), 'started_unix_s': 1e9})
    assert record_is_current({'pid': os.getpid(), 'started_unix_s': time.time()})
    assert record_is_current({})  # a holder that did not name itself yet


def test_a_holder_that_cannot_write_the_file_is_not_named_after_the_last_one(
        tmp_path, monkeypatch):
    """Another user's 0644 file: locked read-only, and what it says is an earlier holder's."""
    monkeypatch.setattr(tempfile, 'tempdir', str(tmp_path))
    first, second = DomainLock(252), DomainLock(252)
    Path(first.path).write_text(json.dumps({'node': '/old/p3dx_sim', 'pid': 2 ** 22 + 1}))
    real_open = os.open
    monkeypatch.setattr(os, 'open', lambda path, flags, *mode: _refused(path) if (
        path == first.path and flags != os.O_RDONLY) else real_open(path, flags, *mode))
    assert first.acquire({'node': '/robot1/p3dx_sim', 'pid': os.getpid()}) is None
    try:
        assert second.acquire({'node': '/robot2/p3dx_sim'}) == {}
    finally:
        first.release()
    assert 'did not name itself' in holder_description({})


def _refused(path):
    raise PermissionError(13, 'Permission denied', path)


def test_no_lock_is_taken_where_processes_do_not_discover_each_other(monkeypatch):
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'OFF')
    first, second = DomainLock(251), DomainLock(251)
    assert first.acquire({}) is None and second.acquire({}) is None


@pytest.mark.parametrize('prefix, environ, problem', [
    ('xterm -e', {'PATH': '/nonexistent'}, 'xterm is not installed (on Ubuntu: sudo apt'),
    ('sh -c', {'PATH': '/bin:/usr/bin'}, None),  # a terminal that needs no window
    ('', {}, None),
])
def test_the_teleop_terminal_check_names_what_is_missing(prefix, environ, problem):
    found = teleop_terminal_problem(prefix, environ)
    if problem is None:
        assert found is None
    else:
        assert problem in found and 'teleop:=false' in found


def test_a_terminal_that_opens_a_window_needs_a_display(tmp_path):
    xterm = tmp_path / 'xterm'
    xterm.write_text('#!/bin/sh\n')
    xterm.chmod(0o755)
    assert 'there is no display' in teleop_terminal_problem('xterm -e', {'PATH': str(tmp_path)})
    assert teleop_terminal_problem('xterm -e', {'PATH': str(tmp_path), 'DISPLAY': ':0'}) is None


def test_the_latch_counts_every_signal_even_three_that_python_handles_at_once():
    """Three Ctrl-C that come while the main thread is in C code are three, not one."""
    import signal
    import threading
    from p3dx_kinematics.ros.signal_latch import SignalLatch
    latch = SignalLatch()
    go = threading.Event()

    def three_ctrl_c():  # taken by another thread, as rclpy's threads take them
        go.wait()
        for _ in range(3):
            # To this thread: each is taken before the next one is sent (two pending at
            # once would merge into one, as a user's Ctrl-C, which come apart, never do).
            signal.pthread_kill(threading.get_ident(), signal.SIGINT)
    sender = threading.Thread(target=three_ctrl_c)
    sender.start()
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        go.set()
        sender.join()  # the main thread waits in C, as in rclpy's spin_once
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    try:
        # Python ran its handler once, for the three: the latch still counts three.
        assert latch.count == 3 and latch.abort_requested
        assert latch.received == signal.SIGINT and latch.exit_code == 130
    finally:
        latch.uninstall()


def test_calls_held_until_the_simulator_is_known_are_made_then_in_their_order(ros_context):
    client = Node('client', context=ros_context, parameter_overrides=[
        Parameter('sim_id', value='mine')])
    identity = SimulatorIdentity(client)
    calls = []
    file_sample = identity.held(lambda *args: calls.append(args))
    file_sample(0.0, 'first')
    file_sample(0.1, 'second')
    assert calls == []
    own = Node('own_simulator', context=ros_context)
    executor = make_executor(ros_context, client, own)
    publish_config(own, 'mine')
    assert spin_until(executor, lambda: identity.accepts_samples)
    assert calls == [(0.0, 'first'), (0.1, 'second')]
    file_sample(0.2, 'third')  # known: at once
    assert calls[-1] == (0.2, 'third') and len(calls) == 3
