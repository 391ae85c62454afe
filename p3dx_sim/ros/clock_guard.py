"""
One simulator per ROS domain: the newcomer stops with exit code 2, the running one goes on.

``/clock`` is global: two simulators on one ROS domain, namespaced or not, both publish it,
so every node on sim time sees time jump back and forth (measured: 87 times in 4 s), and
two in one namespace also mix their ``odom``. So a simulator decides, before it publishes
anything and before any client can join it, whether it is alone:

- **On this machine** at once, whatever DDS discovery does: every simulator holds the
  domain's lock file (``domain_lock``), and a second one finds it held.
- **On other hosts** through the ROS graph: another publisher of ``/clock``, or another
  node named ``p3dx_sim`` in its namespace, that discovery already shows.

Discovery is not instant (0 to 2.7 s measured on a loaded 2-core machine, DDS participant
announcements), so for ``WINDOW_S`` after its start a simulator goes on watching the graph
for another simulator from elsewhere. Which one stops is then decided by age, never by who
saw whom first: each simulator's ``p3dx_sim/config`` says when it started
(``started_unix_s``) and who it is (``sim_id``); the younger one stops, the older one warns
once and goes on. A ``/clock`` publisher that says nothing of its age (``ros2 bag play
--clock``) and appears after the start gets a warning only: the running simulator never
stops for a newcomer.

Several robots: one ``ROS_DOMAIN_ID`` per simulator (docs/simulator.md).
"""

import json
import os
import secrets
import time

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.ros.qos import LATCHED_QOS
from p3dx_sim.ros.domain_lock import DomainLock
from rclpy.clock import Clock, ClockType
from std_msgs.msg import String

CLOCK_TOPIC = '/clock'
SIMULATOR_NODE_NAME = 'p3dx_sim'
CONFIG_TOPIC = 'p3dx_sim/config'
WINDOW_S = 5.0
"""Wall-clock time [s] after its start during which a simulator watches the graph."""
POLL_PERIOD_S = 0.1
"""Wall-clock period [s] of the look at the ROS graph (a local query, microseconds)."""
NAME_WAIT_S = 1.0
"""Longest wait [s] for the name of a /clock publisher found before its name is known."""
UNKNOWN_NAME = '_NODE_NAME_UNKNOWN_'
UNNAMED_PUBLISHERS = 'not yet known by name'


def simulator_identity(sim_id=''):
    """
    Return a new simulator's identity for its ``p3dx_sim/config``: ``sim_id`` and start.

    ``sim_id`` is the one given (the launch files and p3dx_demo give one), else random;
    ``started_unix_s`` is the wall-clock start [s since 1970], which decides who is older.
    """
    return {'sim_id': sim_id or secrets.token_hex(4), 'started_unix_s': time.time()}


def other_simulators(node, own_clock_publisher=False):
    """
    Return ``{(namespace, name): description}`` of the other simulators ``node`` can see.

    Another ``/clock`` publisher counts (by node name when discovery has it; the key of
    the unnamed ones is ``(None, None)``), and so does another node named ``p3dx_sim``
    in the node's own namespace. ``own_clock_publisher`` says whether ``node`` itself
    already publishes ``/clock``.
    """
    own = (node.get_namespace(), node.get_name())
    publishers = [(info.node_namespace, info.node_name)
                  for info in node.get_publishers_info_by_topic(CLOCK_TOPIC)]
    if own_clock_publisher and own in publishers:
        publishers.remove(own)
    found = {where: f'{_full_name(*where)} publishes {CLOCK_TOPIC}'
             for where in sorted(set(publishers)) if where[1] != UNKNOWN_NAME}
    unnamed = sum(where[1] == UNKNOWN_NAME for where in publishers)
    if unnamed:
        found[(None, None)] = f'{unnamed} node(s) {UNNAMED_PUBLISHERS} publish {CLOCK_TOPIC}'
    # The graph lists every node, this one too: a twin of this simulator shows as a repeat.
    twins = node.get_node_names_and_namespaces().count(own[::-1]) - 1
    if twins > 0 and own not in publishers:
        found[own] = f'another {_full_name(*own)} runs'
    return found


def _full_name(namespace, name):
    return f'{namespace.rstrip("/")}/{name}'


def refusal_message(node, found):
    """Return the one-line error of a simulator that found ``found`` (descriptions)."""
    domain = node.context.get_domain_id()
    return (f'another simulator on ROS_DOMAIN_ID {domain}: {"; ".join(found)}. This '
            f'simulator ({node.get_fully_qualified_name()}, namespace '
            f'{node.get_namespace()}) stops: one ROS domain hosts one simulator, /clock is '
            f'shared by every namespace. Stop the other one, or run each robot in a domain '
            f'of its own (ROS_DOMAIN_ID={domain + 1 if domain < 101 else 1} for this one, '
            f'with its nodes)')


def holder_description(holder):
    """Describe the simulator that holds this machine's domain lock (what it wrote)."""
    name = holder.get('node', 'a simulator that did not name itself')
    pid = f' (pid {holder["pid"]})' if 'pid' in holder else ''
    return f'{name}{pid} runs on this machine'


class ClockGuard:
    """
    Keep a simulator alone on its ROS domain (see the module docstring).

    ``check_at_start()`` raises InputError when another one is there already;
    ``start(on_found)`` then watches the graph on a steady timer and calls
    ``on_found(message)`` once if an older simulator shows up within the window.
    ``release()`` gives the domain back.
    """

    def __init__(self, node, identity):
        """Guard ``node`` (the simulator node); ``identity`` is its config's sim_id and start."""
        self._node = node
        self._identity = identity
        self._lock = DomainLock(node.context.get_domain_id())
        self._steady_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._started_at = self._steady_clock.now()
        self._timer = None
        self._on_found = None
        self._unnamed_since = None
        self._watched = {}

    def check_at_start(self):
        """Raise InputError if another simulator is there (call before any publisher)."""
        holder = self._lock.acquire({'node': self._node.get_fully_qualified_name(),
                                     'pid': os.getpid(), **self._identity})
        if holder is not None:
            raise InputError(refusal_message(self._node, [holder_description(holder)]))
        found = other_simulators(self._node)
        deadline = time.monotonic() + NAME_WAIT_S
        # Discovery gives a publisher before its node's name: wait a moment for the name.
        while found and set(found) == {(None, None)} and time.monotonic() < deadline:
            time.sleep(POLL_PERIOD_S)
            found = other_simulators(self._node)
        if found:
            self.release()
            raise InputError(refusal_message(self._node, list(found.values())))

    def release(self):
        """Stop watching and give the domain back (the simulator is destroyed, or refused)."""
        self._lock.release()
        if self._timer is not None:
            self._node.destroy_timer(self._timer)
            self._timer = None
        for subscription in self._watched.values():
            if subscription is not None:
                self._node.destroy_subscription(subscription)
        self._watched = {}

    def start(self, on_found):
        """Watch the graph until ``WINDOW_S`` after the guard was made (own /clock exists)."""
        self._on_found = on_found
        self._timer = self._node.create_timer(POLL_PERIOD_S, self._poll,
                                              clock=self._steady_clock)

    def _poll(self):
        now = self._steady_clock.now()
        if (now - self._started_at).nanoseconds * 1e-9 >= WINDOW_S:
            # The configs of those found stay watched: one may still say it is older.
            self._node.destroy_timer(self._timer)
            self._timer = None
            return
        for where, description in other_simulators(self._node, own_clock_publisher=True).items():
            if where not in self._watched and where != (None, None):  # wait for its name
                self._watch(where, description)

    def _watch(self, where, description):
        namespace, name = where
        if name is None or name != SIMULATOR_NODE_NAME:
            # No age to compare with: this simulator, running, does not stop for it.
            self._watched[where] = None
            self._node.get_logger().warning(
                f'{description} on this ROS domain: nodes on sim time will see its clock '
                'too; stop it')
            return
        topic = f'{namespace.rstrip("/")}/{CONFIG_TOPIC}'
        self._watched[where] = self._node.create_subscription(
            String, topic, lambda msg: self._on_other_config(where, description, msg),
            LATCHED_QOS)

    def _on_other_config(self, where, description, msg):
        try:
            other = json.loads(msg.data)
            other_age = (float(other['started_unix_s']), str(other['sim_id']))
        except (ValueError, TypeError, KeyError):
            return
        own_age = (self._identity['started_unix_s'], self._identity['sim_id'])
        if other_age[1] == own_age[1] or self._on_found is None:
            return  # its own config (a twin shares the topic), or already decided
        if other_age < own_age:
            on_found, self._on_found = self._on_found, None
            self._lock.release()
            on_found(refusal_message(self._node, [f'{description}, started before this one']))
        else:
            self._node.get_logger().warning(
                f'{description} on this ROS domain, started after this simulator: it is the '
                'newcomer and stops by itself; this one goes on')
