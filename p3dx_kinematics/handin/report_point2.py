"""
Point 2 of the report: the driving interface described, with the run's own numbers.

The assignment asks that the interface "debe ser descrita en el documento de entrega":
the key map (the very lines teleop_keyboard prints, ``teleop.commands.key_map_lines``),
what each key commands and the wheel speeds it gives at the run's speed setting, the
``speed`` parameter and how it changes while driving, a picture of the speed window drawn
by its own code at report time (``gui.window_picture``), the equations from twist to
wheel speeds with the run's r, l, v_s and omega_s, and the keys and speed settings the run
recorded (its events). No rclpy.
"""

import math
import re

from p3dx_kinematics.handin.language import _, N_
from p3dx_kinematics.handin.report_blocks import (Equation, Figure, Heading, Paragraph,
                                                  Preformatted, Table)
from p3dx_kinematics.handin.report_sections import (number, simulator_blocks,
                                                    simulator_geometry,
                                                    wheel_kinematics_blocks)
from p3dx_kinematics.kinematics.robot_geometry import (DifferentialDriveGeometry,
                                                       P3DX_MAX_WHEEL_SPEED_RAD_S,
                                                       P3DX_WHEEL_RADIUS_M,
                                                       P3DX_WHEEL_SEPARATION_M)
from p3dx_kinematics.teleop.commands import (DEFAULT_TURN_RADIUS_M, E_STOP_EVENT,
                                             KEY_BINDINGS, KEY_EVENT_PREFIX, key_map_lines,
                                             key_name, Motion, RELEASE_EVENT,
                                             SPEED_EVENT_PREFIX, top_speed_m_s,
                                             twist_for_motion)

WINDOW_PICTURE = 'speed_window.png'
WINDOW_WIDTH = 0.5
MAX_EVENT_ROWS = 40
# The node's defaults, for runs saved before it recorded its settings.
DEFAULT_KEY_TIMEOUT_S = 0.6
DEFAULT_REPEAT_TIMEOUT_S = 0.2

MOTION_ORDER = (Motion.FORWARD, Motion.BACKWARD, Motion.TURN_LEFT, Motion.TURN_RIGHT,
                Motion.FORWARD_LEFT, Motion.FORWARD_RIGHT, Motion.BACKWARD_LEFT,
                Motion.BACKWARD_RIGHT, Motion.STOP)
MOTION_WORDS = {
    Motion.STOP: N_('stopped'), Motion.FORWARD: N_('forward'),
    Motion.BACKWARD: N_('backward'), Motion.TURN_LEFT: N_('turn left'),
    Motion.TURN_RIGHT: N_('turn right'), Motion.FORWARD_LEFT: N_('forward-left arc'),
    Motion.FORWARD_RIGHT: N_('forward-right arc'), Motion.BACKWARD_LEFT: N_('back-left arc'),
    Motion.BACKWARD_RIGHT: N_('back-right arc'),
}
"""The words of ``Motion.label`` (the node's status line and events), as messages."""
FIXED_EVENTS = {RELEASE_EVENT: N_('key released: stopped'),
                E_STOP_EVENT: N_('emergency stop (speed window): stopped')}
KEY_EVENT = re.compile(re.escape(KEY_EVENT_PREFIX) + r'(.+): (.+)$')
SPEED_EVENT = re.compile(re.escape(SPEED_EVENT_PREFIX)
                         + r'([0-9.]+) m/s, turning ([0-9.]+) rad/s$')


def event_text(label):
    """Return a teleop event (as teleop_keyboard words it) in the report's language."""
    if label in FIXED_EVENTS:
        return _(FIXED_EVENTS[label])
    match = SPEED_EVENT.match(label)
    if match:
        return _('speed {speed} m/s, turning {rate} rad/s').format(
            speed=match.group(1), rate=match.group(2))
    match = KEY_EVENT.match(label)
    if match:
        words = {motion.label: text for motion, text in MOTION_WORDS.items()}
        motion = match.group(2)
        return _('key {key}: {motion}').format(
            key=match.group(1), motion=_(words[motion]) if motion in words else motion)
    return label


def keys_of(motion):
    """Return the keys bound to ``motion`` as the key map writes them: letters, then names."""
    bound = [key for key, binding in KEY_BINDINGS.items() if binding is motion]
    return ' '.join(key_name(key) for key in sorted(bound, key=lambda key: len(key) > 1))


def _setting(metrics, name, default):
    value = metrics.get(name)
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) \
        else default


def motions_table(speed_m_s, turn_radius_m, geometry):
    """Return each motion with its keys, its twist and its wheel speeds at this setting."""
    rows = []
    radius, half = geometry.wheel_radius_m, geometry.half_separation_m
    for motion in MOTION_ORDER:
        v, omega = twist_for_motion(motion, speed_m_s, turn_radius_m, geometry)
        rows.append((_(MOTION_WORDS[motion]), keys_of(motion), f'{v:+.3f}', f'{omega:+.3f}',
                     f'{(v + half * omega) / radius:+.3f}',
                     f'{(v - half * omega) / radius:+.3f}'))
    return Table((_('motion'), _('keys'), 'v [m/s]', 'ω [rad/s]', 'φ̇_R [rad/s]',
                  'φ̇_L [rad/s]'), tuple(rows))


def window_blocks(speed_m_s, context):
    """Return the picture of the speed window at ``speed_m_s``, drawn now, with its words."""
    from p3dx_kinematics.gui.window_picture import speed_window_png, WindowPictureError

    blocks = []
    try:
        context.figures[WINDOW_PICTURE] = speed_window_png(speed_m_s)
    except WindowPictureError as error:
        blocks.append(Paragraph(_('(The picture of the speed window could not be drawn on '
                                  'this machine: {error}.)').format(error=error)))
    else:
        blocks.append(Figure(context.out_dir / WINDOW_PICTURE, _(
            'The speed window (speed_gui) at {speed} m/s, drawn by its own code for this '
            'report ({name})').format(speed=f'{speed_m_s:.2f}', name=WINDOW_PICTURE),
            WINDOW_WIDTH))
    blocks.append(Paragraph(_(
        'Its slider and its box set the speed; Start, Pause, Stop and Reset call the '
        'simulator’s services (Stop ends the run, which is saved; Start then begins a new run '
        'in a new folder); EMERGENCY STOP sends a zero twist and cancels a held key.')))
    return blocks


def teleop_blocks(run, context):
    """Return the body of point 2: the interface, the speed setting, equations, the keys."""
    metrics = run.metrics
    r_m, separation_m = simulator_geometry(metrics)
    simulator = metrics.get('simulator') or {}
    geometry = DifferentialDriveGeometry(
        r_m or P3DX_WHEEL_RADIUS_M, separation_m or P3DX_WHEEL_SEPARATION_M,
        simulator.get('max_wheel_speed_rad_s') or P3DX_MAX_WHEEL_SPEED_RAD_S)
    final_speed = _setting(metrics, 'speed_m_s', 0.5)
    speed = _setting(metrics, 'initial_speed_m_s', final_speed)
    low = _setting(metrics, 'min_speed_m_s', speed)
    high = _setting(metrics, 'max_speed_m_s', speed)
    turn_radius = _setting(metrics, 'turn_radius_m', DEFAULT_TURN_RADIUS_M)
    key_timeout = _setting(metrics, 'key_timeout_s', DEFAULT_KEY_TIMEOUT_S)
    repeat_timeout = _setting(metrics, 'repeat_timeout_s', DEFAULT_REPEAT_TIMEOUT_S)
    rate = speed / turn_radius
    half, radius = geometry.half_separation_m, geometry.wheel_radius_m
    events = [e for e in metrics.get('events') or [] if isinstance(e, dict)]
    speed_changes = sum(str(e.get('label', '')).startswith(SPEED_EVENT_PREFIX) for e in events)
    blocks = [
        Heading(3, _('The driving interface')),
        Paragraph(_('teleop_keyboard (p3dx_kinematics/nodes/teleop_keyboard.py) reads the keys '
                    'of its terminal as they are pressed, without Enter, and publishes the '
                    'twist on cmd_vel. A key drives while it is held: released, the robot '
                    'stops {tap} s after a single press, {hold} s after the last repeat of a '
                    'held key; the robot then brakes as its motors allow. The keys of the arrow '
                    'block, WASD and teleop_twist_keyboard’s u i o / j k l / m , . all work. '
                    'The key map, as the program prints it at start and on h:').format(
                        tap=f'{key_timeout:.2f}',
                        hold=f'{min(key_timeout, repeat_timeout):.2f}')),
        Preformatted('\n'.join(key_map_lines(key_timeout, repeat_timeout))),
        Paragraph(_('What each key commands at the run’s speed setting v_s = {speed} m/s (its '
                    'setting at the start), with the turning rate ω_s = v_s / R = {rate} '
                    'rad/s (R, turn_radius, = {radius} m), and the wheel speeds that twist '
                    'gives:').format(speed=f'{speed:.2f}', rate=f'{rate:.3f}',
                                     radius=number(turn_radius))),
        motions_table(speed, turn_radius, geometry),
        Paragraph(_('Speed keys: + and − multiply v_s and ω_s by 1.1 together (R stays); r and '
                    'f the linear speed alone (ω_s stays); t and g the turning rate alone. h '
                    'shows the key map again; Ctrl-C quits, and the run is saved.')),
        Heading(3, _('The speed setting')),
        Paragraph(_('The general speed is the parameter speed [m/s] of teleop_keyboard, '
                    '0 < speed ≤ {top} m/s (r · φ̇_max), given when the node is launched, '
                    'never in the code: p3dx_demo teleop speed:=0.8, or ros2 launch '
                    'p3dx_kinematics teleop.launch.py speed:=0.8, or ros2 run p3dx_kinematics '
                    'teleop_keyboard --ros-args -p speed:=0.8. While driving it changes with '
                    'the speed window (speed_gui; p3dx_demo teleop gui:=true), with the speed '
                    'keys, with p3dx_ctl speed 0.8 or ros2 param set /teleop_keyboard speed '
                    '0.8; the turning rate follows it (ω_s = v_s / R).').format(
                        top=f'{top_speed_m_s(geometry):.2f}')),
        Paragraph(_('This run started at {initial} m/s and ended at {final} m/s; its setting '
                    'went from {low} to {high} m/s; speed changes: {changes} '
                    '(listed below).').format(
                        initial=f'{speed:.2f}', final=f'{final_speed:.2f}', low=f'{low:.2f}',
                        high=f'{high:.2f}', changes=speed_changes)),
        *window_blocks(final_speed, context),
        Heading(3, _('Equations')),
        Paragraph(_('From a key to the wheels: the key sets the signs of v and ω (the table '
                    'above), v = ±v_s and ω = ±ω_s with ω_s = v_s / R, and the simulator '
                    'turns the twist into wheel speeds by the inverse kinematics:')),
        Equation(r'\dot{\varphi}_R = \dfrac{v + l\,\omega}{r},\qquad '
                 r'\dot{\varphi}_L = \dfrac{v - l\,\omega}{r},\qquad '
                 r'\omega_s = \dfrac{v_s}{R}'),
        Paragraph(_('With this run’s numbers (r = {r} m, l = {l} m, v_s = {speed} m/s, '
                    'ω_s = {rate} rad/s): forward, φ̇_R = φ̇_L = v_s / r = {forward} rad/s; '
                    'turning left on the spot, φ̇_R = −φ̇_L = l ω_s / r = {spin} rad/s; the '
                    'forward-left arc, φ̇_R = (v_s + l ω_s) / r = {outer} rad/s and '
                    'φ̇_L = (v_s − l ω_s) / r = {inner} rad/s, a circle of radius R = {radius} '
                    'm. Should a wheel have to turn faster than φ̇_max = {limit} rad/s, v and '
                    'ω are scaled down together, so that the arc keeps its curvature.').format(
                        r=number(radius), l=number(half), speed=f'{speed:.2f}',
                        rate=f'{rate:.3f}', forward=f'{speed / radius:.3f}',
                        spin=f'{half * rate / radius:.3f}',
                        outer=f'{(speed + half * rate) / radius:.3f}',
                        inner=f'{(speed - half * rate) / radius:.3f}',
                        radius=number(turn_radius),
                        limit=number(geometry.max_wheel_speed_rad_s))),
        *wheel_kinematics_blocks(radius, geometry.wheel_separation_m),
        Heading(3, _('Parameters')),
        Table((_('parameter'), _('value'), _('unit')), (
            (_('speed at the start (speed)'), f'{speed:.2f}', 'm/s'),
            (_('speed at the end'), f'{final_speed:.2f}', 'm/s'),
            (_('turning radius of the arcs (turn_radius)'), number(turn_radius), 'm'),
            (_('stop after a single press (key_timeout)'), number(key_timeout), 's'),
            (_('stop after the last repeat (repeat_timeout)'), number(repeat_timeout), 's'))),
        *simulator_blocks(metrics),
        Heading(3, _('Keys and speed settings of this run')),
    ]
    if not events:
        blocks.append(Paragraph(_('This run records no keys (a run saved before '
                                  'teleop_keyboard recorded them).')))
        return blocks
    shown = events[:MAX_EVENT_ROWS]
    blocks.append(Paragraph(_('In simulation time: each key that changed the motion, each '
                              'release, each new speed setting ({count} in all; the video '
                              'shows them as they happen).').format(count=len(events))))
    blocks.append(Table((_('t [s]'), _('event')),
                        tuple((f'{float(e.get("t_s", math.nan)):.2f}',
                               event_text(str(e.get('label', '')))) for e in shown)))
    if len(events) > len(shown):
        blocks.append(Paragraph(_('… and {more} more (teleop_metrics.json of the run '
                                  'folder).').format(more=len(events) - len(shown))))
    return blocks
