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

Speed keys: ``+``/``-`` scale both speeds (v_s and omega_s, so R stays), ``r``/``f`` the
linear speed alone and ``t``/``g`` the turning rate alone, by 1.1 per press, as
teleop_twist_keyboard's q/z, w/x and e/c do (those letters drive here).

Hold to drive: a motion lasts while its key repeats. It ends ``key_timeout`` seconds of
the given clock after a single press (long enough to bridge the terminal's delay before
the first repeat) and ``repeat_timeout`` seconds after the last press once the key
repeats, so a released key stops the robot soon. ``key_timeout`` 0 latches every motion
until another key. The clock is whatever the caller passes (the node passes its ROS
clock, i.e. simulation time).
"""

import enum
import math

from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics
from p3dx_kinematics.teleop import keys

DEFAULT_TURN_RADIUS_M = 0.5
SPEED_STEP_FACTOR = 1.1
"""'+' multiplies the speed by this, '-' divides by it."""
MIN_KEY_SPEED_M_S = 0.01
"""'-' never takes the speed below this [m/s] (a speed must be > 0)."""
MIN_KEY_TURN_RATE_RAD_S = 0.01
"""'g' never takes the turning rate below this [rad/s]."""
GRAVITY_M_S2 = 9.81


class Motion(enum.Enum):
    """A driving intent: (label for the status line, sign of v, sign of omega)."""

    STOP = ('stopped', 0, 0)
    FORWARD = ('forward', 1, 0)
    BACKWARD = ('backward', -1, 0)
    TURN_LEFT = ('turn left', 0, 1)
    TURN_RIGHT = ('turn right', 0, -1)
    FORWARD_LEFT = ('forward-left arc', 1, 1)
    FORWARD_RIGHT = ('forward-right arc', 1, -1)
    BACKWARD_LEFT = ('back-left arc', -1, -1)
    BACKWARD_RIGHT = ('back-right arc', -1, 1)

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

    SPEED_UP = 'both speeds up'
    SPEED_DOWN = 'both speeds down'
    LINEAR_UP = 'linear speed up'
    LINEAR_DOWN = 'linear speed down'
    TURN_UP = 'turning rate up'
    TURN_DOWN = 'turning rate down'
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
    'r': Command.LINEAR_UP, 'f': Command.LINEAR_DOWN,
    't': Command.TURN_UP, 'g': Command.TURN_DOWN,
    'h': Command.HELP, '?': Command.HELP,
    keys.KEY_CTRL_C: Command.QUIT, keys.KEY_CTRL_D: Command.QUIT, keys.KEY_EOF: Command.QUIT,
}


def key_map_lines(key_timeout_s, repeat_timeout_s):
    """
    Return the key map shown at start and on ``h``: four lines of at most 79 characters.

    ``key_timeout_s`` and ``repeat_timeout_s`` [s] are the release times of HoldToDrive.
    """
    if key_timeout_s == 0.0:
        release = 'keys latch (key_timeout 0): space stops'
    else:
        release = (f'released, stops {key_timeout_s:.2f} s after a tap, '
                   f'{min(repeat_timeout_s, key_timeout_s):.2f} s after holding')
    return [
        f'Hold a key to drive; {release}',
        '  forward w i Up   backward s , Down   turn left a j Left  turn right d l Right',
        '  arcs q u  e o   back arcs z m  c .   stop space k x Esc  keys h  quit Ctrl-C',
        '  speeds x1.1 /1.1: + - both   r f linear only   t g turning only',
    ]


KEY_NAMES = {' ': 'space', keys.KEY_UP: 'Up', keys.KEY_DOWN: 'Down', keys.KEY_LEFT: 'Left',
             keys.KEY_RIGHT: 'Right', keys.KEY_ESC: 'Esc'}
"""How a key is written in the key map and the run's events (letters as typed)."""
KEY_EVENT_PREFIX = 'key '
SPEED_EVENT_PREFIX = 'speed '
RELEASE_EVENT = 'key released: stopped'
E_STOP_EVENT = 'emergency stop (speed window): stopped'


def key_name(key):
    """Return how the key map writes ``key`` (a key name of teleop.keys): 'Up', 'space', 'w'."""
    return KEY_NAMES.get(key, key)


def key_event_label(key, motion):
    """Return the event of a key that changed the motion: ``key w: forward``."""
    return f'{KEY_EVENT_PREFIX}{key_name(key)}: {motion.label}'


def speed_event_label(speed_m_s, turn_rate_rad_s):
    """Return the event of a new speed setting: ``speed 0.55 m/s, turning 1.10 rad/s``."""
    return f'{SPEED_EVENT_PREFIX}{speed_m_s:.2f} m/s, turning {turn_rate_rad_s:.2f} rad/s'


def is_speed_event(label):
    """Return whether an event label is a speed setting (else a key or a stop)."""
    return label.startswith(SPEED_EVENT_PREFIX)


def parse_speed_event(label):
    """Return ``(speed [m/s], turning rate [rad/s])`` of a speed event label, or None."""
    words = label[len(SPEED_EVENT_PREFIX):].replace(',', ' ').split()
    try:
        return float(words[0]), float(words[3])
    except (IndexError, ValueError):
        return None


STATE_LABELS = {'running': 'running', 'paused': 'PAUSED', 'stopped': 'STOPPED', None: 'no sim'}
"""The simulator states of ``p3dx_sim/state`` as the status line shows them (None: unknown)."""


def status_line(sim_state, speed_m_s, turn_rate_rad_s, motion, linear_m_s, angular_rad_s):
    """
    Return the one-line status: simulator state, speeds, motion and the twist sent.

    ``sim_state`` is 'running', 'paused', 'stopped' or None (no simulator state seen);
    when it is paused or stopped the motion field says that keys are ignored. At most 79
    characters for any speed the node accepts.
    """
    label = STATE_LABELS.get(sim_state, str(sim_state)[:7])
    doing = motion.label if sim_state in ('running', None) else 'keys ignored'
    return (f'{label:<7} | set {speed_m_s:.2f} m/s {turn_rate_rad_s:5.2f} rad/s | '
            f'{doing:<17} v {linear_m_s:+.2f} w {angular_rad_s:+.2f} | h keys')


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
    Return the Motion or Command bound to ``key`` (a key name of teleop.keys), or None.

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
    fastest = max(abs(speed) for speed in kinematics.wheel_speeds_from_twist(linear, angular))
    if fastest > max_wheel:
        scale = max_wheel / fastest
        linear, angular = linear * scale, angular * scale
    return linear + 0.0, angular + 0.0  # + 0.0 turns -0.0 into 0.0 for tidy output


def stepped_speed(speed_m_s, command, top_speed_m_s):
    """Return the speed [m/s] after a speed-up or speed-down key, within [0.01, top speed]."""
    if command in (Command.SPEED_UP, Command.LINEAR_UP):
        new_speed = speed_m_s * SPEED_STEP_FACTOR
    elif command in (Command.SPEED_DOWN, Command.LINEAR_DOWN):
        new_speed = speed_m_s / SPEED_STEP_FACTOR
    else:
        raise ValueError(f'not a linear speed command: {command!r}')
    return min(top_speed_m_s, max(MIN_KEY_SPEED_M_S, round(new_speed, 3)))


SPEED_COMMANDS = (Command.SPEED_UP, Command.SPEED_DOWN, Command.LINEAR_UP,
                  Command.LINEAR_DOWN, Command.TURN_UP, Command.TURN_DOWN)


def stepped_speeds(speed_m_s, turn_radius_m, command, top_speed_m_s,
                   turn_radius_range_m=(0.05, 10.0)):
    """
    Return ``(speed [m/s], turn_radius [m])`` after one of the SPEED_COMMANDS.

    The turning rate is omega_s = speed / turn_radius, so: both (+ -) steps the speed and
    keeps R (omega_s follows); linear only (r f) steps the speed and scales R with it
    (omega_s stays); turning only (t g) steps omega_s by 1.1 (rounded to 0.001 rad/s, at
    least 0.01 rad/s) and sets R = speed / omega_s. R stays within ``turn_radius_range_m``,
    which bounds omega_s at the ends.
    """
    if command in (Command.SPEED_UP, Command.SPEED_DOWN):
        return stepped_speed(speed_m_s, command, top_speed_m_s), turn_radius_m
    low, high = turn_radius_range_m
    if command in (Command.LINEAR_UP, Command.LINEAR_DOWN):
        new_speed = stepped_speed(speed_m_s, command, top_speed_m_s)
        radius = turn_radius_m * new_speed / speed_m_s
        return new_speed, min(high, max(low, radius))
    rate = turning_rate(speed_m_s, turn_radius_m)
    if command is Command.TURN_UP:
        rate *= SPEED_STEP_FACTOR
    elif command is Command.TURN_DOWN:
        rate /= SPEED_STEP_FACTOR
    else:
        raise ValueError(f'not a speed command: {command!r}')
    rate = max(MIN_KEY_TURN_RATE_RAD_S, round(rate, 3))
    return speed_m_s, min(high, max(low, speed_m_s / rate))


def braking_deceleration_m_s2(config):
    """
    Return the deceleration [m/s^2] a released robot can reach in the simulator, or None.

    ``config`` is the JSON of ``p3dx_sim/config``. The smallest of three limits: the
    firmware ramp ``trans_decel_m_s2`` (null: none), the motor torque's
    ``max_acceleration_m_s2`` and the tyres' grip mu * g * (1 - caster_load_share).
    None when the config lacks the figures (another simulator).
    """
    try:
        figures = config['physical_parameters']
        ramp = figures['trans_decel_m_s2']
        limits = [float(figures['max_acceleration_m_s2']),
                  float(figures['friction_coefficient']) * GRAVITY_M_S2
                  * (1.0 - float(figures['caster_load_share']))]
    except (KeyError, TypeError, ValueError):
        return None
    if ramp is not None:
        limits.append(float(ramp))
    deceleration = min(limits)
    return deceleration if math.isfinite(deceleration) and deceleration > 0.0 else None


def release_note(config, speed_m_s, key_timeout_s, repeat_timeout_s):
    """
    Return one line (<= 79 characters) on how far a released robot runs on, or None.

    The distance from the last key press: speed times the release time of a held key,
    plus the braking distance v^2 / (2 a) at ``braking_deceleration_m_s2``.
    """
    deceleration = braking_deceleration_m_s2(config)
    if deceleration is None or key_timeout_s == 0.0:
        return None
    hold_s = min(key_timeout_s, repeat_timeout_s)
    braking_m = speed_m_s ** 2 / (2.0 * deceleration)
    return (f'motor_model {config.get("motor_model", "?")}: brakes at {deceleration:.1f} '
            f'm/s^2; at {speed_m_s:.2f} m/s a held key runs on '
            f'~{speed_m_s * hold_s + braking_m:.2f} m')


class HoldToDrive:
    """
    The motion in force, ended ``key_timeout_s`` after a single press of its key.

    Once its key repeats (a second press of the same motion within the timeout) it ends
    ``repeat_timeout_s`` after the last press instead: the terminal's key repeat comes
    every 30-50 ms, but the first repeat only after a delay of 0.25-0.66 s, which the
    longer ``key_timeout_s`` bridges.

    Times are seconds of one clock chosen by the caller. If that clock goes backwards
    (the simulation was reset), a motion in force stops at once instead of waiting for
    the old deadline. If the clock stands still (simulation paused) nothing expires:
    the motion resumes for what is left of its timeout when time moves again.
    """

    def __init__(self, key_timeout_s, repeat_timeout_s=None):
        """
        Start stopped; ``key_timeout_s`` [s] >= 0 (0 latches every motion).

        ``repeat_timeout_s`` [s] > 0, or None (the default): key_timeout_s for every press.
        """
        self.key_timeout_s = key_timeout_s
        self.repeat_timeout_s = repeat_timeout_s
        self._motion = Motion.STOP
        self._last_press_s = None
        self._repeating = False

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
    def repeat_timeout_s(self):
        """Return the hold time [s] after the last press of a repeating key (None: none)."""
        return self._repeat_timeout_s

    @repeat_timeout_s.setter
    def repeat_timeout_s(self, value):
        if value is not None and not value > 0.0:
            raise ValueError(f'repeat_timeout_s must be > 0 or None, got {value!r}')
        self._repeat_timeout_s = None if value is None else float(value)

    @property
    def timeout_s(self):
        """Return how long [s] after the last press the motion in force ends (0: latched)."""
        if self._repeating and self._repeat_timeout_s is not None:
            return min(self._key_timeout_s, self._repeat_timeout_s)
        return self._key_timeout_s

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
        self._repeating = (not changed and motion is not Motion.STOP
                           and self._last_press_s is not None
                           and 0.0 <= now_s - self._last_press_s <= self._key_timeout_s)
        self._motion = motion
        self._last_press_s = now_s
        return changed

    def stop(self):
        """End the motion now (Ctrl-C, an emergency stop); return whether it was moving."""
        was_moving = self.moving
        self._motion = Motion.STOP
        self._repeating = False
        return was_moving

    def expire(self, now_s):
        """Stop the motion if its time is up at ``now_s``; return whether it just stopped."""
        if not self.moving or self._key_timeout_s == 0.0:
            return False
        clock_went_back = now_s < self._last_press_s
        # The tolerance keeps 10.9 - 10.3 (= 0.59999...) from missing a 0.6 s timeout.
        if clock_went_back or now_s - self._last_press_s >= self.timeout_s - 1e-9:
            return self.stop()
        return False
