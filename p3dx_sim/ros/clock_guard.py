"""
One simulator per ROS domain: a second one that finds the first stops with exit code 2.

``/clock`` is global: two simulators on one ROS domain, namespaced or not, both publish it,
so every node on sim time sees time jump back and forth (measured: 87 times in 4 s), and
two in one namespace also mix their ``odom``. A simulator therefore looks, through the ROS
graph, for another publisher of ``/clock`` and for another node named ``p3dx_sim`` in its
namespace: at start-up, and then every ``POLL_PERIOD_S`` for ``WINDOW_S`` seconds of wall
time. Discovery is not instant: a process that starts next to a running simulator saw its
``/clock`` publisher after 0 to 2.7 s on a loaded 2-core machine (DDS participant
announcements), so a start-up wait short enough not to be a nuisance would miss it. The
window is the other half of the rule: a simulator that sees another one within ``WINDOW_S``
of its own start is the newcomer (or they started together) and stops; one that has run
longer knows that the other is the newcomer, which stops by itself, and goes on.

Several robots: one ``ROS_DOMAIN_ID`` per simulator (docs/simulator.md).
"""

import time

from p3dx_kinematics.errors import InputError
from rclpy.clock import Clock, ClockType

CLOCK_TOPIC = '/clock'
SIMULATOR_NODE_NAME = 'p3dx_sim'
WINDOW_S = 5.0
"""Wall-clock time [s] after its start during which a simulator looks for another one."""
POLL_PERIOD_S = 0.1
"""Wall-clock period [s] of the look at the ROS graph (a local query, microseconds)."""
NAME_WAIT_S = 1.0
"""Longest wait [s] for the name of a /clock publisher found before its name is known."""
UNKNOWN_NAME = '_NODE_NAME_UNKNOWN_'
UNNAMED_PUBLISHERS = 'not yet known by name'


def other_simulators(node, own_clock_publisher=False):
    """
    Return descriptions of the other simulators ``node`` (a simulator) can see; [] if none.

    Another ``/clock`` publisher counts (by node name when discovery has it), and so does
    another node named ``p3dx_sim`` in the node's own namespace. ``own_clock_publisher``
    says whether ``node`` itself already publishes ``/clock``.
    """
    own = (node.get_namespace(), node.get_name())
    publishers = [(info.node_namespace, info.node_name)
                  for info in node.get_publishers_info_by_topic(CLOCK_TOPIC)]
    if own_clock_publisher and own in publishers:
        publishers.remove(own)
    found = [f'{_full_name(*where)} publishes {CLOCK_TOPIC}'
             for where in sorted(set(publishers)) if where[1] != UNKNOWN_NAME]
    unnamed = sum(where[1] == UNKNOWN_NAME for where in publishers)
    if unnamed:
        found.append(f'{unnamed} node(s) {UNNAMED_PUBLISHERS} publish {CLOCK_TOPIC}')
    # The graph lists every node, this one too: a twin of this simulator shows as a repeat.
    twins = node.get_node_names_and_namespaces().count(own[::-1]) - 1
    if twins > 0 and own not in publishers:
        found.append(f'another {_full_name(*own)} runs')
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


class ClockGuard:
    """
    Watch the ROS graph for another simulator during a simulator's first ``WINDOW_S``.

    ``check_at_start()`` raises InputError at once when another one is known already;
    ``start(on_found)`` then polls on a steady timer and calls ``on_found(message)`` once if
    one shows up within the window.
    """

    def __init__(self, node):
        """Guard ``node`` (the simulator node)."""
        self._node = node
        self._steady_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._started_at = self._steady_clock.now()
        self._timer = None
        self._on_found = None
        self._unnamed_since = None

    def check_at_start(self):
        """Raise InputError if another simulator is already known (call before /clock)."""
        found = other_simulators(self._node)
        deadline = time.monotonic() + NAME_WAIT_S
        # Discovery gives a publisher before its node's name: wait a moment for the name.
        while found and _only_unnamed(found) and time.monotonic() < deadline:
            time.sleep(POLL_PERIOD_S)
            found = other_simulators(self._node)
        if found:
            raise InputError(refusal_message(self._node, found))

    def start(self, on_found):
        """Poll the graph until ``WINDOW_S`` after the guard was made (own /clock exists)."""
        self._on_found = on_found
        self._timer = self._node.create_timer(POLL_PERIOD_S, self._poll,
                                              clock=self._steady_clock)

    def _poll(self):
        now = self._steady_clock.now()
        elapsed_s = (now - self._started_at).nanoseconds * 1e-9
        found = other_simulators(self._node, own_clock_publisher=True)
        if found and _only_unnamed(found):
            # Found: refuse once the name is known, or NAME_WAIT_S later without it.
            if self._unnamed_since is None:
                self._unnamed_since = now
            if (now - self._unnamed_since).nanoseconds * 1e-9 < NAME_WAIT_S:
                return
        if found or elapsed_s >= WINDOW_S:
            self._timer.cancel()
            self._node.destroy_timer(self._timer)
            self._timer = None
        if found:
            self._on_found(refusal_message(self._node, found))


def _only_unnamed(found):
    return all(UNNAMED_PUBLISHERS in entry for entry in found)
