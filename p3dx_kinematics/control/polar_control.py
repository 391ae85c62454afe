"""
Siegwart's polar-coordinate control law that drives a differential-drive robot to a pose.

Source: Siegwart, Nourbakhsh, Scaramuzza, *Introduction to Autonomous Mobile Robots*,
2nd ed., sec. 3.6.2.4 ("Kinematic position control"). All poses are ``[x, y, theta]`` in
the inertial frame I [m, m, rad]; angles are wrapped to (-pi, pi] with ``wrap_angle``.

Polar coordinates of the goal seen from the robot (forward driving)::

    dx = x_goal - x,  dy = y_goal - y
    rho   = sqrt(dx^2 + dy^2)                   distance to the goal [m]
    alpha = wrap(atan2(dy, dx) - theta)         bearing of the goal in the robot frame R [rad]
    beta  = wrap(theta_goal - theta - alpha)    goal heading minus the bearing line [rad]

Control law (Siegwart's sign convention)::

    v     = k_rho * rho                          [m/s]
    omega = k_alpha * alpha + k_beta * beta      [rad/s]

Closed loop (goal frame): rho_dot = -k_rho rho cos(alpha),
alpha_dot = k_rho sin(alpha) - k_alpha alpha - k_beta beta, beta_dot = -k_rho sin(alpha).
Linearised about the goal its characteristic polynomial is
``s^2 + (k_alpha - k_rho) s - k_rho k_beta`` (times ``s + k_rho``), hence the local
exponential stability conditions k_rho > 0, k_beta < 0, k_alpha - k_rho > 0. Siegwart's
strong stability condition k_alpha + 5/3 k_beta - 2/pi k_rho > 0 also keeps alpha in its
starting interval for the whole motion.

Reverse driving: if alpha is outside (-pi/2, pi/2] the goal is behind the robot. The law
is then applied to a virtual robot with heading theta + pi (the robot driving backwards)
whose goal heading is theta_goal + pi: alpha and beta are recomputed for that heading and
the resulting v is negated (omega is unchanged, theta_dot being the same for both). Only
negating v with the forward alpha and beta would steer the wrong way (the bug fixed in
PythonRobotics' move_to_pose, PR #1168).

Saturation scales v and omega by one common factor so that |v|, |omega| and both wheel
speeds stay within their limits: the curvature omega / v of the commanded arc is kept.

Near the goal (rho < position tolerance) alpha is undefined; the controller turns in place
to theta_goal and reports done once the heading error is within the heading tolerance and
the robot has stopped.
"""

from dataclasses import dataclass
import math

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.angles import wrap_angle
from p3dx_kinematics.kinematics.limits import pose_problem
from p3dx_kinematics.kinematics.se2 import pose_after_constant_twist
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics
from p3dx_kinematics.number_expressions import parse_number

MODE_APPROACH = 'approach'
MODE_TURN = 'turn_in_place'
MODE_DONE = 'done'

# Defaults chosen by bench/sweep_gains.py (see docs/go_to_pose.md).
DEFAULT_K_RHO = 2.0
DEFAULT_K_ALPHA = 20.0
DEFAULT_K_BETA = -3.0
DEFAULT_MAX_LINEAR_SPEED_M_S = 1.2
DEFAULT_MAX_ANGULAR_SPEED_RAD_S = 2.0
DEFAULT_POSITION_TOLERANCE_M = 0.05
DEFAULT_HEADING_TOLERANCE_RAD = math.radians(2.0)
DEFAULT_TURN_GAIN = 2.0


@dataclass(frozen=True)
class PolarGains:
    """Gains of v = k_rho rho [1/s] and omega = k_alpha alpha + k_beta beta [1/s]."""

    k_rho: float
    k_alpha: float
    k_beta: float

    def local_stability_problems(self):
        """Return the violated local-stability conditions as readable strings (empty: fine)."""
        problems = []
        for name in ('k_rho', 'k_alpha', 'k_beta'):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                problems.append(f'{name} must be a finite number, got {value!r}')
        if problems:
            return problems
        if not self.k_rho > 0.0:
            problems.append(f'k_rho > 0 is required, got k_rho={self.k_rho}')
        if not self.k_beta < 0.0:
            problems.append(f'k_beta < 0 is required (Siegwart sign), got k_beta={self.k_beta}')
        if not self.k_alpha - self.k_rho > 0.0:
            problems.append(
                f'k_alpha - k_rho > 0 is required, got k_alpha={self.k_alpha}, '
                f'k_rho={self.k_rho}')
        return problems

    def strong_stability_margin(self):
        """Return k_alpha + 5/3 k_beta - 2/pi k_rho; > 0 means Siegwart's strong stability."""
        return self.k_alpha + 5.0 / 3.0 * self.k_beta - 2.0 / math.pi * self.k_rho

    def check(self):
        """
        Raise InputError if a local stability condition fails; return a warning or None.

        The warning (a string) says that the strong stability condition fails: the robot
        still converges near the goal, but alpha may leave its starting interval.
        """
        problems = self.local_stability_problems()
        if problems:
            raise InputError(
                'go_to_pose gains are not locally stable: ' + '; '.join(problems)
                + ' (conditions k_rho > 0, k_beta < 0, k_alpha - k_rho > 0)')
        margin = self.strong_stability_margin()
        if margin <= 0.0:
            return (f'gains k_rho={self.k_rho}, k_alpha={self.k_alpha}, k_beta={self.k_beta} '
                    f'fail the strong stability condition k_alpha + 5/3 k_beta - 2/pi k_rho > 0 '
                    f'(it is {margin:.3f}); alpha may leave its starting interval')
        return None


DEFAULT_GAINS = PolarGains(DEFAULT_K_RHO, DEFAULT_K_ALPHA, DEFAULT_K_BETA)


def polar_coordinates(pose, goal, reverse=False):
    """
    Return ``(rho [m], alpha [rad], beta [rad])`` of ``goal`` seen from ``pose``.

    With ``reverse`` the robot's heading is taken as theta + pi and the goal heading as
    theta_goal + pi: the coordinates of the robot driving backwards.
    """
    dx = float(goal[0]) - float(pose[0])
    dy = float(goal[1]) - float(pose[1])
    theta = float(pose[2]) + (math.pi if reverse else 0.0)
    theta_goal = float(goal[2]) + (math.pi if reverse else 0.0)
    rho = math.hypot(dx, dy)
    alpha = wrap_angle(math.atan2(dy, dx) - theta)
    beta = wrap_angle(theta_goal - theta - alpha)
    return rho, alpha, beta


def goal_is_behind(alpha_rad):
    """Return whether a forward bearing alpha lies outside (-pi/2, pi/2] (drive backwards)."""
    return not (-math.pi / 2.0 < alpha_rad <= math.pi / 2.0)


@dataclass(frozen=True)
class TwistLimits:
    """
    Limits of the commanded twist: |v| [m/s], |omega| [rad/s] and both wheels' speed.

    The wheel limit is ``kinematics.geometry.max_wheel_speed_rad_s`` for each wheel, with
    r phi_dot_right = v + l omega and r phi_dot_left = v - l omega.
    """

    max_linear_speed_m_s: float = DEFAULT_MAX_LINEAR_SPEED_M_S
    max_angular_speed_rad_s: float = DEFAULT_MAX_ANGULAR_SPEED_RAD_S
    kinematics: DifferentialDriveKinematics = None

    def __post_init__(self):
        """Refuse non-positive limits and fill in the P3-DX kinematics by default."""
        for name in ('max_linear_speed_m_s', 'max_angular_speed_rad_s'):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0.0:
                raise InputError(f'{name} must be a finite number > 0, got {value!r}')
        if self.kinematics is None:
            object.__setattr__(self, 'kinematics', DifferentialDriveKinematics())

    def saturation_factor(self, linear_m_s, angular_rad_s):
        """Return the largest s in (0, 1] such that (s v, s omega) respects every limit."""
        wheels = self.kinematics.wheel_speeds_from_twist(linear_m_s, angular_rad_s)
        max_wheel = self.kinematics.geometry.max_wheel_speed_rad_s
        factor = 1.0
        for value, limit in ((linear_m_s, self.max_linear_speed_m_s),
                             (angular_rad_s, self.max_angular_speed_rad_s),
                             (wheels.right, max_wheel), (wheels.left, max_wheel)):
            if abs(value) > limit:
                factor = min(factor, limit / abs(value))
        return factor

    def saturate(self, linear_m_s, angular_rad_s):
        """
        Return ``(v, omega)`` scaled by one common factor to respect the limits.

        The ratio omega / v (the curvature of the arc) is unchanged; each limit is met.
        """
        factor = self.saturation_factor(linear_m_s, angular_rad_s)
        return linear_m_s * factor, angular_rad_s * factor


@dataclass(frozen=True)
class ControlCommand:
    """One output of the controller: the twist to send and the state it was computed from."""

    linear_m_s: float
    angular_rad_s: float
    mode: str
    rho_m: float
    alpha_rad: float
    beta_rad: float
    heading_error_rad: float
    reverse: bool

    @property
    def done(self):
        """Return whether the goal pose is reached and the robot has stopped."""
        return self.mode == MODE_DONE


class PolarController:
    """
    Stateful go-to-pose controller: approach with the polar law, then turn in place.

    Call ``update(pose, measured_linear, measured_angular)`` at the control rate with the
    measured pose [x, y, theta] (frame I) and twist (robot frame); send the returned twist.

    Hysteresis keeps the modes from chattering: the approach switches to turning in place
    when rho < position_tolerance and only resumes if rho grows past twice that (or if the
    robot, stopped with the heading right, has coasted out of the position tolerance); the
    turn aims at half the heading tolerance and holds still once there, and the goal counts
    as reached when rho < position_tolerance and |heading error| < heading_tolerance with
    the robot stopped. The driving
    direction (forward or reverse) changes only when the bearing in the current direction
    goes past pi/2 by ``direction_hysteresis_rad``.
    """

    def __init__(self, goal, gains=DEFAULT_GAINS, limits=None, *,
                 position_tolerance_m=DEFAULT_POSITION_TOLERANCE_M,
                 heading_tolerance_rad=DEFAULT_HEADING_TOLERANCE_RAD,
                 allow_reverse=True, turn_gain=DEFAULT_TURN_GAIN,
                 stopped_linear_m_s=0.01, stopped_angular_rad_s=0.02,
                 direction_hysteresis_rad=math.radians(5.0), check_gains=True):
        """
        Set up for ``goal`` [x, y, theta_goal]; ``check_gains`` False skips the gain check.

        Raises InputError for a goal that is not three finite numbers, for gains that fail
        local stability (unless ``check_gains`` is False) or for non-positive tolerances.
        """
        self.goal = parse_goal(goal)
        self.gains = gains
        self.warning = gains.check() if check_gains else None
        self.limits = limits or TwistLimits()
        for name, value in (('position_tolerance', position_tolerance_m),
                            ('heading_tolerance', heading_tolerance_rad),
                            ('turn_gain', turn_gain)):
            if not math.isfinite(value) or value <= 0.0:
                raise InputError(f'{name} must be a finite number > 0, got {value!r}')
        self.position_tolerance_m = float(position_tolerance_m)
        self.heading_tolerance_rad = float(heading_tolerance_rad)
        self.allow_reverse = bool(allow_reverse)
        self.turn_gain = float(turn_gain)
        self.stopped_linear_m_s = stopped_linear_m_s
        self.stopped_angular_rad_s = stopped_angular_rad_s
        self.direction_hysteresis_rad = direction_hysteresis_rad
        self.mode = MODE_APPROACH
        self.reverse = None  # decided on the first update

    def _choose_direction(self, pose):
        """Return the polar coordinates in the driving direction, updating it if needed."""
        if not self.allow_reverse:
            self.reverse = False
            return polar_coordinates(pose, self.goal)
        if self.reverse is None:
            _, alpha, _ = polar_coordinates(pose, self.goal)
            self.reverse = goal_is_behind(alpha)
        rho, alpha, beta = polar_coordinates(pose, self.goal, self.reverse)
        if abs(alpha) > math.pi / 2.0 + self.direction_hysteresis_rad:
            self.reverse = not self.reverse
            rho, alpha, beta = polar_coordinates(pose, self.goal, self.reverse)
        return rho, alpha, beta

    def update(self, pose, measured_linear_m_s=0.0, measured_angular_rad_s=0.0):
        """Return the ControlCommand for the measured pose and twist."""
        rho, alpha, beta = self._choose_direction(pose)
        heading_error = wrap_angle(self.goal[2] - float(pose[2]))
        if self.mode == MODE_APPROACH and rho < self.position_tolerance_m:
            self.mode = MODE_TURN
        elif self.mode != MODE_APPROACH and rho > 2.0 * self.position_tolerance_m:
            self.mode = MODE_APPROACH
        if self.mode == MODE_APPROACH:
            v = self.gains.k_rho * rho
            omega = self.gains.k_alpha * alpha + self.gains.k_beta * beta
            if self.reverse:
                v = -v
            v, omega = self.limits.saturate(v, omega)
        else:
            stopped = (abs(measured_linear_m_s) < self.stopped_linear_m_s
                       and abs(measured_angular_rad_s) < self.stopped_angular_rad_s)
            if abs(heading_error) < self.heading_tolerance_rad and stopped:
                # Coasting may have carried the robot out of the tolerance: approach again.
                self.mode = MODE_DONE if rho < self.position_tolerance_m else MODE_APPROACH
            elif self.mode == MODE_DONE and abs(heading_error) >= self.heading_tolerance_rad:
                self.mode = MODE_TURN
            if abs(heading_error) < 0.5 * self.heading_tolerance_rad or self.mode == MODE_DONE:
                v, omega = 0.0, 0.0
            else:
                v, omega = self.limits.saturate(0.0, self.turn_gain * heading_error)
        return ControlCommand(v, omega, self.mode, rho, alpha, beta, heading_error,
                              bool(self.reverse))


def parse_goal(values, source='goal'):
    """
    Return ``values`` as a tuple of three finite floats [x m, y m, theta rad].

    Raises InputError naming ``source`` and what is expected otherwise, and for a goal
    beyond what the numbers carry (``p3dx_kinematics.kinematics.limits``: |x|, |y| <= 1e6 m,
    |theta| <= 1e6 rad). theta is wrapped to (-pi, pi].
    """
    try:
        if isinstance(values, (str, bytes)):
            raise TypeError('a string is not a list of numbers')
        numbers = [parse_number(value, source) for value in values]
    except (TypeError, InputError):
        raise InputError(
            f'{source} must be three numbers x [m], y [m], theta [rad], got {values!r}') from None
    if len(numbers) != 3 or not all(math.isfinite(number) for number in numbers):
        raise InputError(
            f'{source} must be three finite numbers x [m], y [m], theta [rad], got {values!r}')
    problem = pose_problem(numbers, source)
    if problem is not None:
        raise InputError(problem)
    return numbers[0], numbers[1], wrap_angle(numbers[2])


@dataclass
class KinematicRun:
    """Outcome of ``simulate_kinematic``: samples and summary figures of one run."""

    times_s: list
    poses: list
    commands: list
    reached: bool
    time_to_goal_s: float
    final_distance_m: float
    final_heading_error_rad: float
    path_length_m: float
    overshoot_m: float


def simulate_kinematic(controller, start_pose, control_rate_hz=50.0, timeout_s=600.0,
                       response_time_s=0.0, substeps=5):
    """
    Run ``controller`` in closed loop on the exact kinematic (unicycle) model.

    Every control period 1/control_rate_hz [s] the controller sees the pose and the twist
    of the model; the command is then held for one period. With ``response_time_s`` = 0 the
    model moves with the commanded twist along the exact arc (``pose_after_constant_twist``).
    A positive ``response_time_s`` [s] makes the actual twist follow the command with that
    first-order lag (``substeps`` exact arcs per period), a crude stand-in for motors and
    inertia. Stops when the controller reports done or after ``timeout_s`` of model time.
    ``overshoot_m`` is the largest rise of the distance to the goal above its running
    minimum (0 for a monotonic approach).
    """
    period = 1.0 / control_rate_hz
    substeps = substeps if response_time_s > 0.0 else 1
    sub_period = period / substeps
    blend = 1.0 - math.exp(-sub_period / response_time_s) if response_time_s > 0.0 else 1.0
    pose = [float(value) for value in start_pose]
    goal = controller.goal
    times, poses, commands = [0.0], [tuple(pose)], []
    actual = [0.0, 0.0]
    path_length = 0.0
    overshoot = 0.0
    min_rho = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
    reached = False
    steps = int(math.ceil(timeout_s / period))
    for step in range(steps):
        command = controller.update(pose, *actual)
        commands.append(command)
        if command.done:
            reached = True
            break
        for _ in range(substeps):
            actual[0] += blend * (command.linear_m_s - actual[0])
            actual[1] += blend * (command.angular_rad_s - actual[1])
            pose = [float(value) for value in pose_after_constant_twist(
                pose, (actual[0], 0.0, actual[1]), sub_period)]
            path_length += abs(actual[0]) * sub_period
        rho = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
        min_rho = min(min_rho, rho)
        overshoot = max(overshoot, rho - min_rho)
        times.append((step + 1) * period)
        poses.append(tuple(pose))
    final_distance = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
    return KinematicRun(times, poses, commands, reached, times[-1] if reached else math.inf,
                        final_distance, wrap_angle(goal[2] - pose[2]), path_length, overshoot)
