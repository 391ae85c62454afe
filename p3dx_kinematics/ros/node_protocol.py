"""
What ``run_node`` (``ros.process``) asks of a node: the ``ProcessNode`` base class.

Every node the package runs as a process of its own derives from it; its defaults are
those of a node that serves until a signal ends it.
"""

from rclpy.node import Node


class ProcessNode(Node):
    """
    A node ``run_node`` runs, and the protocol between the two (read by nothing else).

    - ``finished``: None (the default), spin until a signal; or an rclpy Future, spin
      until it is done: the task is over.
    - ``exit_code``: the process's exit code once ``finished`` is done, or once a node
      without one stopped (default 0). A signal or a refusal gives its own code instead.
    - ``refusal``: None, or an ``InputError`` (one line: what is wrong, what was
      expected) that ends the spinning: the process prints it and exits 2.
    - ``final_record``: None, or a ``ros.final_record.FinalRecord``: once ``finished``
      is done the node is spun on until the recorder acknowledges it (``acknowledgement()``).
    - ``run_in_main_thread``: None, or a callable ``(executor, should_stop)`` that runs in
      place of the spin loop, in the main thread (Qt wants it): it spins ``executor`` in a
      thread of its own (``ros.spin_thread``) and returns once ``should_stop()`` is true
      (a signal, a refusal, the launch gone) or its window was closed.
    - ``interrupt(signal_name)``: a signal ended the run before ``finished`` was done
      (``signal_name`` is ``'SIGINT'``, ``'SIGTERM'`` or ``'SIGHUP'``); called with the
      ROS context alive, before ``shutdown()``. Default: nothing.
    - ``shutdown()``: the last word, every ending, with the ROS context alive unless rclpy
      was shut down from outside: stop the robot, leave lockstep, save. Default: nothing.
      A third signal may end it with KeyboardInterrupt only in its ``abortable()`` parts.

    Then ``run_node`` destroys the node.
    """

    finished = None
    exit_code = 0  # ros.process.EXIT_OK
    refusal = None
    final_record = None
    run_in_main_thread = None

    def interrupt(self, signal_name):
        """Take the signal ``signal_name`` that ends the run (default: nothing to do)."""

    def shutdown(self):
        """Stop what the node drives and save what it holds (default: nothing to do)."""
