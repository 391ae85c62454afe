"""The speed GUI offscreen: a real teleop node, a fake simulator, the window driven by QTest."""

import os
import signal
import subprocess
import sys
import time

from fakes import FakeSimulator
from geometry_msgs.msg import Twist
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.gui.speed_window import SIM_SERVICES, SpeedWindow
from p3dx_kinematics.nodes.speed_gui import NO_DISPLAY_MESSAGE, SpeedGuiController, \
    SpeedGuiNode
from p3dx_kinematics.nodes.teleop_keyboard import TeleopKeyboardNode
from p3dx_kinematics.ros.spin_thread import SpinThread
from p3dx_kinematics.teleop.commands import Motion, top_speed_m_s
from p3dx_kinematics.teleop.keys import QueueKeySource
from PyQt5.QtCore import Qt
from PyQt5.QtTest import QTest
import pytest
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_harness import end_process, make_executor, sim_time_override, spin_until

TOP_SPEED_M_S = top_speed_m_s()


def wait_until(predicate, timeout_s=5.0):
    """Process Qt events until ``predicate()`` is true; return whether it became true."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        QTest.qWait(10)
    return True


@pytest.fixture
def gui(ros_context, qt_app):
    """Yield a namespace with the window, the GUI node and helpers to add nodes."""

    class Rig:
        pass

    rig = Rig()
    rig.executor = SingleThreadedExecutor(context=ros_context)
    rig.node = SpeedGuiNode(context=ros_context)
    rig.executor.add_node(rig.node)
    rig.window = SpeedWindow(TOP_SPEED_M_S, rig.node.target_name)
    rig.controller = SpeedGuiController(rig.node, rig.window)
    rig.spinner = SpinThread(rig.executor).start()
    rig.others = []

    def add(node):
        rig.others.append(node)
        rig.executor.add_node(node)
        return node

    def add_teleop(speed=0.5):
        return add(TeleopKeyboardNode(context=ros_context, parameter_overrides=[
            sim_time_override(), Parameter('speed', value=speed)]))

    rig.add = add
    rig.add_teleop = add_teleop
    rig.window.show()
    yield rig
    rig.controller.timer.stop()
    rig.spinner.stop()
    for node in rig.others + [rig.node]:
        node.destroy_node()
    rig.window.close()
    rig.window.deleteLater()
    QTest.qWait(1)


def test_speed_controls_wait_for_the_target_node_then_show_its_speed(gui):
    assert not gui.window.speed_controls_enabled
    assert 'Waiting for' in gui.window.target_label.text()
    assert '/teleop_keyboard' in gui.window.target_label.text()
    gui.add_teleop(speed=0.7)
    assert wait_until(lambda: gui.window.speed_controls_enabled)
    assert wait_until(lambda: gui.window.confirmed_speed == 0.7)
    assert gui.window.slider.value() == 70
    assert gui.window.spin_box.value() == pytest.approx(0.7)
    assert gui.window.current_label.text() == '0.70 m/s'


def test_slider_and_spin_box_set_the_speed_of_a_real_teleop_node(gui):
    teleop = gui.add_teleop(speed=0.5)
    assert wait_until(lambda: gui.window.confirmed_speed == 0.5)
    QTest.keyClick(gui.window.slider, Qt.Key_Right)  # one step: +0.05 m/s
    assert wait_until(lambda: teleop.speed_m_s == pytest.approx(0.55))
    assert teleop.get_parameter('speed').value == pytest.approx(0.55)
    assert wait_until(lambda: gui.window.current_label.text() == '0.55 m/s')
    assert gui.window.spin_box.value() == pytest.approx(0.55)
    gui.window.spin_box.setValue(0.9)
    assert wait_until(lambda: teleop.speed_m_s == pytest.approx(0.9))
    assert wait_until(lambda: gui.window.slider.value() == 90)


def test_a_speed_change_made_elsewhere_moves_the_slider(gui):
    teleop = gui.add_teleop(speed=0.5)
    assert wait_until(lambda: gui.window.confirmed_speed == 0.5)
    assert teleop.set_parameters([Parameter('speed', value=0.85)])[0].successful
    assert wait_until(lambda: gui.window.slider.value() == 85)
    assert gui.window.spin_box.value() == pytest.approx(0.85)
    assert gui.window.current_label.text() == '0.85 m/s'
    assert teleop.speed_m_s == 0.85  # the GUI did not echo anything back


def test_a_refused_speed_shows_the_reason_and_resyncs(gui):
    teleop = gui.add_teleop(speed=0.5)
    assert wait_until(lambda: gui.window.confirmed_speed == 0.5)
    gui.node.request_speed(0.0)
    assert wait_until(lambda: 'refused' in gui.window.status_label.text())
    assert 'speed must be 0 < speed' in gui.window.status_label.text()
    assert teleop.speed_m_s == 0.5
    assert gui.window.slider.value() == 50


def test_a_request_lost_with_its_target_does_not_block_later_ones(gui):
    teleop = gui.add_teleop(speed=0.5)
    assert wait_until(lambda: gui.window.speed_controls_enabled)
    # As if a request had been sent and the target died before answering it.
    gui.node._request_in_flight = True
    gui.node._request_sent_s = time.monotonic()
    gui.executor.remove_node(teleop)
    teleop.destroy_node()
    gui.others.remove(teleop)
    assert wait_until(lambda: not gui.window.speed_controls_enabled, 10.0)
    restarted = gui.add_teleop(speed=0.5)
    assert wait_until(lambda: gui.window.speed_controls_enabled, 10.0)
    gui.node.request_speed(0.9)
    assert wait_until(lambda: restarted.speed_m_s == 0.9)


def test_an_invalid_target_node_name_is_an_input_error(ros_context):
    with pytest.raises(InputError, match='target_node'):
        SpeedGuiNode(context=ros_context,
                     parameter_overrides=[Parameter('target_node', value='bad-name')])


def test_buttons_call_the_simulator_services_and_show_the_state(gui):
    simulator = gui.add(FakeSimulator(gui.node.context, services=SIM_SERVICES,
                                      state='running', name='p3dx_sim'))
    assert wait_until(lambda: 'running' in gui.window.sim_state_label.text())
    assert wait_until(lambda: all(client.service_is_ready()
                                  for client in gui.node._sim_clients.values()))
    for name in SIM_SERVICES:
        QTest.mouseClick(gui.window.sim_buttons[name], Qt.LeftButton)
        assert wait_until(lambda: simulator.calls[-1:] == [name]), name
        assert wait_until(lambda: f'p3dx_sim/{name}: ok' in gui.window.status_label.text())
    assert simulator.calls == list(SIM_SERVICES)


def test_emergency_stop_publishes_a_zero_twist(gui):
    simulator = gui.add(FakeSimulator(gui.node.context, services=SIM_SERVICES,
                                      state='running', name='p3dx_sim'))
    assert wait_until(lambda: gui.node.count_subscribers('cmd_vel') >= 1)
    QTest.mouseClick(gui.window.emergency_button, Qt.LeftButton)
    assert wait_until(lambda: simulator.twists)
    assert simulator.twists[-1] == Twist()
    assert 'EMERGENCY STOP' in gui.window.status_label.text()


def test_emergency_stop_also_stops_a_latched_teleop_motion(gui):
    simulator = gui.add(FakeSimulator(gui.node.context, services=SIM_SERVICES,
                                      state='running', name='p3dx_sim'))
    keys = QueueKeySource()
    teleop = gui.add(TeleopKeyboardNode(key_source=keys, context=gui.node.context,
                                        parameter_overrides=[Parameter('key_timeout',
                                                                       value=0.0)]))
    keys.push('w')
    assert wait_until(lambda: teleop.motion is Motion.FORWARD)
    assert wait_until(lambda: gui.node._teleop_stop_client.service_is_ready())
    QTest.mouseClick(gui.window.emergency_button, Qt.LeftButton)
    assert wait_until(lambda: teleop.motion is Motion.STOP)
    assert wait_until(lambda: simulator.twists and simulator.twists[-1] == Twist())
    assert 'teleop_keyboard stopped' in gui.window.status_label.text()


def test_simulator_button_without_a_simulator_says_so(gui):
    QTest.mouseClick(gui.window.sim_buttons['start'], Qt.LeftButton)
    assert wait_until(lambda: 'not available' in gui.window.status_label.text())


def test_speed_range_is_one_step_to_the_top_speed(gui):
    assert (gui.window.slider.minimum(), gui.window.slider.maximum()) == (5, 120)
    assert gui.window.spin_box.singleStep() == 0.05
    assert (gui.window.spin_box.minimum(), gui.window.spin_box.maximum()) == (0.05, 1.2)


def test_target_node_is_resolved_in_the_gui_namespace(ros_context):
    relative = SpeedGuiNode(context=ros_context, namespace='/robot1')
    absolute = SpeedGuiNode(context=ros_context, namespace='/robot1', parameter_overrides=[
        Parameter('target_node', value='/other/teleop')])
    try:
        assert relative.target_name == '/robot1/teleop_keyboard'
        assert absolute.target_name == '/other/teleop'
    finally:
        relative.destroy_node()
        absolute.destroy_node()


def _environment_without_display():
    env = dict(os.environ)
    for name in ('DISPLAY', 'WAYLAND_DISPLAY', 'QT_QPA_PLATFORM'):
        env.pop(name, None)
    return env


def test_without_a_display_it_says_so_and_exits_2():
    script = os.path.join(os.path.dirname(sys.executable), 'speed_gui')
    result = subprocess.run([script], capture_output=True, text=True, timeout=30,
                            env=_environment_without_display())
    assert result.returncode == 2
    assert result.stderr.strip() == NO_DISPLAY_MESSAGE


class SpeedParameterTarget(Node):
    """A stand-in teleop_keyboard that serves only ``get_parameters`` and records the calls."""

    def __init__(self, namespace, **kwargs):
        super().__init__('teleop_keyboard', namespace=namespace,
                         start_parameter_services=False, **kwargs)
        self.requests = []
        self.create_service(GetParameters, 'teleop_keyboard/get_parameters', self._serve)
        self.create_service(SetParameters, 'teleop_keyboard/set_parameters',
                            lambda request, response: response)

    def _serve(self, request, response):
        self.requests.append(list(request.names))
        value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.7)
        response.values = [value for _ in request.names]
        return response


@pytest.mark.parametrize('ending', [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_the_executable_connects_to_its_target_and_a_signal_closes_it(ros_context, ending):
    """End to end: the console script, offscreen, reads its target's speed; a signal: 0."""
    script = os.path.join(os.path.dirname(sys.executable), 'speed_gui')
    namespace = f'/speed_gui_process_{ending.name.lower()}'
    target = SpeedParameterTarget(namespace, context=ros_context)
    executor = make_executor(ros_context, target)
    env = dict(os.environ, QT_QPA_PLATFORM='offscreen')
    process = subprocess.Popen([script, '--ros-args', '-r', f'__ns:={namespace}'], env=env,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        # The window is up and connected when it asks its target for the current speed.
        assert spin_until(executor, lambda: target.requests or process.poll() is not None,
                          30.0)
        assert target.requests[0] == ['speed'], process.stderr.read()
        assert process.poll() is None
        os.killpg(process.pid, ending)
        assert process.wait(timeout=10) == 0  # run_node: a node without a task, stopped
        assert 'Traceback' not in process.stderr.read()
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
        end_process(process)
        executor.shutdown()


def test_a_status_that_wraps_never_squashes_the_speed_controls(qt_app):
    window = SpeedWindow(top_speed_m_s())
    window.set_target_available(True)
    window.show_speed(0.5)
    window.show_status('/teleop_keyboard speed set to 0.50 m/s')
    window.show()
    qt_app.processEvents()
    height = window.height()

    def controls_whole():
        qt_app.processEvents()
        return all(widget.height() >= widget.sizeHint().height()
                   for widget in (window.spin_box, window.slider, window.current_label,
                                  *window.sim_buttons.values()))
    assert controls_whole()
    # After Start: a status of two lines, in the room kept for it from the start.
    window.show_status('p3dx_sim/start: ok (new run from initial_pose at time 0)')
    assert controls_whole() and window.height() == height
    # A longer one makes the window taller instead, and shows all its lines.
    window.show_status('/teleop_keyboard refused 2.00 m/s: speed must be 0 < speed <= '
                       '1.20 m/s (the robot top speed), got 2.0; use space to stop')
    assert controls_whole() and window.height() > height
    label = window.status_label
    assert label.height() >= label.heightForWidth(label.width())
    window.close()
