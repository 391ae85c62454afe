"""
Lockstep: the simulator steps past a state only when every synchronised client answered it.

This is the synchronous mode of the simulators the course could have used (CoppeliaSim's
synchronous mode, Gazebo's lockstep, CARLA's synchronous mode), spoken with standard
messages. Topics, relative to the simulator's namespace:

``p3dx_sim/lockstep/membership`` (std_msgs/String, reliable, transient local)
    A client says ``join <id> [<sim_id>]`` when it starts and ``leave <id>`` when its task is
    done; ``<id>`` is its node's fully qualified name. Transient local: a simulator started
    after the client still learns of it. A client given a ``sim_id`` (``ros.sim_identity``:
    the launch files, p3dx_demo) joins once that simulator's config has come, naming it; a
    simulator of another ``sim_id`` ignores that client, its answers too.
``p3dx_sim/lockstep/answer`` (sensor_msgs/JointState, reliable)
    A client's answer to the odom sample of sim time t: ``header.stamp`` = t (the stamp of
    that odom message), ``header.frame_id`` = ``<id>`` (a JointState has no frame, so the
    field names the client). A controller adds its wheel command, ``name`` =
    ``[left_wheel_joint, right_wheel_joint]`` and ``velocity`` = [left, right] rad/s, which
    acts from t on: no added period of latency. A recorder sends the stamp alone (a receipt).

The simulator (``LockstepServer``): after it publishes the odom sample of time t, it takes no
step until every member has answered t. An answer from an unknown id is a join too. A
command holds until the same client's next answer (the simulator's ``cmd_timeout`` is for
unsynchronised commands), and ends when that client leaves or is dropped. While
it waits it publishes the sample again every ``RESEND_PERIOD_S`` of wall time, so that a
client whose subscription was matched late still gets it; clients answer repeats again and
ignore them otherwise. A member that has not answered within ``lockstep_timeout`` of wall
time is dropped with one warning line and the run goes on (its next answer brings it back).
A run therefore depends only on its inputs: the commands act at the same sim times whatever
the process layout, the machine's load or ``real_time_factor``.

Unsynchronised commands (``cmd_vel``, ``wheel_cmd``: teleop, ``ros2 topic pub``) keep
working beside it; one robot should have at most one lockstep controller.
"""

import time

from p3dx_kinematics.kinematics.wheel_model import WHEEL_JOINTS, WheelSpeeds
from p3dx_kinematics.ros.qos import LATCHED_QOS, LOCKSTEP_ANSWER_HISTORY_QOS, \
    LOCKSTEP_ANSWER_QOS, LOCKSTEP_MEMBERSHIP_READER_QOS
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from sensor_msgs.msg import JointState
from std_msgs.msg import String

MEMBERSHIP_TOPIC = 'p3dx_sim/lockstep/membership'
ANSWER_TOPIC = 'p3dx_sim/lockstep/answer'
JOIN, LEAVE = 'join', 'leave'
DEFAULT_TIMEOUT_S = 5.0
"""Default ``lockstep_timeout``: wall-clock wait [s] for a member before it is dropped."""
RESEND_PERIOD_S = 0.2
"""Wall-clock period [s] at which a waiting simulator publishes the awaited sample again."""
CHECK_PERIOD_S = 0.05
"""Wall-clock period [s] of the simulator's check for late members."""


def stamp_to_nanoseconds(stamp):
    """Return a builtin_interfaces Time as integer nanoseconds (exact, unlike float s)."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class LockstepRoster:
    """
    Who takes part, and who still owes an answer for the awaited sample (no ROS inside).

    Stamps are integer nanoseconds of sim time. A member that left is ignored until it
    joins again: an answer it sent before leaving may still be on its way.
    """

    def __init__(self):
        """Start with no members and no awaited sample."""
        self._last_answer_ns = {}
        self._left = set()
        self.awaited_ns = None

    def __len__(self):
        """Return the number of members."""
        return len(self._last_answer_ns)

    @property
    def members(self):
        """Return the member ids, sorted."""
        return sorted(self._last_answer_ns)

    def join(self, client):
        """Add ``client``; return whether it is new."""
        self._left.discard(client)
        if client in self._last_answer_ns:
            return False
        self._last_answer_ns[client] = None
        return True

    def leave(self, client):
        """Remove ``client`` for good (until it joins again); return whether it was a member."""
        self._left.add(client)
        was_member = client in self._last_answer_ns
        self._last_answer_ns.pop(client, None)
        return was_member

    def drop(self, clients):
        """Remove ``clients`` that did not answer in time (their next answer rejoins them)."""
        for client in clients:
            self._last_answer_ns.pop(client, None)

    def answer(self, client, stamp_ns):
        """
        Record that ``client`` answered the sample of ``stamp_ns``.

        Returns ``'ignored'`` (the client left), ``'joined'`` (its first answer) or
        ``'answered'``.
        """
        if client in self._left:
            return 'ignored'
        joined = self.join(client)
        self._last_answer_ns[client] = stamp_ns
        return 'joined' if joined else 'answered'

    def await_sample(self, stamp_ns):
        """Wait for every member's answer to the sample of ``stamp_ns``."""
        self.awaited_ns = stamp_ns

    def owing(self):
        """Return the ids of the members that have not answered the awaited sample."""
        if self.awaited_ns is None:
            return []
        return sorted(client for client, last in self._last_answer_ns.items()
                      if last != self.awaited_ns)


class LockstepServer:
    """
    The simulator's side: the roster, the wait for answers, the timeout and the resends.

    ``on_command(wheels, client)`` applies a command (WheelSpeeds) carried by an answer;
    ``on_release()`` is called when the awaited sample has every answer (or the late members
    were dropped); ``on_resend()`` publishes the awaited sample again; ``on_roster()`` is
    called when a client joins or leaves.
    """

    def __init__(self, node, timeout_s, sim_id, on_command, on_release, on_resend, on_roster):
        """Subscribe to the lockstep topics of ``node`` (simulator ``sim_id``), start the check."""
        self._node = node
        self.timeout_s = float(timeout_s)
        self.sim_id = sim_id
        self._foreign = set()
        self._on_command = on_command
        self._on_release = on_release
        self._on_resend = on_resend
        self._on_roster = on_roster
        self.roster = LockstepRoster()
        self._waiting_since = None
        self._last_send = None
        self._check_timer = None
        # No middleware event handlers (rclpy's default two per reader are waitables that
        # every executor round looks at): a client's writer of incompatible QoS or type is
        # warned on its own side.
        quiet = SubscriptionEventCallbacks(use_default_callbacks=False)
        node.create_subscription(String, MEMBERSHIP_TOPIC, self._on_membership,
                                 LOCKSTEP_MEMBERSHIP_READER_QOS, event_callbacks=quiet)
        node.create_subscription(JointState, ANSWER_TOPIC, self._on_answer, LOCKSTEP_ANSWER_QOS,
                                 event_callbacks=quiet)

    @property
    def blocking(self):
        """Return whether a member still owes an answer for the awaited sample."""
        return self._waiting_since is not None

    def await_sample(self, stamp):
        """
        Wait for every member's answer to the sample stamped ``stamp`` (just published).

        Returns whether the simulator must wait (False: nobody owes an answer).
        """
        self.roster.await_sample(stamp_to_nanoseconds(stamp))
        if not self.roster.owing():
            self._waiting_since = None
            return False
        self._waiting_since = self._last_send = time.monotonic()
        if self._check_timer is None:
            # Made at the first wait: without lockstep clients the simulator's executor has
            # no timer more to look at in every round (each physics step at
            # real_time_factor 0).
            self._check_timer = self._node.create_timer(
                CHECK_PERIOD_S, self._on_check, clock=Clock(clock_type=ClockType.STEADY_TIME))
        return True

    def cancel(self):
        """Stop waiting for the awaited sample (the simulator was reset or restarted)."""
        self.roster.await_sample(None)
        self._waiting_since = None

    def _on_membership(self, msg):
        words = msg.data.split(' ')
        word, client = words[0], (words[1] if len(words) > 1 else '')
        if not client or word not in (JOIN, LEAVE) or len(words) > (3 if word == JOIN else 2):
            self._node.get_logger().warning(
                f'{MEMBERSHIP_TOPIC}: expected "join <id> [<sim_id>]" or "leave <id>", got '
                f'{msg.data[:80]!r}', throttle_duration_sec=2.0)
            return
        if word == JOIN and len(words) == 3 and words[2] != self.sim_id:
            if client not in self._foreign:
                self._foreign.add(client)
                self._node.get_logger().info(
                    f'lockstep: {client} works with another simulator (sim_id {words[2]}): '
                    'not waited for')
            return
        if client in self._foreign:
            return
        if word == JOIN:
            if self.roster.join(client):
                self._node.get_logger().info(f'lockstep: {client} joined')
                self._on_roster()
        else:
            self.roster.leave(client)
            self._node.get_logger().info(f'lockstep: {client} left')
            self._on_roster()
            self._release_if_answered()

    def _on_answer(self, msg):
        client = msg.header.frame_id
        if client in self._foreign:
            return
        outcome = self.roster.answer(client, stamp_to_nanoseconds(msg.header.stamp))
        if outcome == 'ignored':
            return
        if outcome == 'joined':
            self._node.get_logger().info(f'lockstep: {client} joined')
            self._on_roster()
        if len(msg.velocity):
            if tuple(msg.name) != WHEEL_JOINTS or len(msg.velocity) != 2:
                self._node.get_logger().warning(
                    f'lockstep answer of {client}: a command needs name {list(WHEEL_JOINTS)} '
                    f'and two velocities [rad/s], got {list(msg.name)} / '
                    f'{list(msg.velocity)}; command ignored', throttle_duration_sec=2.0)
            else:
                self._on_command(WheelSpeeds(*msg.velocity), client)
        self._release_if_answered()

    def _release_if_answered(self):
        if self._waiting_since is not None and not self.roster.owing():
            self._waiting_since = None
            self._on_release()

    def _on_check(self):
        if self._waiting_since is None:
            return
        now = time.monotonic()
        if now - self._waiting_since > self.timeout_s:
            late = self.roster.owing()
            self.roster.drop(late)
            awaited_s = self.roster.awaited_ns * 1e-9
            self._node.get_logger().warning(
                f'lockstep: no answer for sim time {awaited_s:.3f} s from '
                f'{", ".join(late)} within lockstep_timeout {self.timeout_s:g} s of wall '
                'time: dropped, the run goes on')
            self._on_roster()
            self._release_if_answered()
        elif now - self._last_send > RESEND_PERIOD_S:
            self._last_send = now
            self._on_resend()


class LockstepClient:
    """
    A client's side: join at start, answer every odom sample, leave when done.

    With ``enabled`` false every call does nothing (the node runs unsynchronised).
    """

    def __init__(self, node, enabled=True, identity=None):
        """
        Create the lockstep publishers of ``node`` and join.

        With ``identity`` (a ``ros.sim_identity.SimulatorIdentity``) that expects a
        ``sim_id``, the join waits for that simulator's config and names it.
        """
        self.enabled = bool(enabled)
        self.client_id = node.get_fully_qualified_name()
        self._joined = False
        self._left = False
        if not self.enabled:
            return
        self._membership = node.create_publisher(String, MEMBERSHIP_TOPIC, LATCHED_QOS)
        self._answers = node.create_publisher(JointState, ANSWER_TOPIC,
                                              LOCKSTEP_ANSWER_HISTORY_QOS)
        self._answer = JointState()
        self._answer.header.frame_id = self.client_id
        if identity is None or not identity.expected:
            self._join()
        else:
            identity.when_known(self._join)

    def _join(self, sim_id=None):
        if self._left:
            return
        self._membership.publish(String(data=f'{JOIN} {self.client_id}'
                                        + (f' {sim_id}' if sim_id else '')))
        self._joined = True

    def answer(self, stamp, wheel_speeds_rad_s=None):
        """
        Answer the odom sample stamped ``stamp`` (a builtin_interfaces Time).

        ``wheel_speeds_rad_s`` is the command (WheelSpeeds [rad/s]) that acts from that
        sim time on; None sends a receipt only.
        """
        if not self._joined:
            return
        answer = self._answer
        answer.header.stamp = stamp
        if wheel_speeds_rad_s is None:
            answer.name, answer.velocity = [], []
        else:
            answer.name = list(WHEEL_JOINTS)
            answer.velocity = [float(wheel_speeds_rad_s.left), float(wheel_speeds_rad_s.right)]
        self._answers.publish(answer)

    def leave(self):
        """Tell the simulator not to wait for this client any more (idempotent)."""
        self._left = True
        if not self._joined:
            return
        self._joined = False
        self._membership.publish(String(data=f'{LEAVE} {self.client_id}'))
