"""
What the teleop keys mean: key -> motion -> twist, and the hold-to-drive timing; no ROS.

Speed rule (the README's "Keyboard teleop" section). ``speed`` v_s [m/s] is the general
speed and ``turn_radius`` R [m] sets how sharply the robot turns; the turning rate is

    omega_s = v_s / R                                                        [rad/s]

- forward / backward: v = +-v_s, omega = 0;
- turn left / right (on the spot): v = 0, omega = +-omega_s (counter-clockwise positive,
  REP-103), so each wheel rolls at +-l * omega_s;
- forward arcs: v = v_s, omega = +-omega_s, a circle of radius R;
- backward arcs: v = -v_s and, like a car reversing with the wheel turned that way, the
  back swings to the named side: backward-left is omega = -omega_s.

If a wheel would have to turn faster than the motor limit (r phi_dot = v +- l omega,
|phi_dot| <= max_wheel_speed), v and omega are scaled down together: the robot keeps the
path's curvature and drives it as fast as the motors allow.

Hold to drive: a motion lasts while its key repeats and ends ``key_timeout`` seconds of
the given clock after the last key press (0 latches it until another key). The clock is
whatever the caller passes (the node passes its ROS clock, i.e. simulation time).
"""

import enum

from p3dx_kinematics import teleop_keys as keys
from p3dx_kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.wheel_model import DifferentialDriveKinematics

DEFAULT_TURN_RADIUS_M = 0.5
SPEED_STEP_FACTOR = 1.1
"""'+' multiplies the speed by this, '-' divides by it."""
MIN_KEY_SPEED_M_S = 0.01
"""'-' never takes the speed below this [m/s] (a speed must be > 0)."""


class Motion(enum.Enum):
    """A driving intent: (label for the status line, sign of v, sign of omega)."""

    STOP = ('stopped', 0, 0)
    FORWARD = ('forward', 1, 0)
    BACKWARD = ('backward', -1, 0)
    TURN_LEFT = ('turn left', 0, 1)
    TURN_RIGHT = ('turn right', 0, -1)
    FORWARD_LEFT = ('forward-left arc', 1, 1)
    FORWARD_RIGHT = ('forward-right arc', 1, -1)
    BACKWARD_LEFT = ('backward-left arc', -1, -1)
    BACKWARD_RIGHT = ('backward-right arc', -1, 1)

    @property
    def label(self):
        """Return the words the status line shows for this motion."""
        return self.value[0]

    @property
    def linear_sign(self):
        """Return -1, 0 or 1: the sign of v [m/s] for this motion."""
        return self.value[1]

    @property
    def angular_sign(self):
        """Return -1, 0 or 1: the sign of omega [rad/s] (counter-clockwise positive)."""
        return self.value[2]


class Command(enum.Enum):
    """A key that does something other than driving."""

    SPEED_UP = 'speed up'
    SPEED_DOWN = 'speed down'
    HELP = 'help'
    QUIT = 'quit'


# Two layouts at once: arrows/WASD (q e z c for the arcs) and teleop_twist_keyboard's
# u i o / j k l / m , . so that ROS users find their habits.
KEY_BINDINGS = {
    keys.KEY_UP: Motion.FORWARD, 'w': Motion.FORWARD, 'i': Motion.FORWARD,
    keys.KEY_DOWN: Motion.BACKWARD, 's': Motion.BACKWARD, ',': Motion.BACKWARD,
    keys.KEY_LEFT: Motion.TURN_LEFT, 'a': Motion.TURN_LEFT, 'j': Motion.TURN_LEFT,
    keys.KEY_RIGHT: Motion.TURN_RIGHT, 'd': Motion.TURN_RIGHT, 'l': Motion.TURN_RIGHT,
    'q': Motion.FORWARD_LEFT, 'u': Motion.FORWARD_LEFT,
    'e': Motion.FORWARD_RIGHT, 'o': Motion.FORWARD_RIGHT,
    'z': Motion.BACKWARD_LEFT, 'm': Motion.BACKWARD_LEFT,
    'c': Motion.BACKWARD_RIGHT, '.': Motion.BACKWARD_RIGHT,
    ' ': Motion.STOP, 'k': Motion.STOP, 'x': Motion.STOP, keys.KEY_ESC: Motion.STOP,
    '+': Command.SPEED_UP, '=': Command.SPEED_UP,
    '-': Command.SPEED_DOWN, '_': Command.SPEED_DOWN,
    'h': Command.HELP, '?': Command.HELP,
    keys.KEY_CTRL_C: Command.QUIT, keys.KEY_CTRL_D: Command.QUIT, keys.KEY_EOF: Command.QUIT,
}

HELP_TEXT = """\
Hold a key to drive: the robot stops key_timeout s after the last key (0: keys latch).
  forward-left  q u         forward    w i Up          forward-right  e o
  turn left     a j Left    stop       space k x Esc   turn right     d l Right
  back-left     z m         backward   s , Down        back-right     c .
  speed x1.1    + =         speed /1.1 - _             help           h ?
  quit          Ctrl-C (stops the robot first)"""


def top_speed_m_s(geometry=None):
    """
    Return the highest accepted ``speed`` [m/s]: r * max_wheel_speed rounded to 0.01 m/s.

    1.2 m/s for the P3-DX (0.0975 m * 12.3 rad/s = 1.199 m/s), the figure users know;
    ``twist_for_motion`` saturates what the motors cannot do.
    """
    geometry = geometry or DifferentialDriveGeometry()
    return round(geometry.max_linear_speed_m_s, 2)


def binding_for_key(key):
    """
    Return the Motion or Command bound to ``key`` (a teleop_keys key name), or None.

    Letters work with Shift or Caps Lock too.
    """
    binding = KEY_BINDINGS.get(key)
    if binding is None and len(key) == 1:
        binding = KEY_BINDINGS.get(key.lower())
    return binding


def turning_rate(speed_m_s, turn_radius_m):
    """Return omega_s = v_s / R [rad/s], the turning rate that goes with the speed."""
    if not turn_radius_m > 0.0:
        raise ValueError(f'turn_radius_m must be > 0, got {turn_radius_m!r}')
    return speed_m_s / turn_radius_m


def twist_for_motion(motion, speed_m_s, turn_radius_m=DEFAULT_TURN_RADIUS_M, geometry=None):
    """
    Return ``(v [m/s], omega [rad/s])`` for ``motion`` at the general speed ``speed_m_s``.

    See the module docstring for the rule; ``geometry`` (default: the P3-DX) gives l and
    the wheel speed limit used for the curvature-keeping saturation.
    """
    kinematics = DifferentialDriveKinematics(geometry or DifferentialDriveGeometry())
    max_wheel = kinematics.geometry.max_wheel_speed_rad_s
    linear = motion.linear_sign * speed_m_s
    angular = motion.angular_sign * turning_rate(speed_m_s, turn_radius_m)
    right, left = kinematics.wheel_speeds_from_twist(linear, angular)
    fastest = max(abs(right), abs(left))
    if fastest > max_wheel:
        scale = max_wheel / fastest
        linear, angular = linear * scale, angular * scale
    return linear + 0.0, angular + 0.0  # + 0.0 turns -0.0 into 0.0 for tidy output


def stepped_speed(speed_m_s, command, top_speed_m_s):
    """Return the speed [m/s] after a '+' or '-' key, kept within [0.01, top speed]."""
    if command is Command.SPEED_UP:
        new_speed = speed_m_s * SPEED_STEP_FACTOR
    elif command is Command.SPEED_DOWN:
        new_speed = speed_m_s / SPEED_STEP_FACTOR
    else:
        raise ValueError(f'not a speed command: {command!r}')
    return min(top_speed_m_s, max(MIN_KEY_SPEED_M_S, round(new_speed, 3)))


class HoldToDrive:
    """
    The motion in force, ended ``key_timeout_s`` after the last key press.

    Times are seconds of one clock chosen by the caller. If that clock goes backwards
    (the simulation was reset), a motion in force stops at once instead of waiting for
    the old deadline. If the clock stands still (simulation paused) nothing expires:
    the motion resumes for what is left of its timeout when time moves again.
    """

    def __init__(self, key_timeout_s):
        """Start stopped; ``key_timeout_s`` [s] >= 0, where 0 latches every motion."""
        self.key_timeout_s = key_timeout_s
        self._motion = Motion.STOP
        self._last_press_s = None

    @property
    def key_timeout_s(self):
        """Return the hold time [s] after the last key press (0: latch)."""
        return self._key_timeout_s

    @key_timeout_s.setter
    def key_timeout_s(self, value):
        if not value >= 0.0:
            raise ValueError(f'key_timeout_s must be >= 0, got {value!r}')
        self._key_timeout_s = float(value)

    @property
    def motion(self):
        """Return the Motion in force."""
        return self._motion

    @property
    def moving(self):
        """Return whether a motion other than STOP is in force."""
        return self._motion is not Motion.STOP

    def press(self, motion, now_s):
        """Record a key press for ``motion`` at ``now_s``; return whether the motion changed."""
        changed = motion is not self._motion
        self._motion = motion
        self._last_press_s = now_s
        return changed

    def stop(self):
        """End the motion now (Ctrl-C, an emergency stop); return whether it was moving."""
        was_moving = self.moving
        self._motion = Motion.STOP
        return was_moving

    def expire(self, now_s):
        """Stop the motion if its time is up at ``now_s``; return whether it just stopped."""
        if not self.moving or self._key_timeout_s == 0.0:
            return False
        clock_went_back = now_s < self._last_press_s
        # The tolerance keeps 10.9 - 10.3 (= 0.59999...) from missing a 0.6 s timeout.
        if clock_went_back or now_s - self._last_press_s >= self._key_timeout_s - 1e-9:
            return self.stop()
        return False
