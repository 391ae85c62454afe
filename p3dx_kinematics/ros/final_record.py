"""
The final ``scenario_info``, acknowledged: a scenario node exits once the recorder has it.

A scenario node (profile_follower, go_to_pose, teleop_keyboard) ends its run with a final
``scenario_info`` (``"final": true``). Under ``ros2 launch`` its exit ends the launch, which
sends path_plotter SIGINT at once, while that record and the last ``odom`` and
``ideal_odom`` samples, on topics of their own, may still be on their way: the run would be
saved without them. So every ``scenario_info`` of a node names its record (``"record"``:
the node's name and a random token) and the final one the sim time of the last
``ideal_odom`` sample the node published (``"end_s"``, null for none); path_plotter
publishes that name on ``scenario_info_ack`` (std_msgs/String, reliable, transient local)
once it holds the final record and every ``odom`` and ``ideal_odom`` sample up to
``end_s``. The node's process exits after that (``run_node`` spins it until then), after
``ACK_WAIT_S`` of wall time with one warning line when none answers, at once when the
recorder it saw leaves the graph (it has ended), or at a signal.

Whom it waits for. Under the package's launch files, which always start path_plotter, it
always waits. Started by hand it waits for a publisher of that topic that it has
discovered; one it has not discovered yet it looks for until ``DISCOVERY_WAIT_S`` after
its start (DDS discovery between processes takes seconds on a loaded machine, and a run can
be over sooner), then ends without one.

A run a signal ends. Its final record is published at the signal; a recorder that has not
got it yet would get it from the node's publisher (transient local), which goes with the
node's process: so a node started by hand waits for the acknowledgement of that record too,
with its robot stopped, until the third signal (``ros.signal_latch``). Under launch it does
not: launch signals every process of it, and path_plotter, ended by its own signal, records
the interruption itself.
A signal that reaches path_plotter after the acknowledgement saves the same, whole run.
"""

import math
import os
import secrets

from p3dx_kinematics.ros.launch_parent import LAUNCH_PID_VARIABLE
from p3dx_kinematics.ros.qos import LATCHED_QOS
from p3dx_kinematics.runs.recording import STAMP_TOLERANCE_S
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.task import Future
from std_msgs.msg import String

ACK_TOPIC = 'scenario_info_ack'
ACK_WAIT_S = 10.0
"""Longest wait [s, wall clock] of a scenario node for the recorder's acknowledgement."""
DISCOVERY_WAIT_S = 5.0
"""How long [s, wall clock] from its start a node started by hand looks for a recorder."""
POLL_PERIOD_S = 0.1
"""Period [s, wall clock] of the look at the graph while the node waits."""


class FinalRecord:
    """A scenario node's side: its record's name, and the wait for the acknowledgement."""

    def __init__(self, node, discovery_wait_s=DISCOVERY_WAIT_S):
        """
        Subscribe ``node`` to the acknowledgements; it looks ``discovery_wait_s`` for a recorder.

        Make it with the node: that wait [s, wall clock] counts from here.
        """
        self._node = node
        self.record_id = f'{node.get_fully_qualified_name()}#{secrets.token_hex(4)}'
        # The launch files start path_plotter with every scenario node.
        self._under_launch = LAUNCH_PID_VARIABLE in os.environ
        self._clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._looks_until = self._clock.now() + Duration(seconds=discovery_wait_s)
        self._acknowledgement = Future()
        self._waits_since = None
        self._recorder_seen = False
        self._timer = None
        node.create_subscription(String, ACK_TOPIC, self._on_ack, LATCHED_QOS)

    def acknowledgement(self, after_signal=False):
        """
        Return a Future that is done once the final record is acknowledged (result True).

        Done with False when no recorder answers (see the module docstring): after
        ``ACK_WAIT_S`` with a warning, once the recorder it saw is gone, when none is found,
        or at once after a signal under launch (``after_signal``: a signal ended the run).
        Call it once the final record is published; the caller spins the node until it is
        done (``ros.process.run_node``).
        """
        if self._acknowledgement.done() or self._timer is not None:
            return self._acknowledgement
        if after_signal and self._under_launch:
            self._finish(False)
            return self._acknowledgement
        self._waits_since = self._clock.now()
        self._timer = self._node.create_timer(POLL_PERIOD_S, self._look, clock=self._clock)
        self._look()
        return self._acknowledgement

    def _look(self):
        """Look at the graph and the time: end the wait without an acknowledgement, or not."""
        now = self._clock.now()
        if self._node.count_publishers(ACK_TOPIC) > 0:
            self._recorder_seen = True
        elif self._recorder_seen:
            self._finish(False)  # the recorder has ended
            return
        elif not self._under_launch and now >= self._looks_until:
            self._finish(False)  # none to wait for
            return
        if now - self._waits_since >= Duration(seconds=ACK_WAIT_S):
            self._node.get_logger().warning(
                f'no recorder acknowledged the final scenario_info within {ACK_WAIT_S:g} s '
                f'({ACK_TOPIC}): ending anyway; path_plotter may save the run without it')
            self._finish(False)

    def _on_ack(self, msg):
        if msg.data == self.record_id:
            self._finish(True)

    def _finish(self, acknowledged):
        if self._timer is not None:
            self._node.destroy_timer(self._timer)
            self._timer = None
        if not self._acknowledgement.done():
            self._acknowledgement.set_result(acknowledged)


class FinalRecordReceipt:
    """The recorder's side: acknowledge a final record once every sample it covers is in."""

    def __init__(self, node):
        """Create the acknowledgement publisher of ``node`` (path_plotter)."""
        self._publisher = node.create_publisher(String, ACK_TOPIC, LATCHED_QOS)
        self._pending = None
        self._acknowledged = set()
        self._latest_s = {'odom': -math.inf, 'ideal_odom': -math.inf}

    def note_info(self, info):
        """Take a ``scenario_info`` (a ScenarioInfo): a final one waits for its samples."""
        if info.final and info.record is not None and info.record not in self._acknowledged:
            self._pending = (info.record, info.end_s)
            self._acknowledge_if_complete()

    def note_sample(self, topic, stamp_s):
        """Take the stamp [s] of an ``odom`` or ``ideal_odom`` sample, whichever run it is of."""
        self._latest_s[topic] = max(self._latest_s[topic], stamp_s)
        if self._pending is not None:
            self._acknowledge_if_complete()

    def _acknowledge_if_complete(self):
        record, end_s = self._pending
        if end_s is not None and min(self._latest_s.values()) < end_s - STAMP_TOLERANCE_S:
            return
        self._pending = None
        self._acknowledged.add(record)
        self._publisher.publish(String(data=record))
