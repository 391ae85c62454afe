"""
Tyre, motor and caster forces of the simulated P3-DX for one physics step (no pymunk, no rclpy).

Frame: the robot frame R at the point P midway between the wheels (x_R forward, y_R left).
The chassis centre of mass is kept at P, the right wheel touches the ground at (0, -l), the
left wheel at (0, +l) and the caster at (-d, 0). Velocities are the chassis's in R: forward
speed u [m/s], lateral speed v_lat [m/s], yaw rate w [rad/s]; wheel spins phi_dot [rad/s].

Everything is computed as impulses over one step of h seconds (force times h), implicitly in
the chassis and wheel velocities at the end of the step, so the stiff tyre contact is stable
at any step size:

- Tyre, longitudinal: the force is proportional to the slip between the rim speed and the
  ground speed of the contact point, ``F_i = C_x (r phi_dot_i - (u + s_i l w))`` (s = +1
  right, -1 left), evaluated at the end of the step.
- Tyre, lateral: ``F_lat = -C_y v_lat`` per wheel (both contact points have the same lateral
  speed, since they lie on the axle through the centre of mass).
- Friction limit: each tyre's force stays inside its friction circle ``|F| <= mu N``.
- Motor: a speed servo that holds the commanded wheel speed while the torque it needs stays
  within +-tau_max; beyond that it gives tau_max (the robot then accelerates at the limit).
- Rolling resistance: a torque ``C_rr N r`` against each wheel's spin; the caster's rolling
  and swivel drag is a force ``C_rr,c N_c`` against the velocity of its contact point.
"""

from dataclasses import dataclass
import math


@dataclass
class ContactImpulses:
    """
    The impulses [N s] of one step and the wheel spins [rad/s] at its end.

    Forward and lateral impulses act on the chassis at the contact points, in frame R.
    """

    right_forward: float
    left_forward: float
    right_lateral: float
    left_lateral: float
    caster_forward: float
    caster_lateral: float
    right_wheel_speed: float
    left_wheel_speed: float
    right_motor_torque: float
    left_motor_torque: float


def _regularised_sign(value, scale):
    """Return value / max(|value|, scale): sign(value), linear near zero so rest stays rest."""
    return value / max(abs(value), scale)


def solve_step(u, v_lat, w, right_speed, left_speed, right_target, left_target, model, h):
    """
    Return the ContactImpulses of one step of ``h`` seconds.

    ``u, v_lat, w`` are the chassis velocities in R at the start of the step, ``*_speed``
    the wheel spins and ``*_target`` the motor set points [rad/s]; ``model`` carries the
    constants (see ``physics.P3dxPhysicalParameters`` and ``physics.DerivedConstants``).

    The longitudinal impulses of the two tyres are coupled through u and w: a symmetric
    2x2 linear system, solved once with both motors holding their set point and again with
    any motor whose torque would exceed its limit replaced by that limit (an active set that
    settles in at most three solves).
    """
    m, inertia, r = model.mass, model.inertia, model.radius
    l, j = model.half_track, model.wheel_inertia
    # Caster drag: explicit, regularised Coulomb drag; its slope is far below 1/h.
    cu, cv = u, v_lat - model.caster_offset * w
    speed = math.hypot(cu, cv)
    drag = model.caster_drag_impulse(h) / max(speed, model.drag_speed_scale)
    caster_fx, caster_fy = -drag * cu, -drag * cv
    u += caster_fx / m
    v_lat += caster_fy / m
    w += -model.caster_offset * caster_fy / inertia

    # Lateral tyre forces: one implicit damper on v_lat (both tyres, total stiffness 2 C_y).
    ch_y = model.cornering_stiffness * h
    lateral_total = -2.0 * ch_y * v_lat / (1.0 + 2.0 * ch_y / m)

    # Rolling resistance torque impulse on each wheel, against its spin.
    rolling = model.rolling_torque * h
    right_rolling = -rolling * _regularised_sign(right_speed, model.spin_speed_scale)
    left_rolling = -rolling * _regularised_sign(left_speed, model.spin_speed_scale)

    ch_x = model.slip_stiffness * h
    torque_limit = model.max_motor_torque * h
    off_diagonal = 1.0 / m - l * l / inertia
    diagonal = 1.0 / ch_x + 1.0 / m + l * l / inertia
    ground_right = u + l * w
    ground_left = u - l * w
    right_motor = left_motor = None  # None: the servo holds the set point.
    for _ in range(3):
        if right_motor is None:
            a_right, b_right = r * right_target - ground_right, 0.0
        else:
            a_right = r * (right_speed + (right_motor + right_rolling) / j) - ground_right
            b_right = r * r / j
        if left_motor is None:
            a_left, b_left = r * left_target - ground_left, 0.0
        else:
            a_left = r * (left_speed + (left_motor + left_rolling) / j) - ground_left
            b_left = r * r / j
        d_right, d_left = diagonal + b_right, diagonal + b_left
        determinant = d_right * d_left - off_diagonal * off_diagonal
        p_right = (a_right * d_left - off_diagonal * a_left) / determinant
        p_left = (d_right * a_left - off_diagonal * a_right) / determinant
        changed = False
        if right_motor is None:
            needed = j * (right_target - right_speed) + r * p_right - right_rolling
            if abs(needed) > torque_limit:
                right_motor, changed = math.copysign(torque_limit, needed), True
        if left_motor is None:
            needed = j * (left_target - left_speed) + r * p_left - left_rolling
            if abs(needed) > torque_limit:
                left_motor, changed = math.copysign(torque_limit, needed), True
        if not changed:
            break

    # Friction circles: a tyre asked for more than mu N slides at mu N.
    limit = model.friction_impulse(h)
    p_right, right_lateral = _clip_to_circle(p_right, lateral_total / 2.0, limit)
    p_left, left_lateral = _clip_to_circle(p_left, lateral_total / 2.0, limit)

    right_motor, right_new = _wheel_update(right_speed, right_target, p_right, right_rolling,
                                           torque_limit, model)
    left_motor, left_new = _wheel_update(left_speed, left_target, p_left, left_rolling,
                                         torque_limit, model)
    return ContactImpulses(p_right, p_left, right_lateral, left_lateral, caster_fx, caster_fy,
                           right_new, left_new, right_motor / h, left_motor / h)


def _clip_to_circle(forward, lateral, limit):
    magnitude = math.hypot(forward, lateral)
    if magnitude <= limit:
        return forward, lateral
    scale = limit / magnitude
    return forward * scale, lateral * scale


def _wheel_update(speed, target, contact, rolling, torque_limit, model):
    """Return (motor impulse, new spin) of a wheel from its contact impulse P."""
    j, r = model.wheel_inertia, model.radius
    needed = j * (target - speed) + r * contact - rolling
    motor = max(-torque_limit, min(torque_limit, needed))
    return motor, speed + (motor + rolling - r * contact) / j
