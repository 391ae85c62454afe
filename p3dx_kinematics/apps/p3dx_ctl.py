"""
``p3dx_ctl``: the simulator's controls from a shell, for machines without the ``ros2`` command.

The venv route has rclpy but no ``ros2`` CLI. This small tool does what the README would
otherwise ask of ``ros2 service call``, ``ros2 topic echo`` and ``ros2 param set``, on the
same services, topics and parameters::

    p3dx_ctl start | pause | stop | reset   # p3dx_sim/<verb> (std_srvs/Trigger)
    p3dx_ctl state                          # the latched p3dx_sim/state
    p3dx_ctl odom [--once]                  # pose and twist of odom, live (10 lines/s)
    p3dx_ctl speed 0.8                      # teleop_keyboard's speed parameter [m/s]

``--ros-args -r __ns:=/robot1`` addresses a namespaced robot. Exit codes: 0 done (``odom``
runs until Ctrl-C, which ends it with 0), 1 the simulator (or teleop_keyboard) did not
answer or refused, 2 a wrong command line, 128 + the signal's number for a command that a
signal ended before its answer came.
"""

import argparse
import math
import signal
import sys

from nav_msgs.msg import Odometry
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.number_expressions import parse_number
from p3dx_kinematics.ros.messages import pose_from_odometry, stamp_to_seconds
from p3dx_kinematics.ros.node_protocol import ProcessNode
from p3dx_kinematics.ros.process import EXIT_FAILURE, EXIT_OK, run_node
from p3dx_kinematics.ros.qos import CONTROLLER_ODOM_QOS, LATCHED_QOS
from rcl_interfaces.srv import SetParameters
from rclpy.clock import Clock, ClockType
from rclpy.parameter import Parameter
from rclpy.task import Future
from rclpy.utilities import remove_ros_args
from std_msgs.msg import String
from std_srvs.srv import Trigger

SERVICE_VERBS = ('start', 'pause', 'stop', 'reset')
COMMANDS = SERVICE_VERBS + ('state', 'odom', 'speed')
WAIT_S = 5.0
"""Wall-clock wait [s] for the simulator or teleop_keyboard to be found and to answer."""
ODOM_LINE_PERIOD_S = 0.1


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are InputErrors: one line, exit code 2."""

    def error(self, message):
        raise InputError(f'p3dx_ctl: {message} (p3dx_ctl -h lists the commands)')


def parse_command_line(argv):
    """Return the parsed command (argparse Namespace) of ``argv`` (program name first)."""
    parser = _Parser(
        prog='p3dx_ctl', description='Control the P3-DX simulator without the ros2 command.')
    parser.add_argument('command', choices=COMMANDS, help=' | '.join(COMMANDS))
    parser.add_argument('value', nargs='?', help='speed: the new speed [m/s]')
    parser.add_argument('--once', action='store_true', help='odom: print one line and exit')
    parser.add_argument('--target', default='teleop_keyboard',
                        help='speed: the node whose speed parameter is set')
    options = parser.parse_args(remove_ros_args(args=list(argv))[1:])
    if options.command == 'speed':
        if options.value is None:
            raise InputError('p3dx_ctl speed: give the new speed, e.g. p3dx_ctl speed 0.8')
        options.value = parse_number(options.value, f'speed {options.value}')
    elif options.value is not None:
        raise InputError(f'p3dx_ctl {options.command} takes no value, got {options.value!r}')
    return options


class ControlNode(ProcessNode):
    """Do one p3dx_ctl command; ``finished`` completes with ``exit_code`` set."""

    def __init__(self, options, **kwargs):
        """Start the command of ``options`` (see ``parse_command_line``)."""
        super().__init__('p3dx_ctl', **kwargs)
        self.options = options
        self.finished = Future()
        self.exit_code = EXIT_OK
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._last_line = None
        self._deadline = self.create_timer(WAIT_S, self._no_answer, clock=self._steady)
        command = options.command
        if command in SERVICE_VERBS:
            self._client = self.create_client(Trigger, f'p3dx_sim/{command}')
            self._poll = self.create_timer(0.05, self._call_when_ready, clock=self._steady)
        elif command == 'state':
            self.create_subscription(String, 'p3dx_sim/state', self._on_state, LATCHED_QOS)
        elif command == 'odom':
            self.create_subscription(Odometry, 'odom', self._on_odom, CONTROLLER_ODOM_QOS)
        else:
            self._client = self.create_client(
                SetParameters, f'{options.target.lstrip("/")}/set_parameters')
            self._poll = self.create_timer(0.05, self._call_when_ready, clock=self._steady)

    def _finish(self, code, line=None, stream=sys.stdout):
        if line is not None:
            print(line, file=stream, flush=True)
        self.exit_code = code
        self._deadline.cancel()
        if not self.finished.done():
            self.finished.set_result(code)

    def _no_answer(self):
        what = {'speed': f'{self.options.target} (its set_parameters service)',
                'odom': 'odom', 'state': 'p3dx_sim/state'}.get(self.options.command,
                                                               'the simulator')
        self._finish(EXIT_FAILURE, f'p3dx_ctl: no answer from {what} within {WAIT_S:g} s '
                     f'(namespace {self.get_namespace()!r}, is it running?)', sys.stderr)

    def _call_when_ready(self):
        if not self._client.service_is_ready():
            return
        self._poll.cancel()
        if self.options.command == 'speed':
            parameter = Parameter('speed', Parameter.Type.DOUBLE, self.options.value)
            request = SetParameters.Request(parameters=[parameter.to_parameter_msg()])
            self._client.call_async(request).add_done_callback(self._on_speed_set)
        else:
            self._client.call_async(Trigger.Request()).add_done_callback(self._on_triggered)

    def _on_triggered(self, future):
        response = future.result()
        code = EXIT_OK if response.success else EXIT_FAILURE
        self._finish(code, f'{self.options.command}: {response.message}',
                     sys.stdout if response.success else sys.stderr)

    def _on_speed_set(self, future):
        result = future.result().results[0]
        if result.successful:
            self._finish(EXIT_OK, f'speed: {self.options.value:g} m/s')
        else:
            self._finish(EXIT_FAILURE, f'speed {self.options.value:g} refused: {result.reason}',
                         sys.stderr)

    def _on_state(self, msg):
        self._finish(EXIT_OK, msg.data)

    def _on_odom(self, msg):
        now = self._steady.now()
        if not self.options.once and self._last_line is not None and \
                (now - self._last_line).nanoseconds < ODOM_LINE_PERIOD_S * 1e9:
            return
        self._last_line = now
        self._deadline.cancel()
        x, y, theta = pose_from_odometry(msg)
        twist = msg.twist.twist
        print(f't {stamp_to_seconds(msg.header.stamp):9.2f} s   x {x:+8.3f} m   '
              f'y {y:+8.3f} m   theta {math.degrees(theta):+7.1f} deg   '
              f'v {twist.linear.x:+6.3f} m/s   omega {twist.angular.z:+6.3f} rad/s',
              flush=True)
        if self.options.once:
            self._finish(EXIT_OK)

    def interrupt(self, signal_name):
        """
        End on a signal (run_node calls this): watching ``odom`` ends so, with 0 and no word.

        p3dx_ctl never drives the robot, so nothing is said about stopping it; a command
        still waiting for its answer says so and exits 128 + the signal's number.
        """
        if self.finished.done():
            return
        if self.options.command == 'odom' and not self.options.once:
            self._finish(EXIT_OK)
            return
        self._finish(128 + signal.Signals[signal_name].value,
                     f'p3dx_ctl {self.options.command}: interrupted by {signal_name} before '
                     'an answer came', sys.stderr)


def main(args=None):
    """Run one p3dx_ctl command; return the exit code."""
    argv = sys.argv if args is None else list(args)
    return run_node(lambda _args: ControlNode(parse_command_line(argv)), 'p3dx_ctl', argv)


if __name__ == '__main__':
    sys.exit(main())
