"""
The pymunk model of the Pioneer P3-DX: a chassis in a plane seen from above (no rclpy).

The pymunk space has no gravity (gravity points into the plane); the weight only sets the
normal loads of the tyres and the caster. The chassis is one pymunk body (mass and box
inertia of the P3-DX footprint) whose origin and centre of mass are the point P midway
between the wheels. Each step the commanded wheel speeds pass the firmware ramps of
``velocity_ramp`` (if the parameters have any), the tyre, motor and caster impulses of
``tyre_model`` are applied to the body at the contact points, then pymunk integrates the
motion.

Poses are ``[x, y, theta]`` in the inertial frame I [m, m, rad]; velocities in the robot
frame R unless a name says otherwise. Wheel pairs are ``(left, right)`` here, as on the
``wheel_cmd`` topic.
"""

from dataclasses import dataclass, fields
import math

import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.angles import wrap_float_angle
from p3dx_kinematics.kinematics.robot_geometry import (
    DifferentialDriveGeometry, P3DX_CHASSIS_LENGTH_M, P3DX_CHASSIS_WIDTH_M)
from p3dx_sim.physics.tyre_model import solve_step
from p3dx_sim.physics.velocity_ramp import RampRates, WheelSetPointRamp
import pymunk

GRAVITY_M_S2 = 9.81
DEFAULT_STEP_SIZE_S = 0.02
RAMP_FIELDS = ('trans_accel_m_s2', 'trans_decel_m_s2', 'rot_accel_rad_s2', 'rot_decel_rad_s2')


@dataclass(frozen=True)
class P3dxPhysicalParameters:
    """
    The physical figures of the simulated P3-DX (SI units), beyond its wheel geometry.

    - ``mass_kg``: 9 kg, the P3-DX without payload.
    - ``chassis_length_m``, ``chassis_width_m``: 0.455 x 0.381 m footprint; the yaw inertia
      is that of a uniform box, m (L^2 + W^2) / 12 = 0.264 kg m^2.
    - ``caster_offset_m``: the caster touches the ground 0.20 m behind P.
    - ``caster_load_share``: 0.2 of the weight rests on the caster, 0.4 on each tyre.
    - ``wheel_inertia_kg_m2``: spin inertia of a wheel with its motor rotor and gearbox
      reflected to the wheel shaft.
    - ``max_acceleration_m_s2``: 1.0 m/s^2 (a modelling choice, not a datasheet figure);
      the motor torque limit is sized so that both motors at their limit accelerate the
      robot (and its wheels) at this rate on top of the tyres' rolling resistance. The
      caster's drag is not in the sizing, so the robot reaches about 0.95 m/s^2.
    - ``friction_coefficient``: mu = 0.8, rubber on a hard floor.
    - ``slip_stiffness_n_s_m``, ``cornering_stiffness_n_s_m``: tyre force per m/s of
      longitudinal slip and of side slip, per tyre.
    - ``rolling_resistance``: C_rr = 0.015 of each tyre's normal load.
    - ``caster_drag``: 0.03 of the caster's normal load (rolling and swivel friction).
    - ``trans_accel_m_s2``, ``trans_decel_m_s2``, ``rot_accel_rad_s2``,
      ``rot_decel_rad_s2``: the firmware's acceleration ramps on the set points
      (``velocity_ramp``); ``math.inf`` (the default) is no ramp.

    ``motor_models`` names the sets of these figures that the simulator offers.
    """

    mass_kg: float = 9.0
    chassis_length_m: float = P3DX_CHASSIS_LENGTH_M
    chassis_width_m: float = P3DX_CHASSIS_WIDTH_M
    caster_offset_m: float = 0.20
    caster_load_share: float = 0.2
    wheel_inertia_kg_m2: float = 0.005
    max_acceleration_m_s2: float = 1.0
    friction_coefficient: float = 0.8
    slip_stiffness_n_s_m: float = 2000.0
    cornering_stiffness_n_s_m: float = 2000.0
    rolling_resistance: float = 0.015
    caster_drag: float = 0.03
    trans_accel_m_s2: float = math.inf
    trans_decel_m_s2: float = math.inf
    rot_accel_rad_s2: float = math.inf
    rot_decel_rad_s2: float = math.inf

    def __post_init__(self):
        """Refuse NaN, infinite figures (but no-ramp rates), non-positive sizes and rates."""
        for field in fields(self):
            value = getattr(self, field.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or math.isnan(value) or (math.isinf(value) and not (
                        field.name in RAMP_FIELDS and value > 0.0)):
                raise InputError(f'{field.name} must be a finite number, got {value!r}')
        for name in ('mass_kg', 'chassis_length_m', 'chassis_width_m', 'wheel_inertia_kg_m2',
                     'max_acceleration_m_s2', 'friction_coefficient', 'slip_stiffness_n_s_m',
                     'cornering_stiffness_n_s_m') + RAMP_FIELDS:
            if getattr(self, name) <= 0.0:
                raise InputError(f'{name} must be > 0, got {getattr(self, name)!r}')
        for name in ('caster_offset_m', 'rolling_resistance', 'caster_drag'):
            if getattr(self, name) < 0.0:
                raise InputError(f'{name} must be >= 0, got {getattr(self, name)!r}')
        if not 0.0 <= self.caster_load_share < 1.0:
            raise InputError(
                f'caster_load_share must be in [0, 1), got {self.caster_load_share!r}')

    @property
    def ramp_rates(self):
        """Return the firmware ramps as ``velocity_ramp.RampRates``."""
        return RampRates(self.trans_accel_m_s2, self.trans_decel_m_s2, self.rot_accel_rad_s2,
                         self.rot_decel_rad_s2)

    @property
    def yaw_inertia_kg_m2(self):
        """Return the chassis yaw inertia about P [kg m^2] (uniform box)."""
        return pymunk.moment_for_box(self.mass_kg, (self.chassis_length_m, self.chassis_width_m))

    @property
    def tyre_normal_load_n(self):
        """Return the normal load on each driven tyre [N]."""
        return (1.0 - self.caster_load_share) * self.mass_kg * GRAVITY_M_S2 / 2.0

    @property
    def caster_normal_load_n(self):
        """Return the normal load on the caster [N]."""
        return self.caster_load_share * self.mass_kg * GRAVITY_M_S2


class DerivedConstants:
    """The constants ``tyre_model.solve_step`` reads, computed once from the parameters."""

    # Below these speeds the Coulomb-like drags fade out linearly, so a robot at rest stays
    # exactly at rest instead of chattering around zero.
    drag_speed_scale = 0.01  # m/s
    spin_speed_scale = 0.1  # rad/s

    def __init__(self, geometry, parameters):
        """Derive the model constants of ``geometry`` and ``parameters``."""
        self.mass = parameters.mass_kg
        self.inertia = parameters.yaw_inertia_kg_m2
        self.radius = geometry.wheel_radius_m
        self.half_track = geometry.half_separation_m
        self.wheel_inertia = parameters.wheel_inertia_kg_m2
        self.caster_offset = parameters.caster_offset_m
        self.slip_stiffness = parameters.slip_stiffness_n_s_m
        self.cornering_stiffness = parameters.cornering_stiffness_n_s_m
        self.rolling_torque = (parameters.rolling_resistance * parameters.tyre_normal_load_n
                               * self.radius)
        self.caster_drag_force = parameters.caster_drag * parameters.caster_normal_load_n
        self.friction_force = parameters.friction_coefficient * parameters.tyre_normal_load_n
        # Force per tyre to accelerate chassis and spinning wheels at max_acceleration.
        effective_mass = self.mass + 2.0 * self.wheel_inertia / self.radius ** 2
        self.max_motor_torque = (effective_mass * parameters.max_acceleration_m_s2 / 2.0
                                 * self.radius + self.rolling_torque)

    def caster_drag_impulse(self, h):
        """Return the caster drag impulse [N s] over ``h`` seconds."""
        return self.caster_drag_force * h

    def friction_impulse(self, h):
        """Return the largest tyre impulse [N s] over ``h`` seconds (mu N h)."""
        return self.friction_force * h


def _finite_pose(pose):
    values = np.asarray(pose, dtype=float)
    if values.shape != (3,) or not np.all(np.isfinite(values)):
        raise InputError(f'a pose must be three finite numbers [x, y, theta], got {pose!r}')
    return values


class P3dxPhysics:
    """
    The simulated P3-DX: pymunk chassis, two motor-driven tyres and a caster.

    Deterministic: the same step size and command sequence give the same trajectory.
    Time advances in whole steps of ``step_size_s``; ``time_s`` is steps times step size.
    """

    def __init__(self, geometry=None, initial_pose=(0.0, 0.0, 0.0),
                 step_size_s=DEFAULT_STEP_SIZE_S, parameters=None):
        """Place the robot at rest at ``initial_pose`` [x, y, theta] (frame I) at time 0."""
        self.geometry = geometry or DifferentialDriveGeometry()
        self.parameters = parameters or P3dxPhysicalParameters()
        step = float(step_size_s)
        if not math.isfinite(step) or step <= 0.0 or step > 0.1:
            raise InputError(f'step_size must be in (0, 0.1] s, got {step_size_s!r}')
        self.step_size_s = step
        self.initial_pose = _finite_pose(initial_pose)
        self.constants = DerivedConstants(self.geometry, self.parameters)
        self._space = pymunk.Space()
        self._space.gravity = (0.0, 0.0)
        self._body = pymunk.Body(self.parameters.mass_kg, self.constants.inertia)
        self._space.add(self._body)
        half = self.geometry.half_separation_m
        self._right_contact, self._left_contact = (0.0, -half), (0.0, half)
        self._caster_contact = (-self.constants.caster_offset, 0.0)
        self._left_target = self._right_target = 0.0
        self._ramp = WheelSetPointRamp(self.parameters.ramp_rates, self.geometry.wheel_radius_m,
                                       half)
        self.reset()

    def reset(self, pose=None):
        """Put the robot at rest at ``pose`` (default: the initial pose), time 0, targets 0."""
        pose = self.initial_pose if pose is None else _finite_pose(pose)
        body = self._body
        body.position = (float(pose[0]), float(pose[1]))
        body.angle = float(pose[2])
        body.velocity = (0.0, 0.0)
        body.angular_velocity = 0.0
        self._space.reindex_shapes_for_body(body)
        self._step_count = 0
        self._left_target = self._right_target = 0.0
        self._ramp.reset()
        self._left_speed = self._right_speed = 0.0
        self._left_angle = self._right_angle = 0.0
        self._left_torque = self._right_torque = 0.0

    def set_wheel_targets(self, left_rad_s, right_rad_s):
        """
        Command the wheel speeds [rad/s]; clipped to +-max_wheel_speed.

        The servos hold them at once or through the firmware ramps (``wheel_set_points``).

        Raises ValueError for a non-finite value: it never reaches pymunk.
        """
        left, right = float(left_rad_s), float(right_rad_s)
        if not (math.isfinite(left) and math.isfinite(right)):
            raise ValueError(f'wheel targets must be finite, got left={left_rad_s!r}, '
                             f'right={right_rad_s!r}')
        limit = self.geometry.max_wheel_speed_rad_s
        self._left_target = max(-limit, min(limit, left))
        self._right_target = max(-limit, min(limit, right))

    @property
    def wheel_targets(self):
        """Return the commanded wheel speeds (left, right) [rad/s] after clipping."""
        return self._left_target, self._right_target

    @property
    def wheel_set_points(self):
        """Return the set points (left, right) [rad/s] the servos held in the last step."""
        return self._ramp.left, self._ramp.right

    def step(self):
        """Advance the simulation by one step."""
        body, h = self._body, self.step_size_s
        angle = body.angle
        c, s = math.cos(angle), math.sin(angle)
        vx, vy = body.velocity
        u, v_lat = c * vx + s * vy, -s * vx + c * vy
        left_set_point, right_set_point = self._ramp.step(self._left_target,
                                                          self._right_target, h)
        result = solve_step(u, v_lat, body.angular_velocity, self._right_speed,
                            self._left_speed, right_set_point, left_set_point,
                            self.constants, h)
        apply_impulse = body.apply_impulse_at_local_point
        apply_impulse((result.right_forward, result.right_lateral), self._right_contact)
        apply_impulse((result.left_forward, result.left_lateral), self._left_contact)
        apply_impulse((result.caster_forward, result.caster_lateral), self._caster_contact)
        self._space.step(h)
        self._right_speed, self._left_speed = result.right_wheel_speed, result.left_wheel_speed
        self._right_angle += self._right_speed * h
        self._left_angle += self._left_speed * h
        self._right_torque = result.right_motor_torque
        self._left_torque = result.left_motor_torque
        self._step_count += 1

    def advance(self, duration_s):
        """Advance by ``duration_s`` rounded to whole steps; return the number of steps."""
        steps = int(round(float(duration_s) / self.step_size_s))
        for _ in range(steps):
            self.step()
        return steps

    @property
    def step_count(self):
        """Return the number of steps since the last reset."""
        return self._step_count

    @property
    def time_s(self):
        """Return the simulation time [s]: steps times step size."""
        return self._step_count * self.step_size_s

    def state(self):
        """
        Return ``(x, y, theta, x_dot_R, y_dot_R, theta_dot)`` as plain floats (fast).

        The pose of P in frame I (theta wrapped to (-pi, pi]) and its velocity in frame R.
        The velocity is expressed in R as it was when the tyre forces of the last step were
        solved (heading theta - omega h): pymunk turns the chassis while its velocity in I
        is constant over a step, and the heading at the end of the step would show that
        turn as a spurious side slip of u omega h.
        """
        body = self._body
        x, y = body.position
        angle = body.angle
        omega = body.angular_velocity
        frame_angle = angle - omega * self.step_size_s
        c, s = math.cos(frame_angle), math.sin(frame_angle)
        vx, vy = body.velocity
        return (x, y, wrap_float_angle(angle), c * vx + s * vy, -s * vx + c * vy, omega)

    @property
    def pose(self):
        """Return the pose [x, y, theta] of P in frame I, theta wrapped to (-pi, pi]."""
        return np.array(self.state()[:3])

    @property
    def body_velocity(self):
        """Return [x_dot_R, y_dot_R, theta_dot] of P in frame R [m/s, m/s, rad/s]."""
        return np.array(self.state()[3:])

    @property
    def body_twist(self):
        """Return (v [m/s], omega [rad/s]): forward speed of P and yaw rate."""
        velocity = self.body_velocity
        return float(velocity[0]), float(velocity[2])

    @property
    def wheel_speeds(self):
        """Return the wheel spins (left, right) [rad/s]."""
        return self._left_speed, self._right_speed

    @property
    def wheel_angles(self):
        """Return the accumulated wheel angles (left, right) [rad], not wrapped."""
        return self._left_angle, self._right_angle

    @property
    def motor_torques(self):
        """Return the motor torques (left, right) [N m] of the last step."""
        return self._left_torque, self._right_torque
