"""
The nodes that drive a run (profile_follower, go_to_pose, teleop_keyboard): ``ScenarioNode``.

What they share: the run's ``scenario_info`` and its final record (``ros.final_record``),
the simulator they work with and the lockstep client where they answer odom samples, and
the end of the run: ``stop_simulation()`` then ``finish()``.
"""

from p3dx_kinematics.ros.final_record import FinalRecord
from p3dx_kinematics.ros.lockstep import LockstepClient
from p3dx_kinematics.ros.node_protocol import ProcessNode
from p3dx_kinematics.ros.process import EXIT_OK
from p3dx_kinematics.ros.scenario_info import ScenarioInfoPublisher
from p3dx_kinematics.ros.sim_identity import SimulatorIdentity
from rclpy.clock import Clock, ClockType
from rclpy.task import Future
from std_srvs.srv import Trigger

STOP_SERVICE = 'p3dx_sim/stop'
STOP_WAIT_S = 5.0
"""Longest wait [s, steady clock] for the simulator's answer to ``p3dx_sim/stop``."""


class ScenarioNode(ProcessNode):
    """
    A node whose task is a run: ``finished`` is done when it is over, with ``exit_code``.

    In the subclass's ``__init__``: ``start_scenario()`` after its own parameters makes
    ``scenario_info`` (a ``ScenarioInfoPublisher``), ``final_record`` (``run_node`` exits
    once the recorder holds it), the ``p3dx_sim/stop`` client and, for a node that answers
    odom samples, ``sim_identity`` (its ``sim_id`` parameter); ``join_lockstep()`` last,
    once its subscriptions exist, makes ``lockstep`` (a ``LockstepClient``). teleop has
    neither (None): it drives on ``cmd_vel``. A run ends with ``stop_simulation(then)``,
    whose ``then`` calls ``finish(exit_code)``, or with ``finish()`` alone.
    """

    lockstep = None
    sim_identity = None
    stop_wait_clock = Clock(clock_type=ClockType.STEADY_TIME)
    """The clock of the ``STOP_WAIT_S`` wait: the sim clock stands still once stopped."""

    def __init__(self, node_name, **kwargs):
        """Create the node ``node_name``; ``kwargs`` go to rclpy's Node."""
        super().__init__(node_name, **kwargs)
        self.finished = Future()
        self.exit_code = EXIT_OK
        self.scenario_info = None
        self._stop_client = None
        self._stop_pending = False

    def start_scenario(self, scenario, exact_label=None, answers_samples=True):
        """
        Create the run's publishers and clients (see the class docstring).

        ``scenario`` names the run (``profile``, ``go_to_pose``, ``teleop``) and
        ``exact_label`` its exact curve; ``answers_samples`` false: no ``sim_id``.
        """
        self.final_record = FinalRecord(self)
        self.scenario_info = ScenarioInfoPublisher(self, scenario, exact_label=exact_label,
                                                   record=self.final_record.record_id)
        self._stop_client = self.create_client(Trigger, STOP_SERVICE)
        if answers_samples:
            # The simulator of this launch only (ros.sim_identity), when it says which.
            self.sim_identity = SimulatorIdentity(self)

    def join_lockstep(self, enabled):
        """
        Make ``lockstep``, enabled or not: it joins the simulator (``ros.lockstep``).

        Last in ``__init__``: the simulator may step from the join on, and an odom sample
        sent before the node's subscription matched would not reach it.
        """
        self.lockstep = LockstepClient(self, enabled=enabled, identity=self.sim_identity)

    def stop_simulation(self, then):
        """
        Call ``p3dx_sim/stop`` (path_plotter saves the run at it), then ``then(stopped)``.

        The stop is bookkeeping, not control: the run ends whatever comes of it.
        ``then(True)`` runs once the simulator says it stopped; ``then(False)``, after one
        warning line, when it refused, the call failed, no simulator serves it, or
        ``STOP_WAIT_S`` passed on ``stop_wait_clock`` without an answer: the simulation may
        go on, and the node must leave the robot standing. Never twice; a second call while
        one is pending does nothing.
        """
        if self._stop_pending:
            return
        self._stop_pending = True
        if not self._stop_client.service_is_ready():
            self.get_logger().warning(f'{STOP_SERVICE} is not available; finishing anyway')
            self._stop_pending = False
            then(False)
            return
        timer = None

        def end(warning=None):
            nonlocal timer
            if not self._stop_pending:
                return  # the answer and the timeout both came
            self._stop_pending = False
            if timer is not None:
                self.destroy_timer(timer)
                timer = None
            if warning is None:
                self.get_logger().info('simulation stopped')
            else:
                self.get_logger().warning(warning)
            then(warning is None)

        def on_answer(future):
            try:
                response = future.result()
            except Exception as error:  # noqa: B902 - a failed call must not keep us running
                end(f'{STOP_SERVICE} failed ({error}); finishing anyway')
                return
            if response is None or not response.success:
                message = 'no response' if response is None else response.message
                end(f'{STOP_SERVICE} refused: {message}; finishing anyway')
            else:
                end()

        future = self._stop_client.call_async(Trigger.Request())
        timer = self.create_timer(
            STOP_WAIT_S, lambda: end(f'{STOP_SERVICE} did not answer within {STOP_WAIT_S:g} s; '
                                     'finishing anyway'), clock=self.stop_wait_clock)
        future.add_done_callback(on_answer)

    def finish(self, exit_code=None):
        """
        End the run with ``exit_code`` (None: ``self.exit_code``): leave lockstep, done.

        Only the first call counts: a run ends once.
        """
        if self.finished.done():
            return
        if exit_code is not None:
            self.exit_code = exit_code
        if self.lockstep is not None:
            self.lockstep.leave()
        self.finished.set_result(self.exit_code)
