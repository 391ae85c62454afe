"""The teleop_keyboard node with an injected key source, on simulation time from a test /clock."""

import json
import os
import pty
import select
import subprocess
import sys
import termios
import time

from geometry_msgs.msg import Twist
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.nodes.teleop_keyboard import NO_TTY_MESSAGE, TeleopKeyboardNode
from p3dx_kinematics.ros.process import with_sim_time_default
from p3dx_kinematics.ros.qos import LATCHED_QOS
from p3dx_kinematics.teleop.commands import Motion
from p3dx_kinematics.teleop.keys import KEY_CTRL_C, KEY_LEFT, KEY_UP, QueueKeySource
from p3dx_kinematics.teleop.terminal import TerminalKeySource
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_harness import end_process, make_executor, sim_time_override, spin_until
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String


class Driver(Node):
    """Publishes /clock, records cmd_vel and scenario_info, sets parameters like the CLI."""

    def __init__(self, **kwargs):
        super().__init__('teleop_test_driver', **kwargs)
        self.twists = []
        self.infos = []
        self._clock = self.create_publisher(Clock, '/clock', 10)
        self.create_subscription(Twist, 'cmd_vel', self.twists.append, 10)
        self.create_subscription(String, 'scenario_info',
                                 lambda msg: self.infos.append(json.loads(msg.data)), LATCHED_QOS)
        self.sim_state = self.create_publisher(String, 'p3dx_sim/state', LATCHED_QOS)
        self.set_parameters_client = self.create_client(
            SetParameters, 'teleop_keyboard/set_parameters')

    def publish_clock(self, t_s):
        msg = Clock()
        msg.clock.sec = int(t_s)
        msg.clock.nanosec = int(round((t_s - int(t_s)) * 1e9))
        self._clock.publish(msg)


@pytest.fixture
def rig(ros_context):
    """Yield a function building (teleop node, keys, driver, executor, advance_clock)."""
    made = []

    def build(**parameters):
        overrides = [sim_time_override()] + [
            Parameter(name, value=value) for name, value in parameters.items()]
        keys = QueueKeySource()
        teleop = TeleopKeyboardNode(key_source=keys, context=ros_context,
                                    parameter_overrides=overrides)
        driver = Driver(context=ros_context)
        executor = make_executor(ros_context, teleop, driver)
        made.append((executor, teleop, driver))

        def advance_clock(t_s):
            target_ns = int(round(t_s * 1e9))

            def reached():
                driver.publish_clock(t_s)
                return teleop.get_clock().now().nanoseconds == target_ns
            assert spin_until(executor, reached, 5.0), f'clock did not reach {t_s}'

        advance_clock(1.0)
        assert spin_until(executor, lambda: driver.infos, 5.0)
        return teleop, keys, driver, executor, advance_clock

    yield build
    for executor, teleop, driver in made:
        executor.shutdown()
        teleop.destroy_node()
        driver.destroy_node()


def press(executor, driver, keys, *names):
    """Type ``names`` and spin until the resulting twist has arrived; return it."""
    count = len(driver.twists)
    keys.push(*names)
    assert spin_until(executor, lambda: len(driver.twists) > count, 5.0)
    twist = driver.twists[-1]
    return twist.linear.x, twist.angular.z


def test_keys_publish_the_twists_of_the_speed_rule(rig):
    teleop, keys, driver, executor, _ = rig(speed=0.5, turn_radius=0.5)
    assert press(executor, driver, keys, KEY_UP) == (0.5, 0.0)
    assert press(executor, driver, keys, 's') == (-0.5, 0.0)
    assert press(executor, driver, keys, KEY_LEFT) == (0.0, 1.0)
    assert press(executor, driver, keys, 'd') == (0.0, -1.0)
    assert press(executor, driver, keys, 'q') == pytest.approx((0.5, 1.0))
    assert press(executor, driver, keys, ' ') == (0.0, 0.0)
    assert teleop.motion is Motion.STOP


def test_motion_lasts_while_keys_repeat_and_stops_repeat_timeout_later_on_sim_time(rig):
    teleop, keys, driver, executor, advance_clock = rig(key_timeout=0.6, repeat_timeout=0.3,
                                                        publish_rate=10.0)
    press(executor, driver, keys, 'w')
    for t in (1.2, 1.4, 1.6, 1.8, 2.0):  # key repeats every 0.2 s of sim time
        advance_clock(t)
        keys.push('w')
        assert spin_until(executor, lambda: len(keys) == 0, 2.0)  # read at this sim time
        assert teleop.motion is Motion.FORWARD
    advance_clock(2.25)
    assert teleop.motion is Motion.FORWARD  # 0.25 s after the last (repeated) key
    moving_messages = len(driver.twists)
    assert moving_messages >= 6  # the key press + rate-timer messages at 10 Hz of sim time
    assert all(twist.linear.x == 0.5 for twist in driver.twists)
    advance_clock(2.35)
    assert spin_until(executor, lambda: teleop.motion is Motion.STOP, 2.0)
    assert spin_until(executor, lambda: driver.twists[-1].linear.x == 0.0, 2.0)
    assert driver.twists[-1].angular.z == 0.0
    stopped_messages = len(driver.twists)
    advance_clock(3.5)
    spin_until(executor, lambda: False, 0.05)
    assert len(driver.twists) == stopped_messages  # one zero twist, then silence


def test_a_single_press_drives_for_key_timeout(rig):
    teleop, keys, driver, executor, advance_clock = rig(key_timeout=0.6, repeat_timeout=0.2)
    press(executor, driver, keys, 'w')  # at 1.0 s
    advance_clock(1.55)
    assert teleop.motion is Motion.FORWARD
    advance_clock(1.65)
    assert spin_until(executor, lambda: teleop.motion is Motion.STOP, 2.0)


def publish_sim_state(executor, teleop, driver, state):
    """Publish ``state`` on p3dx_sim/state (latched, as the simulator does) until it arrives."""
    driver.sim_state.publish(String(data=state))
    assert spin_until(executor, lambda: teleop.sim_state == state, 5.0)


def test_pausing_stops_the_motion_and_motion_keys_wait_for_running(rig):
    teleop, keys, driver, executor, _ = rig(speed=0.5)
    assert teleop.sim_state is None  # no simulator state yet: keys drive
    assert press(executor, driver, keys, 'w') == (0.5, 0.0)
    count = len(driver.twists)
    publish_sim_state(executor, teleop, driver, 'paused')
    assert spin_until(executor, lambda: len(driver.twists) > count, 2.0)
    assert (driver.twists[-1].linear.x, driver.twists[-1].angular.z) == (0.0, 0.0)
    assert teleop.motion is Motion.STOP
    count = len(driver.twists)
    keys.push('w', 'a')
    assert spin_until(executor, lambda: len(keys) == 0, 2.0)
    spin_until(executor, lambda: False, 0.05)
    assert len(driver.twists) == count and teleop.motion is Motion.STOP
    assert teleop.status_text().startswith('PAUSED  |')
    assert 'keys ignored' in teleop.status_text()
    publish_sim_state(executor, teleop, driver, 'running')
    assert press(executor, driver, keys, 'a') == (0.0, 1.0)


def test_turning_and_linear_speed_keys_change_one_speed_each(rig):
    teleop, keys, driver, executor, _ = rig(speed=0.5, turn_radius=0.5)
    keys.push('t')  # turning rate 1.0 -> 1.1 rad/s, speed kept
    assert spin_until(executor, lambda: teleop.get_parameter('turn_radius').value != 0.5, 2.0)
    assert teleop.get_parameter('turn_radius').value == pytest.approx(0.5 / 1.1)
    assert press(executor, driver, keys, 'a') == pytest.approx((0.0, 1.1))
    assert press(executor, driver, keys, ' ') == (0.0, 0.0)
    keys.push('r')  # linear 0.5 -> 0.55 m/s, turning rate kept
    assert spin_until(executor, lambda: teleop.speed_m_s == pytest.approx(0.55), 2.0)
    assert press(executor, driver, keys, 'w') == pytest.approx((0.55, 0.0))
    assert press(executor, driver, keys, 'j') == pytest.approx((0.0, 1.1))
    keys.push('+')  # both: 0.605 m/s and 1.21 rad/s
    assert spin_until(executor, lambda: teleop.speed_m_s == pytest.approx(0.605), 2.0)
    assert teleop.turn_rate_rad_s == pytest.approx(1.21)
    keys.push('g', 'f')
    assert spin_until(executor, lambda: teleop.speed_m_s == pytest.approx(0.55), 2.0)
    assert teleop.turn_rate_rad_s == pytest.approx(1.1)


def test_paused_sim_clock_neither_expires_nor_repeats_and_a_reset_stops(rig):
    teleop, keys, driver, executor, advance_clock = rig(key_timeout=0.2)
    press(executor, driver, keys, 'w')
    count = len(driver.twists)
    spin_until(executor, lambda: False, 0.3)  # longer than key_timeout, but in wall time
    assert teleop.motion is Motion.FORWARD
    assert len(driver.twists) == count  # no rate messages while sim time stands still
    advance_clock(0.0)  # the simulation was reset: sim time jumps back
    advance_clock(0.05)
    assert spin_until(executor, lambda: teleop.motion is Motion.STOP, 2.0)


def test_key_timeout_zero_latches(rig):
    teleop, keys, driver, executor, advance_clock = rig(key_timeout=0.0)
    press(executor, driver, keys, 'a')
    advance_clock(5.0)
    spin_until(executor, lambda: False, 0.03)
    assert teleop.motion is Motion.TURN_LEFT


def test_launch_speed_and_plus_minus_keys_scale_the_twist(rig):
    teleop, keys, driver, executor, _ = rig(speed=0.8)
    assert press(executor, driver, keys, 'w') == (0.8, 0.0)
    assert press(executor, driver, keys, '+') == pytest.approx((0.88, 0.0))
    assert teleop.get_parameter('speed').value == pytest.approx(0.88)
    assert press(executor, driver, keys, '-') == pytest.approx((0.8, 0.0))


def set_speed(executor, driver, value):
    """Set teleop's speed through its parameter service (like `ros2 param set`)."""
    assert driver.set_parameters_client.wait_for_service(timeout_sec=5.0)
    parameter = Parameter('speed', value=value).to_parameter_msg()
    request = SetParameters.Request(parameters=[parameter])
    future = driver.set_parameters_client.call_async(request)
    assert spin_until(executor, future.done, 5.0)
    return future.result().results[0]


def test_runtime_speed_change_takes_effect_at_once(rig):
    teleop, keys, driver, executor, _ = rig(speed=0.5)
    press(executor, driver, keys, 'w')
    count = len(driver.twists)
    assert set_speed(executor, driver, 0.3).successful
    assert spin_until(executor, lambda: len(driver.twists) > count, 2.0)
    assert driver.twists[-1].linear.x == pytest.approx(0.3)
    assert spin_until(executor, lambda: driver.infos[-1]['metrics']['speed_m_s'] == 0.3, 2.0)
    assert driver.infos[-1]['scenario'] == 'teleop'
    assert driver.infos[-1]['title'] == 'speed 0.30-0.50 m/s'
    assert 'set 0.30 m/s' in teleop.status_text()


def test_invalid_runtime_speed_is_refused_with_a_reason(rig):
    teleop, keys, driver, executor, _ = rig(speed=0.5)
    zero = set_speed(executor, driver, 0.0)
    assert not zero.successful and 'speed must be 0 < speed <= 1.20 m/s' in zero.reason
    too_fast = set_speed(executor, driver, 2.0)
    assert not too_fast.successful and 'out of range' in too_fast.reason
    assert teleop.get_parameter('speed').value == 0.5
    assert teleop.speed_m_s == 0.5


@pytest.mark.parametrize('speed', [0.0, 5.0, -1.0])
def test_invalid_launch_speed_is_an_input_error(ros_context, speed):
    with pytest.raises(InputError, match='speed'):
        TeleopKeyboardNode(context=ros_context,
                           parameter_overrides=[Parameter('speed', value=speed)])


def test_scenario_info_names_the_scenario_and_speed(rig):
    teleop, _, driver, _, _ = rig(speed=0.5)
    info = driver.infos[-1]
    assert (info['scenario'], info['title']) == ('teleop', 'speed 0.50 m/s')
    assert info['metrics'] == {
        'speed_m_s': 0.5, 'initial_speed_m_s': 0.5, 'min_speed_m_s': 0.5,
        'max_speed_m_s': 0.5, 'turn_radius_m': 0.5, 'key_timeout_s': 0.6,
        'repeat_timeout_s': 0.2}
    assert info['record'] == teleop.final_record.record_id
    # Only the driver's quit ends a run: no final word yet, and no events yet.
    assert 'final' not in info and 'end_s' not in info and info['events'] == []


def sent_events(driver):
    """Return every event the driver has received (each travels in one message only)."""
    return [event for info in driver.infos for event in info['events']]


def test_keys_releases_and_speed_settings_are_the_runs_events_in_sim_time(rig):
    teleop, keys, driver, executor, advance_clock = rig(speed=0.5, key_timeout=0.6,
                                                        repeat_timeout=0.2)
    press(executor, driver, keys, 'w')  # at 1.0 s
    keys.push('w', '+')  # a repeat (the motion goes on: no event), then a faster setting
    assert spin_until(executor, lambda: teleop.speed_m_s == 0.55, 5.0)
    advance_clock(1.5)  # past the repeat timeout: released
    assert spin_until(executor, lambda: teleop.motion is Motion.STOP, 5.0)
    assert spin_until(executor, lambda: len(sent_events(driver)) == 3, 5.0)
    assert sent_events(driver) == [
        {'t_s': 1.0, 'label': 'key w: forward'},
        {'t_s': 1.0, 'label': 'speed 0.55 m/s, turning 1.10 rad/s'},
        {'t_s': 1.5, 'label': 'key released: stopped'}]
    assert driver.infos[-1]['metrics']['max_speed_m_s'] == 0.55


def test_the_driver_quitting_is_the_final_scenario_info_ended_by_the_user(rig):
    teleop, keys, driver, executor, _ = rig(speed=0.5)
    press(executor, driver, keys, KEY_CTRL_C)
    assert spin_until(executor, lambda: driver.infos[-1].get('final'), 5.0)
    final = driver.infos[-1]
    assert final['final'] is True and final['record'] == teleop.final_record.record_id
    assert final['metrics']['ended_by_user'] == 'the driver quit teleop_keyboard'
    assert 'final' not in driver.infos[0]  # a stop by the speed window saves at once


def test_ctrl_c_stops_the_robot_and_finishes(rig):
    teleop, keys, driver, executor, _ = rig()
    press(executor, driver, keys, 'w')
    assert press(executor, driver, keys, KEY_CTRL_C) == (0.0, 0.0)
    assert teleop.finished.done()
    assert teleop.exit_code == 0
    # the run was ended by its driver: so says the last scenario_info
    assert spin_until(executor, lambda: 'ended_by_user' in driver.infos[-1]['metrics'], 5.0)
    assert driver.infos[-1]['metrics']['ended_by_user'] == 'the driver quit teleop_keyboard'


def test_without_a_terminal_it_says_how_to_run_it_and_exits_2():
    script = os.path.join(os.path.dirname(sys.executable), 'teleop_keyboard')
    result = subprocess.run([script], stdin=subprocess.DEVNULL, capture_output=True,
                            text=True, timeout=30)
    assert result.returncode == 2
    assert result.stderr.strip() == NO_TTY_MESSAGE
    assert 'Traceback' not in result.stderr


def read_until(fd, text, timeout_s=20.0):
    """Read a pty master until ``text`` has appeared; return everything read."""
    seen = b''
    deadline = time.monotonic() + timeout_s
    while text.encode() not in seen and time.monotonic() < deadline:
        if select.select([fd], [], [], 0.1)[0]:
            seen += os.read(fd, 4096)
    return seen.decode(errors='replace')


def test_terminal_key_source_reads_raw_keys_and_restores_the_terminal():
    master, slave = pty.openpty()
    try:
        saved = termios.tcgetattr(slave)
        with open(slave, 'rb', buffering=0, closefd=False) as stream:
            with TerminalKeySource(stream) as source:
                raw = termios.tcgetattr(slave)
                assert not raw[3] & (termios.ICANON | termios.ECHO | termios.ISIG)
                os.write(master, b'w\x1b[D\x03')
                deadline = time.monotonic() + 2.0
                keys = []
                while len(keys) < 3 and time.monotonic() < deadline:
                    keys += source.poll()
                assert keys == ['w', KEY_LEFT, KEY_CTRL_C]
            assert termios.tcgetattr(slave) == saved
    finally:
        os.close(master)
        os.close(slave)


def test_teleop_in_a_terminal_shows_the_status_and_ctrl_c_quits_cleanly():
    """End to end through a pseudo-terminal: status line, a key, Ctrl-C, terminal restored."""
    script = os.path.join(os.path.dirname(sys.executable), 'teleop_keyboard')
    master, slave = pty.openpty()
    saved = termios.tcgetattr(slave)
    process = subprocess.Popen([script, '--ros-args', '-p', 'speed:=0.8'], stdin=slave,
                               stdout=slave, stderr=subprocess.PIPE)
    try:
        assert 'set 0.80 m/s' in read_until(master, 'h keys')
        os.write(master, b'w')
        assert 'forward' in read_until(master, 'v +0.80')
        os.write(master, b'\x03')
        assert process.wait(timeout=20) == 0
        assert termios.tcgetattr(slave) == saved
        assert b'Traceback' not in process.stderr.read()
    finally:
        end_process(process)
        os.close(master)
        os.close(slave)


def test_sim_time_is_the_default_unless_the_command_line_chooses():
    assert with_sim_time_default(['teleop_keyboard']) == [
        'teleop_keyboard', '--ros-args', '-p', 'use_sim_time:=true']
    chosen = ['teleop_keyboard', '--ros-args', '-p', 'use_sim_time:=false']
    assert with_sim_time_default(chosen) == chosen


def test_a_whole_number_speed_is_taken_at_runtime_and_a_negative_one_fails_on_its_range(
        ros_context):
    teleop = TeleopKeyboardNode(context=ros_context, parameter_overrides=[sim_time_override()])
    result = teleop.set_parameters([Parameter('speed', Parameter.Type.INTEGER, 1)])[0]
    assert result.successful, result.reason
    assert teleop.speed_m_s == 1.0
    assert teleop.get_parameter('speed').type_ == Parameter.Type.DOUBLE
    refused = teleop.set_parameters([Parameter('speed', Parameter.Type.INTEGER, -1)])[0]
    assert not refused.successful
    assert 'INTEGER' not in refused.reason and 'speed' in refused.reason
    teleop.destroy_node()
