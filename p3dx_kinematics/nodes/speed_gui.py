"""
The ``speed_gui`` node: a Qt window that changes teleop_keyboard's speed while it runs.

Assignment point 2, bonus. ``SpeedGuiNode`` is the ROS side: it sets the ``speed``
parameter of ``target_node`` through ``<target>/set_parameters``, follows its changes on
``/parameter_events``, calls the simulator's ``p3dx_sim/<start|pause|stop|reset>``
Trigger services, and for the emergency stop publishes a zero twist on ``cmd_vel`` and
calls ``<target>/stop`` (so that a held key does not drive on). Every
call is asynchronous; results come back through plain callbacks, which
``SpeedGuiController`` turns into Qt signals so that the window is only touched by the
GUI thread. ``run_node`` runs it like every node; Qt has the main thread and rclpy spins in
a background thread (``ros.spin_thread``): Qt never waits on ROS.
"""

import os
import sys
import threading
import time

from geometry_msgs.msg import Twist
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.gui.qt_display import display_available, qt_window_problem
from p3dx_kinematics.gui.speed_window import SIM_SERVICES, SpeedWindow
from p3dx_kinematics.ros.node_protocol import ProcessNode
from p3dx_kinematics.ros.parameters import declare_parameter
from p3dx_kinematics.ros.process import EXIT_USAGE, run_node, SPIN_SLICE_S
from p3dx_kinematics.ros.qos import LATCHED_QOS, PARAMETER_EVENTS_QOS, STREAM_QOS
from p3dx_kinematics.ros.spin_thread import SpinThread
from p3dx_kinematics.teleop.commands import top_speed_m_s
from PyQt5.QtCore import pyqtSignal, QObject, QTimer
from PyQt5.QtWidgets import QApplication
from rcl_interfaces.msg import ParameterEvent, ParameterType
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.exceptions import InvalidServiceNameException
from rclpy.parameter import Parameter
from std_msgs.msg import String
from std_srvs.srv import Trigger


NODE_NAME = 'speed_gui'
TARGET_POLL_PERIOD_MS = 250
REQUEST_TIMEOUT_S = 2.0
"""A speed request unanswered for this long [s, wall clock] is taken as lost."""
NO_DISPLAY_MESSAGE = (
    'speed_gui needs a display (DISPLAY/WAYLAND_DISPLAY are not set): run it on a desktop '
    'session, or set QT_QPA_PLATFORM=offscreen for a window nobody sees')


def _ignore(*_args):
    pass


class SpeedGuiNode(ProcessNode):
    """
    ROS side of the speed GUI; thread-safe to call from the Qt thread.

    Results are reported through ``on_speed(speed_m_s)``, ``on_status(text)`` and
    ``on_sim_state(state)``, called from the executor's thread. ``run_node`` runs it until
    its window is closed or a signal comes (``run_in_main_thread``).
    """

    def __init__(self, **kwargs):
        """Declare ``target_node`` and create the clients, publisher and subscriptions."""
        super().__init__(NODE_NAME, **kwargs)
        target = declare_parameter(
            self, 'target_node', 'teleop_keyboard',
            'node whose `speed` parameter this window sets (relative to the namespace of '
            'this node unless it starts with /)', read_only=True)
        if not isinstance(target, str) or not target.strip('/'):
            raise InputError(f'target_node must be a node name like teleop_keyboard, '
                             f'got {target!r}')
        self.target_name = self.resolve_target(target)
        self.on_speed = _ignore
        self.on_status = _ignore
        self.on_sim_state = _ignore
        self._lock = threading.Lock()
        self._request_in_flight = False
        self._request_sent_s = 0.0
        self._pending_speed = None
        self._requests_sent = 0

        try:
            self._set_client = self.create_client(SetParameters,
                                                  f'{self.target_name}/set_parameters')
        except InvalidServiceNameException as error:
            raise InputError(f'target_node {target!r} is not a valid node name ({error})') \
                from None
        self._get_client = self.create_client(GetParameters,
                                              f'{self.target_name}/get_parameters')
        self._teleop_stop_client = self.create_client(Trigger, f'{self.target_name}/stop')
        self._sim_clients = {name: self.create_client(Trigger, f'p3dx_sim/{name}')
                             for name in SIM_SERVICES}
        self._cmd_vel_publisher = self.create_publisher(Twist, 'cmd_vel', STREAM_QOS)
        self.create_subscription(ParameterEvent, '/parameter_events', self._on_parameter_event,
                                 PARAMETER_EVENTS_QOS)
        self.last_sim_state = None
        self.create_subscription(String, 'p3dx_sim/state', self._on_sim_state, LATCHED_QOS)

    def run_in_main_thread(self, executor, should_stop):
        """
        Show the speed window in this thread while ``executor`` spins in another.

        Returns once the window is closed, or within ``SPIN_SLICE_S`` of ``should_stop()``
        (a signal, the launch gone) or of the end of the spinning.
        """
        application = QApplication.instance() or QApplication(sys.argv[:1])
        controller = open_speed_window(self)
        with SpinThread(executor) as spinner:

            def quit_if_asked():
                if should_stop() or not spinner.running:
                    application.quit()
            watch = QTimer()  # also lets the SignalLatch's handler run while Qt waits
            watch.timeout.connect(quit_if_asked)
            watch.start(int(1000 * SPIN_SLICE_S))
            try:
                application.exec_()
            finally:
                watch.stop()
                controller.close()

    def _on_sim_state(self, message):
        self.last_sim_state = message.data
        self.on_sim_state(message.data)

    def resolve_target(self, target):
        """Return the fully qualified name of ``target`` (relative names join our namespace)."""
        if target.startswith('/'):
            return '/' + target.strip('/')
        namespace = self.get_namespace().rstrip('/')
        return f'{namespace}/{target.strip("/")}'

    def target_available(self):
        """Return whether the target node's parameter service answers."""
        return self._set_client.service_is_ready()

    def request_speed(self, speed_m_s):
        """Ask the target node to take ``speed_m_s``; requests made meanwhile are merged."""
        with self._lock:
            lost = time.monotonic() - self._request_sent_s > REQUEST_TIMEOUT_S
            if self._request_in_flight and not lost:
                self._pending_speed = speed_m_s
                return
            self._request_in_flight = True
        self._send_speed(speed_m_s)

    def forget_requests(self):
        """Drop the request in flight and the merged one (the target node went away)."""
        with self._lock:
            self._request_in_flight = False
            self._pending_speed = None

    def _send_speed(self, speed_m_s):
        self._request_sent_s = time.monotonic()
        self._requests_sent += 1
        parameter = Parameter('speed', Parameter.Type.DOUBLE, float(speed_m_s))
        request = SetParameters.Request(parameters=[parameter.to_parameter_msg()])
        future = self._set_client.call_async(request)
        future.add_done_callback(lambda done: self._on_speed_set(speed_m_s, done))

    def _on_speed_set(self, speed_m_s, future):
        result = future.result()
        if result is None or not result.results:
            self.on_status(f'speed {speed_m_s:.2f} m/s: no answer from {self.target_name}')
        elif result.results[0].successful:
            # The target's answer is the confirmation: a parameter event may come late or,
            # sent before our subscription matched, not at all.
            self.on_speed(speed_m_s)
            self.on_status(f'{self.target_name} speed set to {speed_m_s:.2f} m/s')
        else:
            self.on_status(f'{self.target_name} refused {speed_m_s:.2f} m/s: '
                           f'{result.results[0].reason}')
            self.refresh_speed()
        with self._lock:
            pending, self._pending_speed = self._pending_speed, None
            self._request_in_flight = pending is not None
        if pending is not None:
            self._send_speed(pending)

    def refresh_speed(self):
        """Ask the target node for its current speed; the answer goes to ``on_speed``."""
        future = self._get_client.call_async(GetParameters.Request(names=['speed']))
        requests_sent = self._requests_sent
        future.add_done_callback(lambda done: self._on_speed_read(requests_sent, done))

    def _on_speed_read(self, requests_sent, future):
        if requests_sent != self._requests_sent:
            return  # a speed was sent since: this answer may predate it
        result = future.result()
        if result is not None and result.values and \
                result.values[0].type == ParameterType.PARAMETER_DOUBLE:
            self.on_speed(result.values[0].double_value)

    def _on_parameter_event(self, event):
        if event.node != self.target_name:
            return
        for parameter in list(event.new_parameters) + list(event.changed_parameters):
            if parameter.name == 'speed' and \
                    parameter.value.type == ParameterType.PARAMETER_DOUBLE:
                self.on_speed(parameter.value.double_value)

    def call_sim_service(self, name):
        """Call ``p3dx_sim/<name>`` (start, pause, stop, reset); the outcome goes to on_status."""
        client = self._sim_clients[name]
        if not client.service_is_ready():
            self.on_status(f'p3dx_sim/{name}: not available (is the simulator running?)')
            return
        future = client.call_async(Trigger.Request())
        future.add_done_callback(lambda done: self._on_sim_answer(name, done))

    def _on_sim_answer(self, name, future):
        result = future.result()
        if result is None:
            self.on_status(f'p3dx_sim/{name}: no answer')
        else:
            outcome = 'ok' if result.success else 'refused'
            self.on_status(f'p3dx_sim/{name}: {outcome}' +
                           (f' ({result.message})' if result.message else ''))

    def emergency_stop(self):
        """
        Publish a zero twist on ``cmd_vel`` and stop the target's motion (``<target>/stop``).

        Stopping the teleop node too keeps a held or latched key from sending the robot off
        again a moment later.
        """
        self._cmd_vel_publisher.publish(Twist())
        if self._teleop_stop_client.service_is_ready():
            self._teleop_stop_client.call_async(Trigger.Request())
            self.on_status(f'EMERGENCY STOP: zero twist published on cmd_vel, '
                           f'{self.target_name} stopped')
        else:
            self.on_status('EMERGENCY STOP: zero twist published on cmd_vel')


class SpeedGuiController(QObject):
    """
    Wire a SpeedGuiNode to a SpeedWindow; results cross threads as queued Qt signals.

    The node's callbacks run in the ROS thread and only emit signals; the connected
    slots run in the GUI thread. A QTimer polls the target's parameter service and
    enables the speed controls while it is there.
    """

    speed_received = pyqtSignal(float)
    status_received = pyqtSignal(str)
    sim_state_received = pyqtSignal(str)

    def __init__(self, node, window):
        """Connect ``node`` (SpeedGuiNode) and ``window`` (SpeedWindow) both ways."""
        super().__init__(window)
        self.node = node
        self.window = window
        self._available = None
        node.on_speed = self.speed_received.emit
        node.on_status = self.status_received.emit
        node.on_sim_state = self.sim_state_received.emit
        self.speed_received.connect(self._on_speed)
        self.status_received.connect(window.show_status)
        self.sim_state_received.connect(window.show_sim_state)
        if node.last_sim_state is not None:  # it came before this window (p3dx_demo)
            window.show_sim_state(node.last_sim_state)
        window.speed_requested.connect(node.request_speed)
        window.sim_service_requested.connect(node.call_sim_service)
        window.emergency_stop_requested.connect(node.emergency_stop)
        self.timer = QTimer(self)
        self.timer.timeout.connect(self.poll_target)
        self.timer.start(TARGET_POLL_PERIOD_MS)
        self.poll_target()

    def close(self):
        """Close the window and stop polling: the node may be destroyed after this."""
        self.timer.stop()
        self.node.on_speed = self.node.on_status = self.node.on_sim_state = _ignore
        self.window.close()

    def _on_speed(self, speed_m_s):
        if self._available:
            self.window.show_speed(speed_m_s)

    def poll_target(self):
        """Enable or disable the speed controls as the target node comes and goes."""
        available = self.node.target_available()
        if available == self._available:
            return
        self._available = available
        self.window.set_target_available(available)
        if available:
            self.window.show_status(f'connected to {self.node.target_name}')
            self.node.refresh_speed()
        else:
            self.node.forget_requests()
            self.window.show_status(f'waiting for {self.node.target_name} ...')


def open_speed_window(node):
    """
    Create and show the speed window of ``node`` (a SpeedGuiNode); return its controller.

    Call it in the Qt (main) thread once the process's QApplication exists: the window
    shares its event loop with any other window (``p3dx_demo teleop gui:=true`` runs it
    next to path_plotter's live window). The caller keeps the controller (it owns the
    window) and runs the event loop.
    """
    window = SpeedWindow(top_speed_m_s(), node.target_name)
    controller = SpeedGuiController(node, window)
    window.show()
    return controller


def main(args=None):
    """Open the speed window; return the exit code (2 without a display or on a bad parameter)."""
    if not (display_available() or os.environ.get('QT_QPA_PLATFORM')):
        print(NO_DISPLAY_MESSAGE, file=sys.stderr)
        return EXIT_USAGE
    window_problem = qt_window_problem()
    if window_problem is not None:
        print(f'speed_gui: {window_problem}', file=sys.stderr)
        return EXIT_USAGE
    return run_node(lambda _args: SpeedGuiNode(), 'speed_gui', args)


if __name__ == '__main__':
    sys.exit(main())
