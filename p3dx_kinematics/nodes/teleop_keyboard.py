"""
Drive the P3-DX from the keyboard: the ``teleop_keyboard`` node (assignment point 2).

Keys (see ``p3dx_kinematics.teleop.commands.key_map_lines``) become ``cmd_vel`` twists at
the general speed ``speed`` [m/s]; the turning rate is ``speed / turn_radius``. A motion
lasts while its key repeats and ends ``key_timeout`` seconds (node clock: simulation time) after a
single press, ``repeat_timeout`` after the last one of a repeating key. The node follows
the simulator's ``p3dx_sim/state``: while it is paused or stopped, motion keys are
ignored (with a note) and a motion in force is stopped, so no old key acts after Start.
The terminal reader (``p3dx_kinematics.teleop.terminal``) and the screen
(``p3dx_kinematics.teleop.screen``) are separate from the node, so tests and in-process
demos give the node any object with a non-blocking ``poll()``.
"""

import contextlib
import json
import sys
import termios

from geometry_msgs.msg import Twist, TwistStamped
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.ros.parameters import declare_parameter
from p3dx_kinematics.ros.process import EXIT_USAGE, run_node, with_sim_time_default
from p3dx_kinematics.ros.qos import LATCHED_QOS, STREAM_QOS
from p3dx_kinematics.ros.scenario_node import ScenarioNode
from p3dx_kinematics.ros.signal_latch import hang_up
from p3dx_kinematics.runs.recording import DRIVER_QUIT
from p3dx_kinematics.teleop import keys as teleop_keys
from p3dx_kinematics.teleop.commands import (
    binding_for_key, Command, DEFAULT_TURN_RADIUS_M, E_STOP_EVENT, HoldToDrive,
    key_event_label, key_map_lines, Motion, RELEASE_EVENT, release_note, SPEED_COMMANDS,
    speed_event_label, status_line, stepped_speeds, top_speed_m_s, turning_rate,
    twist_for_motion)
from p3dx_kinematics.teleop.screen import StderrThroughScreen, TeleopScreen
from p3dx_kinematics.teleop.terminal import TerminalKeySource
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.parameter import Parameter
from std_msgs.msg import String
from std_srvs.srv import Trigger


NODE_NAME = 'teleop_keyboard'
NO_TTY_MESSAGE = (
    'teleop_keyboard needs an interactive terminal (stdin is not a TTY): run '
    '`ros2 run p3dx_kinematics teleop_keyboard` in its own terminal, '
    "or launch it with prefix:='xterm -e'")
KEY_POLL_PERIOD_S = 0.02
"""Wall-clock period of the keyboard poll: keys must work even while sim time stands still."""
TURN_RADIUS_RANGE_M = (0.05, 10.0)
DRIVING_STATES = ('running', None)
"""Simulator states in which motion keys act (None: no ``p3dx_sim/state`` seen, e.g. a
robot or simulator without that topic)."""


class TeleopKeyboardNode(ScenarioNode):
    """
    Turn key presses from ``key_source`` into ``cmd_vel`` twists.

    Publishes ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with ``stamped``) at
    ``publish_rate`` while a motion is in
    force and one zero twist when it ends, and ``scenario_info`` (JSON, transient-local)
    with the speeds and the run's events: each key that changed the motion, each release,
    each new speed setting (sim time; ``teleop.commands`` words them), and, when the
    driver quits, ``ended_by_user``. Serves ``~/stop`` (std_srvs/Trigger): stop now, as Space does.
    Follows ``p3dx_sim/state`` (paused/stopped: motion keys ignored) and ``p3dx_sim/config``
    (the braking figure of the release note). ``finished`` completes when the user quits.
    """

    def __init__(self, key_source=None, screen=None, geometry=None, **kwargs):
        """
        Declare and check the parameters, then start polling ``key_source``.

        ``key_source``: an object whose ``poll()`` returns key names
        (p3dx_kinematics.teleop.keys), or None for no keyboard (speed changes still work).
        ``screen``: a ``p3dx_kinematics.teleop.screen.TeleopScreen`` for the key map, the
        notes and the status line, or None.
        """
        super().__init__(NODE_NAME, **kwargs)
        self._geometry = geometry or DifferentialDriveGeometry()
        self.top_speed_m_s = top_speed_m_s(self._geometry)
        self._key_source = key_source
        self._screen = screen
        self._declare_parameters()
        self._speed_m_s = self.get_parameter('speed').value
        self._turn_radius_m = self.get_parameter('turn_radius').value
        self._hold = HoldToDrive(self.get_parameter('key_timeout').value,
                                 self.get_parameter('repeat_timeout').value)
        self.sim_state = None
        self._sim_config = None
        self._ignored_note_shown = False
        self._speeds_used = [self._speed_m_s]
        self._initial_speed_m_s = self._speed_m_s
        self._ended_by = None
        self._clock_s = None  # the newest sim time seen (None: no /clock yet)
        self._shut_down = False
        self.add_on_set_parameters_callback(self._check_new_parameters)
        self.add_post_set_parameters_callback(self._apply_new_parameters)

        # As teleop_twist_keyboard: stamped for a diff_drive_controller (or a simulator with
        # cmd_vel_stamped), stamped with the node clock (sim time) and frame_id.
        self._stamped = declare_parameter(
            self, 'stamped', False, 'publish cmd_vel as geometry_msgs/TwistStamped (stamped '
            'with the node clock and frame_id) instead of Twist', read_only=True)
        self._frame_id = declare_parameter(
            self, 'frame_id', '', 'header.frame_id of the TwistStamped commands (stamped '
            'true); empty by default, as teleop_twist_keyboard', read_only=True)
        self._cmd_vel_publisher = self.create_publisher(
            TwistStamped if self._stamped else Twist, 'cmd_vel', STREAM_QOS)
        # Unsynchronised on cmd_vel: no lockstep, no sim_id.
        self.start_scenario('teleop', answers_samples=False)
        self._publish_scenario_info()
        # The speed GUI's emergency stop calls this, so a held or latched key cannot
        # override its zero twist a moment later.
        self.create_service(Trigger, '~/stop', self._on_stop_service)
        period_s = 1.0 / self.get_parameter('publish_rate').value
        self._publish_timer = self.create_timer(period_s, self._on_publish_timer)
        self._key_timer = self.create_timer(KEY_POLL_PERIOD_S, self._poll_keys,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_subscription(String, 'p3dx_sim/state', self._on_sim_state, LATCHED_QOS)
        self.create_subscription(String, 'p3dx_sim/config', self._on_sim_config, LATCHED_QOS)
        if self._screen is not None:
            self._show_key_map()
        else:
            self.get_logger().info(
                f'speed {self._speed_m_s:.2f} m/s, turning rate {self.turn_rate_rad_s:.2f} '
                f'rad/s, key_timeout {self._hold.key_timeout_s:.2f} s')
        self._show_status()

    # ---- parameters -------------------------------------------------------------------

    def _declare_parameters(self):
        top = self.top_speed_m_s
        declarations = [
            ('speed', 0.5, 'general speed [m/s], 0 < speed <= the robot top speed '
             f'({top:.2f} m/s = wheel_radius * max_wheel_speed); changeable at runtime',
             (0.0, top), False),
            ('key_timeout', 0.6, 'hold to drive: a motion ends this long [s, node clock] '
             'after a single key press (longer than the delay before the first '
             'key repeat of a terminal); 0 latches it until another key', (0.0, 10.0),
             False),
            ('repeat_timeout', 0.2, 'a motion whose key repeats ends this long [s, node '
             'clock] after the last repeat (longer than the repeat interval, 30-50 ms); '
             'at most key_timeout is used', (0.01, 10.0), False),
            ('turn_radius', DEFAULT_TURN_RADIUS_M, 'turning rate = speed / turn_radius '
             '[m]; the forward arcs are circles of this radius; t/g and r/f change it',
             TURN_RADIUS_RANGE_M, False),
            ('publish_rate', 10.0, 'cmd_vel rate [Hz, node clock] while a motion is in force',
             (1.0, 100.0), True),
        ]
        self._stop_sim_when_done = declare_parameter(
            self, 'stop_sim_when_done', True,
            'call p3dx_sim/stop when the driver quits (path_plotter then saves the run)',
            read_only=True)
        for name, default, description, value_range, read_only in declarations:
            declare_parameter(self, name, default, description, value_range=value_range,
                              read_only=read_only)
            problem = self._parameter_problem(name, self.get_parameter(name).value)
            if problem:
                raise InputError(problem)

    def _parameter_problem(self, name, value):
        """Return why ``value`` is not acceptable for parameter ``name``, or None."""
        if name not in ('speed', 'key_timeout', 'repeat_timeout', 'turn_radius',
                        'publish_rate'):
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f'{name} must be a number, got {value!r}'
        if name == 'speed' and not 0.0 < value <= self.top_speed_m_s:
            return (f'speed must be 0 < speed <= {self.top_speed_m_s:.2f} m/s (the robot top '
                    f'speed), got {value!r}; use space to stop')
        if name == 'key_timeout' and not value >= 0.0:
            return f'key_timeout must be >= 0 s (0 latches), got {value!r}'
        if name in ('repeat_timeout', 'turn_radius', 'publish_rate') and not value > 0.0:
            return f'{name} must be > 0, got {value!r}'
        return None

    def _check_new_parameters(self, parameters):
        for parameter in parameters:
            problem = self._parameter_problem(parameter.name, parameter.value)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
        return SetParametersResult(successful=True)

    def _apply_new_parameters(self, parameters):
        setting = (self._speed_m_s, self._turn_radius_m)
        for parameter in parameters:
            if parameter.name == 'speed':
                self._speed_m_s = float(parameter.value)
                self._speeds_used.append(self._speed_m_s)
            elif parameter.name == 'turn_radius':
                self._turn_radius_m = float(parameter.value)
            elif parameter.name == 'key_timeout':
                self._hold.key_timeout_s = float(parameter.value)
            elif parameter.name == 'repeat_timeout':
                self._hold.repeat_timeout_s = float(parameter.value)
        if (self._speed_m_s, self._turn_radius_m) != setting:
            self._add_event(speed_event_label(self._speed_m_s, self.turn_rate_rad_s))
        if self._hold.moving:
            self._publish_current_twist()
        self._show_status()

    # ---- public state (tests, demo) ---------------------------------------------------

    @property
    def speed_m_s(self):
        """Return the general speed [m/s] in force."""
        return self._speed_m_s

    @property
    def turn_rate_rad_s(self):
        """Return the turning rate omega_s = speed / turn_radius [rad/s] in force."""
        return turning_rate(self._speed_m_s, self._turn_radius_m)

    @property
    def motion(self):
        """Return the Motion in force."""
        return self._hold.motion

    def current_twist(self):
        """Return ``(v [m/s], omega [rad/s])`` of the motion in force."""
        return twist_for_motion(self._hold.motion, self._speed_m_s, self._turn_radius_m,
                                self._geometry)

    def handle_key(self, key):
        """Act on one key name, as if it had been typed."""
        binding = binding_for_key(key)
        if isinstance(binding, Motion):
            if binding is not Motion.STOP and self.sim_state not in DRIVING_STATES:
                self._note_ignored_key(key)
                return
            changed = self._hold.press(binding, self._now_s())
            if changed:
                self._add_event(key_event_label(key, binding))
            if changed or binding is Motion.STOP:
                self._publish_current_twist()
                self._show_status()
        elif binding in SPEED_COMMANDS:
            speed, radius = stepped_speeds(self._speed_m_s, self._turn_radius_m, binding,
                                           self.top_speed_m_s, TURN_RADIUS_RANGE_M)
            result = self.set_parameters_atomically([
                Parameter('speed', Parameter.Type.DOUBLE, speed),
                Parameter('turn_radius', Parameter.Type.DOUBLE, radius)])
            if not result.successful:
                self._note(f'speed not changed: {result.reason}')
        elif binding is Command.HELP:
            self._show_key_map()
        elif binding is Command.QUIT:
            self.stop_and_finish()

    def _note_ignored_key(self, key):
        """Say once per pause or stop that motion keys do nothing until the sim runs."""
        if not self._ignored_note_shown:
            self._ignored_note_shown = True
            shown = 'space' if key == ' ' else key
            self._note(f'key {shown} ignored: the simulation is {self.sim_state}; Start it '
                       '(speed_gui, p3dx_ctl start)')

    def _on_sim_state(self, msg):
        state = msg.data
        if state == self.sim_state:
            return
        if state == 'running' and self.sim_state == 'stopped':
            self._start_new_run()
        self.sim_state = state
        self._ignored_note_shown = False
        if state not in DRIVING_STATES:
            # A twist sent before the pause would act after Start: cancel it now.
            self._hold.stop()
            self._publish_twist(0.0, 0.0)
        self._show_status()

    def _on_sim_config(self, msg):
        try:
            self._sim_config = json.loads(msg.data)
        except ValueError:
            self._sim_config = None
            return
        note = release_note(self._sim_config, self._speed_m_s, self._hold.key_timeout_s,
                            self._hold.repeat_timeout_s)
        if note is not None:
            self._note(note)

    def stop_and_finish(self):
        """
        End the run as the driver quits: stop the robot (one zero twist).

        The final ``scenario_info`` says the user ended it; with ``stop_sim_when_done`` the
        simulation is stopped (path_plotter then saves the run) before ``finished``
        completes (``ScenarioNode.stop_simulation``).
        """
        self._hold.stop()
        self._publish_twist(0.0, 0.0)
        self._show_status()
        if self._ended_by is not None:
            return  # quit already
        self._ended_by = DRIVER_QUIT
        self._publish_scenario_info(final=True)
        if self._stop_sim_when_done:
            self.stop_simulation(lambda _stopped: self.finish())
        else:
            self.finish()

    def _on_stop_service(self, _request, response):
        if self._hold.stop():
            self._add_event(E_STOP_EVENT)
        self._publish_twist(0.0, 0.0)
        self._show_status()
        response.success = True
        response.message = 'stopped; the next motion key drives again'
        return response

    def shutdown(self):
        """Send a last zero twist and end the status line; run_node calls this on exit."""
        if self._shut_down:
            return
        self._shut_down = True
        self._hold.stop()
        try:
            self._publish_twist(0.0, 0.0)
        except Exception:  # noqa: B902 -- the context may already be gone (SIGINT)
            pass
        if self._screen is not None:
            self._screen.end()

    # ---- timers -----------------------------------------------------------------------

    def _poll_keys(self):
        self._follow_the_run()
        keys = self._key_source.poll() if self._key_source is not None else []
        for key in keys:
            if key == teleop_keys.KEY_EOF and hang_up():
                # The terminal closed: as its SIGHUP, not as a quit of the driver's.
                self._key_source = None
                return
            self.handle_key(key)
            if self.finished.done():
                return
        # Also checked here, not only in the sim-time rate timer: that timer does not fire
        # when sim time jumps back (a reset), and this keeps the stop within ~20 ms.
        self._stop_if_expired()

    def _on_publish_timer(self):
        if not self._stop_if_expired() and self._hold.moving:
            self._publish_current_twist()

    def _stop_if_expired(self):
        if self._hold.expire(self._now_s()):
            self._add_event(RELEASE_EVENT)
            self._publish_twist(0.0, 0.0)
            self._show_status()
            return True
        return False

    # ---- output -----------------------------------------------------------------------

    def _now_s(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _publish_current_twist(self):
        self._publish_twist(*self.current_twist())

    def _publish_twist(self, linear_m_s, angular_rad_s):
        msg = Twist()
        msg.linear.x = float(linear_m_s)
        msg.angular.z = float(angular_rad_s)
        if self._stamped:
            msg = TwistStamped(twist=msg)
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.header.frame_id = self._frame_id
        self._cmd_vel_publisher.publish(msg)

    def _add_event(self, label):
        """Record a moment of the run at the node's sim time (a key, a speed, the e-stop)."""
        self.scenario_info.add_event(self._now_s(), label, *self._scenario_word())

    def _start_new_run(self):
        """Count the speeds afresh: a new run began (Start after Stop, a reset)."""
        self._speeds_used = [self._speed_m_s]
        self._initial_speed_m_s = self._speed_m_s
        self._publish_scenario_info()

    def _follow_the_run(self):
        """
        Start the speed range again when sim time goes back: a new run (Stop, Start; reset).

        That run's title and metrics name the speeds used in it, not in the one before.
        """
        now_s = self._now_s()
        if self._clock_s is not None and now_s < self._clock_s:
            self._clock_s = now_s
            self.scenario_info.note_clock_reset()
            self._start_new_run()
        elif now_s > 0.0 or self._clock_s is not None:
            self._clock_s = now_s

    def _publish_scenario_info(self, final=False):
        # It speaks at the sim time seen last, so that a recorder gives a word that comes
        # around a reset to the run it is about. Only the quit is final: a run the speed
        # window stops is saved without waiting.
        self.scenario_info.publish(*self._scenario_word(), final=True if final else None,
                                   t_s=self._clock_s)

    def _scenario_word(self):
        """Return the title and the metrics of this run's ``scenario_info``."""
        low, high = min(self._speeds_used), max(self._speeds_used)
        speeds = f'{high:.2f}' if high - low < 0.005 else f'{low:.2f}-{high:.2f}'
        metrics = {'speed_m_s': self._speed_m_s, 'initial_speed_m_s': self._initial_speed_m_s,
                   'min_speed_m_s': low, 'max_speed_m_s': high,
                   'turn_radius_m': self._turn_radius_m,
                   'key_timeout_s': self._hold.key_timeout_s,
                   'repeat_timeout_s': self._hold.repeat_timeout_s}
        if self._ended_by:
            metrics['ended_by_user'] = self._ended_by
        return f'speed {speeds} m/s', metrics

    def status_text(self):
        """Return the status line: simulator state, speeds, motion, twist (<= 79 chars)."""
        return status_line(self.sim_state, self._speed_m_s, self.turn_rate_rad_s,
                           self._hold.motion, *self.current_twist())

    def _show_status(self):
        if self._screen is not None:
            self._screen.show_status(self.status_text())

    def _show_key_map(self):
        if self._screen is not None:
            self._screen.write_lines(key_map_lines(self._hold.key_timeout_s,
                                                   self._hold.repeat_timeout_s))

    def _note(self, text):
        """Show one line above the status line (or log it when there is no screen)."""
        if self._screen is not None:
            self._screen.write_lines([text])
        else:
            self.get_logger().info(text)


def main(args=None):
    """Run teleop_keyboard on this terminal; return the exit code (2 without a terminal)."""
    if not sys.stdin.isatty():
        print(NO_TTY_MESSAGE, file=sys.stderr)
        return EXIT_USAGE
    args = with_sim_time_default(args)
    # The screen (status line, logs above it) only on a terminal: not into a redirected file.
    screen = TeleopScreen(sys.stdout) if sys.stdout.isatty() else None
    try:
        terminal = TerminalKeySource(sys.stdin)
        with terminal, StderrThroughScreen(screen) if screen else contextlib.nullcontext():
            return run_node(lambda _args: TeleopKeyboardNode(key_source=terminal,
                                                             screen=screen),
                            'teleop_keyboard', args)
    except termios.error as error:
        print(f'{NO_TTY_MESSAGE} ({error})', file=sys.stderr)
        return EXIT_USAGE


if __name__ == '__main__':
    sys.exit(main())
