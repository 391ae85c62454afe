"""The suite runs in a ROS domain of its own, beside a simulator left running in the user's."""

import os
from pathlib import Path
import subprocess
import sys
import time

import pytest
from ros_domain import bound_udp_ports, busy_domains, choose_domain, domain_of_port

TEST_DIR = Path(__file__).resolve().parent
BIN = Path(sys.executable).parent
# /proc/net/udp as the kernel writes it: a Fast DDS participant of domain 42 (its unicast
# ports 7400 + 250 * 42 + 10 and + 11, 0x45F6 and 0x45F7) and a DNS resolver on port 53.
UDP_TABLE = """\
  sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode
  112: 0100007F:45F6 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 1 2
  113: 0100007F:45F7 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 1 2
  114: 3500007F:0035 00000000:0000 07 00000000:00000000 00:00000000 00000000   101        0 1 2
"""


def test_the_ports_of_a_participant_name_its_domain(tmp_path):
    table = tmp_path / 'udp'
    table.write_text(UDP_TABLE)
    ports = bound_udp_ports([table, tmp_path / 'no_udp6'])
    assert ports == {7400 + 250 * 42 + 10, 7400 + 250 * 42 + 11, 53}
    assert busy_domains(ports) == {42}
    assert domain_of_port(7400 + 250 * 42 + 249) == 42 and domain_of_port(7400 + 250 * 43) == 43


def test_a_busy_domain_and_the_inherited_one_are_never_chosen():
    ports = {7400 + 250 * domain + 10 for domain in range(1, 100)}  # all but 100 and 101 busy
    chosen = {choose_domain(ports, avoid=[100]) for _ in range(50)}
    assert chosen == {101}
    assert choose_domain(ports, avoid=[100, 101]) is None


def test_the_suite_domain_is_not_the_inherited_one_and_was_free():
    # conftest chose it before any participant of this run existed.
    assert os.environ['ROS_DOMAIN_ID'].isdigit()
    assert 1 <= int(os.environ['ROS_DOMAIN_ID']) <= 101


@pytest.mark.e2e
def test_a_simulator_left_running_in_the_exported_domain_does_not_join_the_suite(tmp_path):
    # The user's terminal: ROS_DOMAIN_ID exported, a simulator still running there.
    user_domain = choose_domain(bound_udp_ports(), avoid=[int(os.environ['ROS_DOMAIN_ID'])])
    user_env = dict(os.environ, ROS_DOMAIN_ID=str(user_domain))
    log = tmp_path / 'simulator.err'
    with open(log, 'w') as stderr:
        simulator = subprocess.Popen([str(BIN / 'simulator')], env=user_env,
                                     stdout=subprocess.DEVNULL, stderr=stderr)
    try:
        # Its participant is up once it says it runs; its ports are then bound.
        deadline = time.monotonic() + 60.0  # a safety net against a simulator that hangs
        while 'simulator running' not in log.read_text() and simulator.poll() is None \
                and time.monotonic() < deadline:
            time.sleep(0.05)
        assert 'simulator running' in log.read_text(), log.read_text()
        assert user_domain in busy_domains(bound_udp_ports())
        # Tests that a second simulator in their domain would break (its services, /clock).
        done = subprocess.run(
            [sys.executable, '-m', 'pytest', '-p', 'no:cacheprovider',
             str(TEST_DIR / 'test_simulator_node.py'), '-k',
             'services_pause_stop_start_reset or clock_advances_by_the_step_size'],
            env=user_env, cwd=TEST_DIR.parent, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
        assert f'ROS_DOMAIN_ID {user_domain},' not in done.stdout
        assert f"the environment's {user_domain} left alone" in done.stdout
        assert simulator.poll() is None, "the user's simulator must run on, untouched"
    finally:
        simulator.terminate()
        simulator.wait(timeout=60)
