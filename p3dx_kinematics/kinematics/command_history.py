"""
The exact pose of the kinematic model under a piecewise-constant command sequence.

This is the "exact" robot of the scenarios (the seed's "posicion exacta"). Every command
holds from its start time until the next one; the pose at any time t is computed in closed
form from the start pose of the segment that contains t, so it never accumulates
step-by-step drift, whatever rate it is queried at. Times are simulation time [s].
"""

import bisect

import numpy as np

from p3dx_kinematics.kinematics.se2 import pose_after_constant_twist
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics


class CommandHistory:
    """
    Piecewise-constant robot-frame velocity commands, with the exact pose at any time.

    Before the first command the robot rests at ``initial_pose``. Commands must come in
    non-decreasing time order; a command at the same time as the previous one replaces it.
    """

    def __init__(self, initial_pose, start_time_s=0.0, kinematics=None):
        """Start at ``initial_pose`` [x, y, theta] (frame I) at ``start_time_s``, at rest."""
        self.kinematics = kinematics or DifferentialDriveKinematics()
        self._start_times = [float(start_time_s)]
        self._start_poses = [np.asarray(initial_pose, dtype=float).copy()]
        self._velocities = [np.zeros(3)]

    @property
    def start_time_s(self):
        """Return the time [s] at which the history starts."""
        return self._start_times[0]

    @property
    def segment_count(self):
        """Return the number of constant-velocity segments, the initial rest included."""
        return len(self._start_times)

    def set_body_velocity(self, time_s, body_velocity):
        """Hold ``[x_dot_R, y_dot_R, theta_dot]`` [m/s, m/s, rad/s] from ``time_s`` on."""
        time_s = float(time_s)
        if time_s < self._start_times[-1]:
            raise ValueError(
                f'command at t={time_s} s is earlier than the previous one at '
                f't={self._start_times[-1]} s')
        velocity = np.asarray(body_velocity, dtype=float).copy()
        if not np.all(np.isfinite(velocity)) or velocity.shape != (3,):
            raise ValueError(f'body velocity must be three finite numbers, got {body_velocity!r}')
        if time_s == self._start_times[-1]:
            self._velocities[-1] = velocity
            return
        self._start_poses.append(self.pose_at(time_s))
        self._start_times.append(time_s)
        self._velocities.append(velocity)

    def set_twist(self, time_s, linear_m_s, angular_rad_s):
        """Hold the unicycle twist (v [m/s], omega [rad/s]) from ``time_s`` on."""
        self.set_body_velocity(time_s, (linear_m_s, 0.0, angular_rad_s))

    def set_wheel_speeds(self, time_s, wheels):
        """Hold the WheelSpeeds ``wheels`` [rad/s] from ``time_s`` on, through the wheel model."""
        self.set_body_velocity(time_s, self.kinematics.body_velocity(wheels))

    def body_velocity_at(self, time_s):
        """Return the commanded body velocity in force at ``time_s``."""
        return self._velocities[self._segment_index(time_s)].copy()

    def pose_at(self, time_s):
        """
        Return the exact pose [x, y, theta] at ``time_s`` (theta wrapped to (-pi, pi]).

        Times before the start give the initial pose; times after the last command extend
        its segment.
        """
        index = self._segment_index(time_s)
        elapsed = max(0.0, float(time_s) - self._start_times[index])
        return pose_after_constant_twist(self._start_poses[index], self._velocities[index],
                                         elapsed)

    def _segment_index(self, time_s):
        return max(0, bisect.bisect_right(self._start_times, float(time_s)) - 1)
