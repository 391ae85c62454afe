"""
Which simulator a client works with: the ``sim_id`` of that simulator's ``p3dx_sim/config``.

The package's launch files and ``p3dx_demo`` give the simulator and its clients
(path_plotter, profile_follower, go_to_pose) one ``sim_id`` parameter. Such a client takes
no odom sample, joins no lockstep and sends no command until the config of that very
simulator has come: a launch started beside another simulator on its ROS domain never
records or drives that one (its own simulator refuses to start, and the launch ends). A
client started by hand (``sim_id`` empty, the default) works with any simulator, and says
so when the config names another one (a second simulator, or a new one).
"""

import json

from p3dx_kinematics.ros.parameters import declare_parameter
from p3dx_kinematics.ros.qos import LATCHED_QOS
from std_msgs.msg import String

CONFIG_TOPIC = 'p3dx_sim/config'
# Calls a ``held`` function keeps while its simulator is unknown; later ones are dropped.
MAX_HELD_CALLS = 10000


class SimulatorIdentity:
    """
    A client's knowledge of its simulator.

    ``expected`` is its ``sim_id`` parameter ('' for any simulator), ``sim_id`` that of the
    simulator whose config came (None before).
    """

    def __init__(self, node):
        """Declare ``node``'s ``sim_id`` parameter and subscribe to the simulator's config."""
        self._node = node
        self.expected = declare_parameter(
            node, 'sim_id', '',
            'sim_id of the simulator this node works with (its p3dx_sim/config says it); '
            'the launch files and p3dx_demo set it. Empty: whichever simulator is there',
            read_only=True).strip()
        self.sim_id = None
        self._waiting = []
        self._ignored = set()
        node.create_subscription(String, CONFIG_TOPIC, self._on_config, LATCHED_QOS)

    @property
    def accepts_samples(self):
        """Return whether samples may be taken: this node's simulator is known, or any goes."""
        return self.sim_id is not None or not self.expected

    def when_known(self, callback):
        """Call ``callback(sim_id)`` once this node's simulator is known (at once if it is)."""
        if self.sim_id is not None:
            callback(self.sim_id)
        else:
            self._waiting.append(callback)

    def held(self, callback):
        """
        Return a function that calls ``callback(*args)`` once samples may be taken.

        While they may not (this node's simulator not yet known), the calls are kept, at most
        ``MAX_HELD_CALLS``, and made in their order when it is: a stream that another node
        publishes once, as soon as it knows the simulator (a scenario node's ideal_odom at
        t = 0), is not lost to a node whose config came later.
        """
        kept = []

        def call_kept(_sim_id):
            for args in kept:
                callback(*args)
            kept.clear()

        def call_or_keep(*args):
            if self.accepts_samples:
                callback(*args)
                return
            if not kept:
                self.when_known(call_kept)
            if len(kept) < MAX_HELD_CALLS:
                kept.append(args)
        return call_or_keep

    def _on_config(self, msg):
        try:
            sim_id = json.loads(msg.data).get('sim_id')
        except (ValueError, AttributeError):
            return
        if not isinstance(sim_id, str) or sim_id == self.sim_id:
            return
        if not self.expected and self.sim_id is not None:
            self._node.get_logger().info(
                f'{CONFIG_TOPIC} now says sim_id {sim_id} (it said {self.sim_id}): a new '
                'simulator, or a second one on this ROS domain')
            self.sim_id = sim_id
        elif self.sim_id is None and sim_id == (self.expected or sim_id):
            self.sim_id = sim_id
            waiting, self._waiting = self._waiting, []
            for callback in waiting:
                callback(sim_id)
        elif sim_id not in self._ignored:
            self._ignored.add(sim_id)
            self._node.get_logger().warning(
                f'{CONFIG_TOPIC} of another simulator (sim_id {sim_id}) on this ROS domain: '
                f'ignored, this node works with sim_id {self.expected} only'
                + ('' if self.sim_id else ', which has not started (yet)'))
