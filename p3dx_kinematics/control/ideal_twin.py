"""
The closed-loop ideal twin of go-to-pose: the same controller driving the exact model.

The seed's point 4 plots "the exact kinematic robot" next to the simulated one. Replaying
the simulated robot's commands open loop on the ideal robot (``CommandHistory``) is not that
robot: a heading difference of the first second grows over the whole drive, so the replay
can end metres from the goal while the controller works. The twin is the robot of the
kinematic model under its own controller: at every control instant t (sim time) the
controller sees the twin's exact pose at t and the twist the twin is moving with (an ideal
robot moves with its command), and the command it returns is held along the exact arc up
to the next instant. Given the same instants, its path depends only on the controller and
the model, so it is the reference a working controller and a good simulator stay close to.

No rclpy: the go_to_pose node calls ``control(t)`` on its own control schedule.
"""

from p3dx_kinematics.kinematics.command_history import CommandHistory


class ClosedLoopTwin:
    """
    The exact kinematic robot driven by its own ``controller`` from ``start_pose``.

    ``controller`` is a PolarController of its own (the controller keeps a mode); build it
    with the same goal, gains, limits and tolerances as the real robot's. Poses in frame I
    [m, m, rad], times in seconds of sim time.
    """

    def __init__(self, controller, start_pose, start_time_s, kinematics=None):
        """Place the twin at rest at ``start_pose`` at ``start_time_s``."""
        self.controller = controller
        self.history = CommandHistory(start_pose, start_time_s, kinematics)
        self.last_command = None
        self.done_time_s = None
        self._twist = (0.0, 0.0)

    @property
    def done(self):
        """Return whether the twin has reached the goal (and stopped there)."""
        return self.done_time_s is not None

    def control(self, time_s):
        """
        Run the control law on the twin at ``time_s`` and hold its command from then on.

        Returns the ControlCommand (None once the twin is done: it stays at rest).
        """
        if self.done:
            return None
        command = self.controller.update(self.history.pose_at(time_s), *self._twist)
        self.last_command = command
        if command.done:
            self.done_time_s = time_s
            self._twist = (0.0, 0.0)
        else:
            self._twist = (command.linear_m_s, command.angular_rad_s)
        self.history.set_twist(time_s, *self._twist)
        return command

    def drive_to_new_goal(self, controller):
        """
        Drive on with ``controller`` (a new goal) from the next ``control`` call.

        The twin keeps its pose and its current command until then; a twin that had reached
        the old goal starts again (``done`` false).
        """
        self.controller = controller
        self.done_time_s = None

    def pose_at(self, time_s):
        """Return the twin's pose [x, y, theta] at ``time_s`` (frame I)."""
        return self.history.pose_at(time_s)

    def body_velocity_at(self, time_s):
        """Return the twin's [x_dot_R, y_dot_R, theta_dot] at ``time_s`` (frame R)."""
        return self.history.body_velocity_at(time_s)
