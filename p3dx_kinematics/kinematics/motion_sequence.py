"""
Assignment point 1: the pose after consecutive constant-velocity motions, step by step.

Each motion holds a velocity constant for a duration, given either in the robot frame R
(``[x_dot_R, y_dot_R, theta_dot]``) or in the global frame I (``[x_dot_I, y_dot_I,
theta_dot]``), in m/s, m/s, rad/s. Two methods:

- ``exact``: a constant robot-frame velocity moves the robot along an arc, integrated in
  closed form (the SE(2) exponential,
  :func:`p3dx_kinematics.kinematics.se2.pose_after_constant_twist`);
  a constant global-frame velocity moves it along a straight line.
- ``euler``: the seed's method, one Euler step per motion with R(theta)^-1 frozen at the
  motion's start: xi_1 = xi_0 + R(theta_0)^-1 xi_dot_R t. Wrong as soon as theta_dot != 0,
  kept to show by how much.
"""

from dataclasses import dataclass
import math

import numpy as np

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.limits import limit_problem, MAX_DURATION_S, MAX_SPEED_M_S, \
    MAX_TURN_RATE_RAD_S
from p3dx_kinematics.kinematics.se2 import (
    arc_coefficients, inverse_rotation_matrix, pose_after_constant_global_velocity,
    pose_after_constant_twist)

ROBOT_FRAME = 'R'
GLOBAL_FRAME = 'I'
METHODS = ('exact', 'euler')


@dataclass(frozen=True)
class Motion:
    """A velocity [m/s, m/s, rad/s] in ``frame`` ('R' or 'I') held for ``duration_s`` [s]."""

    frame: str
    velocity: tuple
    duration_s: float

    def __post_init__(self):
        """
        Refuse an unknown frame, a velocity or a duration beyond what the numbers carry.

        ``p3dx_kinematics.kinematics.limits``: speeds within ±1e3 m/s and ±1e3 rad/s,
        durations from 0 to 1e6 s.
        """
        if self.frame not in (ROBOT_FRAME, GLOBAL_FRAME):
            raise InputError(
                f'motion frame must be R (robot) or I (global), got {self.frame!r}')
        if len(self.velocity) != 3 or not all(math.isfinite(v) for v in self.velocity):
            raise InputError(
                f'motion velocity must be 3 finite numbers, got {list(self.velocity)!r}')
        if not math.isfinite(self.duration_s) or self.duration_s < 0.0:
            raise InputError(f'motion duration must be >= 0 s, got {self.duration_s!r}')
        axis = 'x_dot_R, y_dot_R' if self.frame == ROBOT_FRAME else 'x_dot_I, y_dot_I'
        checks = [(value, MAX_SPEED_M_S, f'motion velocity {name}', 'm/s')
                  for value, name in zip(self.velocity[:2], axis.split(', '))]
        checks += [(self.velocity[2], MAX_TURN_RATE_RAD_S, 'motion velocity theta_dot',
                    'rad/s'),
                   (self.duration_s, MAX_DURATION_S, 'motion duration', 's')]
        for value, limit, what, unit in checks:
            problem = limit_problem(value, limit, what, unit)
            if problem is not None:
                raise InputError(problem)


@dataclass(frozen=True)
class MotionStep:
    """
    The working of one motion: the matrix used, the global velocity, the partial pose.

    ``global_velocity`` is xi_dot_I at the start of the motion (R(theta_0)^-1 xi_dot_R for a
    robot-frame motion). ``displacement`` is the change of [x, y, theta] over the motion;
    for an exact robot-frame motion it is the chord of the arc, ``arc_chord_robot`` the same
    chord in the start robot frame.
    """

    index: int
    motion: Motion
    method: str
    start_pose: np.ndarray
    end_pose: np.ndarray
    rotation_inverse: np.ndarray
    global_velocity: np.ndarray
    displacement: np.ndarray
    arc_chord_robot: np.ndarray = None


# The assignment's point 1: start [1, -2, -pi]; R [-0.5, 1.5, pi/4] for 1.5 s;
# R [0, 2, -pi/4] for 2 s; I [2, 2, 0] for 3 s.
ASSIGNMENT_INITIAL_POSE = (1.0, -2.0, -math.pi)
ASSIGNMENT_MOTIONS = (
    Motion(ROBOT_FRAME, (-0.5, 1.5, math.pi / 4.0), 1.5),
    Motion(ROBOT_FRAME, (0.0, 2.0, -math.pi / 4.0), 2.0),
    Motion(GLOBAL_FRAME, (2.0, 2.0, 0.0), 3.0),
)


def solve_motions(initial_pose, motions, method='exact'):
    """
    Return the list of MotionStep from ``initial_pose`` [x, y, theta] through ``motions``.

    ``method`` is 'exact' (closed-form arcs) or 'euler' (the seed's single step per motion).
    Every pose after a motion has theta wrapped to (-pi, pi].
    """
    if method not in METHODS:
        raise InputError(f'method must be one of {", ".join(METHODS)}, got {method!r}')
    pose = np.asarray(initial_pose, dtype=float)
    steps = []
    for index, motion in enumerate(motions, start=1):
        velocity = np.asarray(motion.velocity, dtype=float)
        t = motion.duration_s
        rotation_inverse = (inverse_rotation_matrix(pose[2]) if motion.frame == ROBOT_FRAME
                            else np.eye(3))
        global_velocity = rotation_inverse @ velocity
        chord = None
        if motion.frame == GLOBAL_FRAME or method == 'euler':
            end = pose_after_constant_global_velocity(pose, global_velocity, t)
        else:
            end = pose_after_constant_twist(pose, velocity, t)
            a, b = arc_coefficients(velocity[2] * t)
            chord = t * np.array([a * velocity[0] - b * velocity[1],
                                  b * velocity[0] + a * velocity[1]])
        displacement = np.array([end[0] - pose[0], end[1] - pose[1], velocity[2] * t])
        steps.append(MotionStep(index, motion, method, pose, end, rotation_inverse,
                                global_velocity, displacement, chord))
        pose = end
    return steps


def sample_exact_motions(initial_pose, motions, step_s=0.01):
    """
    Return ``(times [s], poses (N, 3))`` along the exact motions, every ``step_s`` [s].

    Poses are [x m, y m, theta rad] in I, from ``pose_after_constant_twist`` (robot-frame
    motions, arcs) or ``pose_after_constant_global_velocity`` (global-frame, lines) applied
    from each motion's start pose, so the samples lie on the exact path and each motion's
    end pose equals ``solve_motions(..., 'exact')``'s. Every motion's start and end are
    samples; a zero-length motion adds none; theta is wrapped to (-pi, pi].
    """
    if not math.isfinite(step_s) or step_s <= 0.0:
        raise InputError(f'sampling step must be a finite number > 0 s, got {step_s!r}')
    pose = np.asarray(initial_pose, dtype=float)
    times, poses = [0.0], [pose.copy()]
    start_s = 0.0
    for motion in motions:
        if motion.duration_s == 0.0:
            continue
        velocity = np.asarray(motion.velocity, dtype=float)
        count = max(1, int(math.ceil(motion.duration_s / step_s - 1e-9)))
        for index in range(1, count + 1):
            elapsed = min(index * step_s, motion.duration_s)
            if motion.frame == ROBOT_FRAME:
                sample = pose_after_constant_twist(pose, velocity, elapsed)
            else:
                sample = pose_after_constant_global_velocity(pose, velocity, elapsed)
            times.append(start_s + elapsed)
            poses.append(sample)
        if motion.frame == ROBOT_FRAME:
            pose = pose_after_constant_twist(pose, velocity, motion.duration_s)
        else:
            pose = pose_after_constant_global_velocity(pose, velocity, motion.duration_s)
        start_s += motion.duration_s
    return np.asarray(times), np.asarray(poses)
