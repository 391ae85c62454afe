"""
The ``p3dx_sim`` node: runs ``P3dxPhysics`` and speaks ROS 2 (the V-REP stand-in).

Publishes ``/clock`` at every physics step and ``odom``, ``joint_states`` (and, with
``vrep_compat``, ``/pioneerPosition`` and ``/simulationTime``) at ``publish_rate`` in
simulation time; subscribes ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with
``cmd_vel_stamped``), ``wheel_cmd`` [left, right] (and ``/motorsVel``).
The transient-local ``p3dx_sim/config`` (std_msgs/String, JSON) says once what the run
simulates: ``motor_model`` (``p3dx_sim.physics.motor_models``), step, rates and every physical
parameter. ``p3dx_sim.ros.robot_state`` adds ``/tf`` with each odom sample, ``/tf_static`` and
the latched ``robot_description`` (frames: parameters ``odom_frame``, ``base_frame``,
``frame_prefix``, which odom's frame ids follow too). Services
``p3dx_sim/start|pause|stop|reset`` drive the state published on the transient-local
``p3dx_sim/state`` topic:

- ``start``: paused -> running; stopped -> a new run from ``initial_pose`` at time 0
  (as V-REP does); running -> no change.
- ``pause``: running -> paused (time frozen, commands kept).
- ``stop``: -> stopped: the wheels' set points are zeroed and time freezes; the pose stays
  where the run ended, so plots can be saved. No odom follows a stop: the last one, its
  twist too, is the state at the instant of the stop.
- ``reset``: the robot at rest at ``initial_pose``, time 0, set points zero; the state
  (running, paused, stopped) is kept.

``autostart`` true starts running at once, or, with ``wait_for_clients`` N > 0, as soon as
N lockstep clients have joined; false waits in ``paused`` for ``start``. The stepping runs
on a steady (wall-clock) timer, never on simulation time, and in lockstep with the clients
of ``p3dx_kinematics.ros.lockstep`` (path_plotter, profile_follower, go_to_pose): no step
past the sample of time t until each of them has answered t.

One ROS domain hosts one simulator: a simulator that finds another one (``clock_guard``)
stops with exit code 2 and a message naming both and the ROS_DOMAIN_ID, before it publishes
anything; the one that was running goes on. ``p3dx_sim/config`` names the simulator
(``sim_id``): the clients of a launch, given the same ``sim_id``, record and drive that
simulator only (``p3dx_kinematics.ros.sim_identity``).
"""

from dataclasses import fields
import json
import math
import time

from geometry_msgs.msg import Twist, TwistStamped
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics, WheelSpeeds
from p3dx_kinematics.ros.lockstep import LockstepServer
from p3dx_kinematics.ros.node_protocol import ProcessNode
from p3dx_kinematics.ros.process import run_node
from p3dx_kinematics.ros.qos import LATCHED_QOS, STREAM_QOS
from p3dx_sim.physics.pymunk_model import P3dxPhysics
from p3dx_sim.physics.robot_description import p3dx_model
from p3dx_sim.ros.clock_guard import ClockGuard
from p3dx_sim.ros.quiet_publisher import create_quiet_publisher
from p3dx_sim.ros.robot_state import declare_frame_parameters
from p3dx_sim.ros.sample_publisher import SamplePublisher
from p3dx_sim.ros.simulator_parameters import declare_simulator_parameters, LIVE_PARAMETERS
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.impl.implementation_singleton import rclpy_implementation
from std_msgs.msg import Float32MultiArray, Float64MultiArray, String
from std_srvs.srv import Trigger

RUNNING, PAUSED, STOPPED = 'running', 'paused', 'stopped'
# Paced runs (real_time_factor > 0) step on a steady timer that fires once per physics
# step of wall time, but never more often than this [s]: every wake-up costs the executor
# a wait-set rebuild, shared with every other node in the process.
MIN_PACED_TIMER_PERIOD_S = 0.001
# Paced runs step at most this many physics steps in one timer tick.
MAX_PACED_STEPS_PER_TICK = 50
# Paced runs that fall further behind than this [s of wall time] drop the backlog.
MAX_BACKLOG_S = 1.0
WARNING_THROTTLE_S = 2.0


class SimulatorNode(ProcessNode):
    """The P3-DX physics simulation as a ROS 2 node named ``p3dx_sim``."""

    def __init__(self, **kwargs):
        """Declare and validate the parameters, build the physics, start (or wait)."""
        super().__init__('p3dx_sim', **kwargs)
        self._clock_guard = None  # destroy_node may come before it exists (bad parameters)
        declare_simulator_parameters(self)
        self.frames = declare_frame_parameters(self)
        # One simulator per ROS domain (clock_guard): decided before anything is published,
        # so before any client can join this one.
        self.refusal = None
        self._clock_guard = ClockGuard(self, self.identity)
        self._clock_guard.check_at_start()
        try:
            self._start_up()
        except BaseException:
            self._clock_guard.release()
            raise

    def _start_up(self):
        self.kinematics = DifferentialDriveKinematics(self.geometry)
        self.physics = P3dxPhysics(self.geometry, self.initial_pose, self.step_size_s,
                                   self.physical_parameters)
        self._last_command_time_s = 0.0
        # The lockstep client whose command is in force (None: an unsynchronised one is).
        self._commanding_client = None

        self._state_pub = create_quiet_publisher(self, String, 'p3dx_sim/state', LATCHED_QOS)
        self._config_pub = create_quiet_publisher(self, String, 'p3dx_sim/config', LATCHED_QOS)
        self._config_pub.publish(String(data=json.dumps(self.config())))
        self._samples = SamplePublisher(
            self, self.physics, self.frames,
            p3dx_model(self.geometry, self.physical_parameters, self.frames.base_frame),
            self.step_size_s, self.vrep_compat)
        self._subscribe_cmd_vel()
        self.create_subscription(Float64MultiArray, 'wheel_cmd', self._on_wheel_cmd, STREAM_QOS)
        if self.vrep_compat:
            self.create_subscription(Float32MultiArray, '/motorsVel', self._on_motors_vel,
                                     STREAM_QOS)
        self.create_service(Trigger, 'p3dx_sim/start', self._on_start)
        self.create_service(Trigger, 'p3dx_sim/pause', self._on_pause)
        self.create_service(Trigger, 'p3dx_sim/stop', self._on_stop)
        self.create_service(Trigger, 'p3dx_sim/reset', self._on_reset)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._steady_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._timer = None
        self._stopped_report_pending = False
        self._lockstep_members = set()
        self._lockstep = LockstepServer(
            self, self.lockstep_timeout_s, self.identity['sim_id'],
            on_command=self._on_lockstep_command,
            on_release=self._on_lockstep_release, on_resend=self._on_lockstep_resend,
            on_roster=self._on_lockstep_roster)
        self._waiting_for_clients = self.autostart and self.wait_for_clients > 0
        self.state = PAUSED
        self._samples.publish_clock()
        self._samples.publish_sample()
        if self.autostart and not self._waiting_for_clients:
            self._set_state(RUNNING)
        else:
            self._state_pub.publish(String(data=PAUSED))
        self._clock_guard.start(self._refuse_to_run)
        waiting = (f', waiting for {self.wait_for_clients} lockstep client(s)'
                   if self._waiting_for_clients else '')
        self.get_logger().info(
            f'P3-DX simulator {self.state}{waiting}: motor_model {self.motor_model}, '
            f'step {self.step_size_s * 1e3:g} ms, '
            f'publish {self.publish_rate_hz:g} Hz, real_time_factor '
            f'{self.real_time_factor:g}, initial_pose {list(self.initial_pose)}')

    # ------------------------------------------------------------------ parameters

    def config(self):
        """
        Return what a run's results should say about the simulator (JSON-ready).

        Which simulator it is (``sim_id``, ``started_unix_s``: the clients of a launch check
        the first, ``clock_guard`` compares the second), the motor model, the physics step,
        the odom rate, the geometry and every physical parameter in SI units (``null``: no
        ramp).
        """
        parameters = {}
        for field in fields(self.physical_parameters):
            value = getattr(self.physical_parameters, field.name)
            parameters[field.name] = None if math.isinf(value) else value
        return {
            **self.identity,
            'motor_model': self.motor_model, 'step_size_s': self.step_size_s,
            'publish_rate_hz': self.publish_rate_hz,
            'wheel_radius_m': self.geometry.wheel_radius_m,
            'wheel_separation_m': self.geometry.wheel_separation_m,
            'max_wheel_speed_rad_s': self.geometry.max_wheel_speed_rad_s,
            'cmd_vel_stamped': self.cmd_vel_stamped,
            'physical_parameters': parameters,
        }

    def _subscribe_cmd_vel(self):
        """Subscribe ``cmd_vel``: Twist, or TwistStamped (``cmd_vel_stamped``) as diff_drive."""
        command_type = TwistStamped if self.cmd_vel_stamped else Twist
        try:
            self.create_subscription(command_type, 'cmd_vel', self._on_cmd_vel, STREAM_QOS)
        except rclpy_implementation.RCLError as error:
            # DDS keeps one type per topic in a process: p3dx_demo's own teleop_keyboard or
            # go_to_pose publish Twist there.
            other = 'Twist' if self.cmd_vel_stamped else 'TwistStamped'
            raise InputError(
                f'parameter cmd_vel_stamped {str(self.cmd_vel_stamped).lower()}: this process '
                f'already has cmd_vel as geometry_msgs/{other} ({str(error).splitlines()[0]}); '
                'run the simulator in a process of its own, or give teleop_keyboard the same '
                'stamped') from None

    def _on_set_parameters(self, parameters):
        # The others are read once, at start: declared read-only, rclpy refuses them.
        for parameter in parameters:
            if parameter.name not in LIVE_PARAMETERS:
                continue
            value = parameter.value
            if not isinstance(value, (int, float)) or isinstance(value, bool) \
                    or not math.isfinite(value) or value < 0.0:
                return SetParametersResult(successful=False,
                                           reason=f'{parameter.name} must be a number >= 0')
        for parameter in parameters:
            if parameter.name == 'real_time_factor':
                self.real_time_factor = float(parameter.value)
                self._restart_stepping()
            elif parameter.name == 'cmd_timeout':
                self.cmd_timeout_s = float(parameter.value)
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------------ stepping
    @property
    def sim_time_s(self):
        """Return the simulation time [s]."""
        return self.physics.time_s

    def _restart_stepping(self):
        """
        (Re)start the stepping for the current state and real_time_factor.

        Paced runs (real_time_factor > 0) step on a steady timer, one physics step of wall
        time apart (at least 1 ms), and anchor the pacing at now: each tick steps up to the
        anchored target, so timer jitter never accumulates into drift. Unpaced runs (0) step
        on a zero-period steady timer, one chunk per call, so that every subscription and
        service of the executor is served between two chunks; the timer is cancelled while
        lockstep clients owe an answer and reset when they have all answered. Either way
        a chunk ends at the next publish instant when lockstep clients must answer it.
        """
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
        if self.state != RUNNING or self.refusal is not None:
            return
        self._anchor_wall_s = time.monotonic()
        self._anchor_steps = self.physics.step_count
        period_s = 0.0
        if self.real_time_factor > 0.0:
            period_s = max(self.step_size_s / self.real_time_factor, MIN_PACED_TIMER_PERIOD_S)
        self._timer = self.create_timer(period_s, self._on_step_timer, clock=self._steady_clock)
        if self._lockstep.blocking and not period_s:
            self._timer.cancel()

    def _on_step_timer(self):
        self._advance_chunk()
        if self._lockstep.blocking and self.real_time_factor == 0.0:
            self._timer.cancel()

    def _advance_chunk(self):
        """Step up to the next publish instant (unpaced) or the wall-clock target (paced)."""
        if self.state != RUNNING or self._lockstep.blocking:
            return
        physics = self.physics
        # Unpaced: step to the next publish instant, never further in one callback.
        steps = self.steps_per_publish - physics.step_count % self.steps_per_publish
        if self.real_time_factor > 0.0:
            elapsed = time.monotonic() - self._anchor_wall_s
            target = self._anchor_steps + int(
                elapsed * self.real_time_factor / self.step_size_s + 1e-9)
            behind = target - physics.step_count
            if behind * self.step_size_s > MAX_BACKLOG_S * self.real_time_factor:
                self.get_logger().warning(
                    'cannot keep up with real_time_factor '
                    f'{self.real_time_factor:g}; dropping the backlog',
                    throttle_duration_sec=WARNING_THROTTLE_S)
                self._anchor_wall_s = time.monotonic()
                self._anchor_steps = physics.step_count
                behind = 0
            # Paced: catch up with the wall clock (a late or missed tick is made good).
            steps = min(behind, MAX_PACED_STEPS_PER_TICK)
        for _ in range(steps):
            self._check_command_timeout()
            physics.step()
            self._samples.publish_clock()
            if physics.step_count % self.steps_per_publish == 0 and self._publish_sample():
                return

    def _publish_sample(self):
        """Publish the state topics; return whether lockstep clients must answer first."""
        self._samples.publish_sample()
        return self.state == RUNNING and self._lockstep.await_sample(
            self._samples.odom_msg.header.stamp)

    # ------------------------------------------------------------------ lockstep
    def _on_lockstep_command(self, wheels, client):
        if self._apply_wheel_command(wheels, f'lockstep command of {client}'):
            self._commanding_client = client

    def _on_lockstep_release(self):
        if self.state == STOPPED and self._stopped_report_pending:
            self._stopped_report_pending = False
            self._state_pub.publish(String(data=STOPPED))
        elif self.state == RUNNING:
            # Unpaced, step at once rather than one executor round later.
            self._on_step_timer()
            if not self._lockstep.blocking and self._timer.is_canceled():
                self._timer.reset()

    def _on_lockstep_resend(self):
        self._samples.resend_sample()

    def _on_lockstep_roster(self):
        commanding = self._commanding_client
        if commanding is not None and commanding not in self._lockstep.roster.members:
            # Its command held until its next answer, and none will come.
            self._commanding_client = None
            if self.physics.wheel_targets != (0.0, 0.0):
                self.physics.set_wheel_targets(0.0, 0.0)
                self.get_logger().info(f'lockstep: {commanding}, whose command was in force, '
                                       'is gone: wheels stopped')
        members = set(self._lockstep.roster.members)
        joined, self._lockstep_members = members - self._lockstep_members, members
        if joined and self.state == STOPPED:
            # Stopped before this client was there (a goal reached at the first sample,
            # before the recorder had joined or known this simulator): the run's last
            # sample again, so that it is recorded; a repeat replaces, for the others.
            self._samples.resend_sample()
        if self._waiting_for_clients and len(self._lockstep.roster) >= self.wait_for_clients:
            self._waiting_for_clients = False
            self.get_logger().info(
                f'{len(self._lockstep.roster)} lockstep client(s) '
                f'({", ".join(self._lockstep.roster.members)}): running')
            self._set_state(RUNNING)

    def _check_command_timeout(self):
        # A lockstep client's command holds until its next answer: the simulator waits for
        # it. cmd_timeout guards the unsynchronised sources (teleop, ros2 topic pub).
        if self.cmd_timeout_s <= 0.0 or self.physics.wheel_targets == (0.0, 0.0) \
                or self._commanding_client is not None:
            return
        if self.sim_time_s - self._last_command_time_s > self.cmd_timeout_s + 1e-9:
            self.physics.set_wheel_targets(0.0, 0.0)
            self.get_logger().info(
                f'no command for {self.cmd_timeout_s:g} s of sim time: wheels stopped',
                throttle_duration_sec=WARNING_THROTTLE_S)

    def _set_state(self, state):
        """
        Enter ``state`` and report it on ``p3dx_sim/state``.

        Entering ``running`` waits for the lockstep clients' answers to the current sample,
        sent again for them: whoever joined while the simulator was paused starts from it.
        ``stopped`` is reported only once every lockstep client has answered the last
        sample (or left, or was dropped), so that a recorder that sees ``stopped`` has
        every sample of the run.
        """
        self.state = state
        if self._stopped_report_pending and state != STOPPED:
            self._stopped_report_pending = False
            self._state_pub.publish(String(data=STOPPED))
        if state == STOPPED and self._lockstep.blocking:
            self._stopped_report_pending = True
        else:
            self._state_pub.publish(String(data=state))
        if state == RUNNING:
            self._waiting_for_clients = False
            if self._lockstep.await_sample(self._samples.odom_msg.header.stamp):
                self._samples.resend_sample()
        self._restart_stepping()

    # ------------------------------------------------------------------ commands
    def _apply_wheel_command(self, wheels, source):
        """Set the wheel targets (WheelSpeeds [rad/s]) from ``source``; return if taken."""
        try:
            self.physics.set_wheel_targets(wheels.left, wheels.right)
        except (TypeError, ValueError):
            self.get_logger().warning(
                f'dropped a {source} command with non-finite values: left={wheels.left!r}, '
                f'right={wheels.right!r}', throttle_duration_sec=WARNING_THROTTLE_S)
            return False
        self._last_command_time_s = self.sim_time_s
        self._commanding_client = None
        return True

    def _on_cmd_vel(self, msg):
        twist = msg.twist if self.cmd_vel_stamped else msg
        linear, angular = twist.linear.x, twist.angular.z
        if not (math.isfinite(linear) and math.isfinite(angular)):
            self.get_logger().warning(
                f'dropped a cmd_vel with non-finite values: linear.x={linear!r}, '
                f'angular.z={angular!r}', throttle_duration_sec=WARNING_THROTTLE_S)
            return
        self._apply_wheel_command(self.kinematics.wheel_speeds_from_twist(linear, angular),
                                  'cmd_vel')

    def _wheel_pair(self, msg, topic):
        if len(msg.data) != 2:
            self.get_logger().warning(
                f'dropped a {topic} command of length {len(msg.data)}: expected 2 values '
                '[left, right] in rad/s', throttle_duration_sec=WARNING_THROTTLE_S)
            return
        self._apply_wheel_command(WheelSpeeds(*msg.data), topic)

    def _on_wheel_cmd(self, msg):
        self._wheel_pair(msg, 'wheel_cmd')

    def _on_motors_vel(self, msg):
        self._wheel_pair(msg, '/motorsVel')

    # ------------------------------------------------------------------ services
    def _on_start(self, request, response):
        response.success = True
        if self.state == RUNNING:
            response.message = 'already running'
        elif self.state == PAUSED:
            self._set_state(RUNNING)
            response.message = 'resumed'
        else:
            self._reset_run()
            self._set_state(RUNNING)
            response.message = 'new run from initial_pose at time 0'
        return response

    def _on_pause(self, request, response):
        if self.state == STOPPED:
            response.success, response.message = False, 'stopped: call start for a new run'
            return response
        response.success = True
        response.message = 'already paused' if self.state == PAUSED else 'paused'
        if self.state == RUNNING:
            self._set_state(PAUSED)
        return response

    def _on_stop(self, request, response):
        response.success = True
        response.message = self.stop_run()
        return response

    def stop_run(self):
        """
        End the run as the ``p3dx_sim/stop`` service does; return what happened, in words.

        For an owner in the same process and executor thread (p3dx_demo): the wheel set
        points go to zero and the state to ``stopped``, which makes path_plotter save.
        """
        self.physics.set_wheel_targets(0.0, 0.0)
        # Stopped before its clients were all there (a goal reached at the start): it does
        # not start by itself when the last of them joins.
        self._waiting_for_clients = False
        if self.state == STOPPED:
            return 'already stopped'
        self._set_state(STOPPED)
        return 'stopped'

    def _on_reset(self, request, response):
        self._reset_run()
        self._restart_stepping()
        response.success, response.message = True, f'reset to {self.initial_pose} at time 0'
        return response

    def _reset_run(self):
        self._lockstep.cancel()
        self.physics.reset()
        self._last_command_time_s = 0.0
        self._commanding_client = None
        self._samples.publish_clock()
        self._publish_sample()

    def _refuse_to_run(self, message):
        """Stop stepping for good: another simulator runs on this ROS domain (clock_guard)."""
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
        self.state = STOPPED
        self.refusal = InputError(message)

    def shutdown(self):
        """Zero the wheel set points (called by run_node before the node is destroyed)."""
        self.physics.set_wheel_targets(0.0, 0.0)

    def destroy_node(self):
        """Destroy the node and give its ROS domain back to the next simulator."""
        if self._clock_guard is not None:
            self._clock_guard.release()
        super().destroy_node()


def main(args=None):
    """
    Run the simulator node; return the process exit code.

    SIGINT, SIGTERM and SIGHUP end it within ``SPIN_SLICE_S`` whatever its state (run_node
    spins in slices), with the wheels' set points zeroed.
    """
    return run_node(lambda _args: SimulatorNode(), 'simulator', args)


if __name__ == '__main__':
    raise SystemExit(main())
