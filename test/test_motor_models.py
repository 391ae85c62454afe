"""The simulator's motor presets and the firmware ramps, on the physics core (no ROS)."""

from dataclasses import fields
import math

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.command_history import CommandHistory
from p3dx_kinematics.kinematics.wheel_model import WheelSpeeds
from p3dx_sim.physics.motor_models import MOTOR_MODELS, physical_parameters
from p3dx_sim.physics.pymunk_model import P3dxPhysicalParameters, P3dxPhysics
from p3dx_sim.physics.velocity_ramp import ramp_toward, RampRates, WheelSetPointRamp
import pytest

R, L = 0.0975, 0.165
H = 0.02


def step_from_rest(motor_model, left, right, duration_s):
    """Return (times, v, omega) of a wheel-speed step from rest, one sample per step."""
    physics = P3dxPhysics(parameters=physical_parameters(motor_model))
    physics.set_wheel_targets(left, right)
    samples = []
    for _ in range(int(round(duration_s / physics.step_size_s))):
        physics.step()
        _, _, _, forward, _, yaw_rate = physics.state()
        samples.append((physics.time_s, forward, yaw_rate))
    return samples


def first_time_within(samples, index, target, tolerance=0.02):
    """Return the time after which sample column ``index`` stays within ``tolerance``."""
    outside = [s[0] for s in samples if abs(s[index] - target) > tolerance * abs(target)]
    return max(outside, default=0.0)


# ---- the ramp itself ---------------------------------------------------------------------

def test_ramp_grows_at_the_acceleration_and_shrinks_at_the_deceleration():
    assert ramp_toward(0.0, 1.0, 0.3, 0.5, 0.02) == pytest.approx(0.006)
    assert ramp_toward(0.6, 1.0, 0.3, 0.5, 0.02) == pytest.approx(0.606)
    assert ramp_toward(0.6, 0.0, 0.3, 0.5, 0.02) == pytest.approx(0.59)
    assert ramp_toward(-0.6, -1.0, 0.3, 0.5, 0.02) == pytest.approx(-0.606)
    assert ramp_toward(-0.6, 0.0, 0.3, 0.5, 0.02) == pytest.approx(-0.59)


def test_ramp_brakes_to_zero_before_reversing():
    assert ramp_toward(0.6, -1.0, 0.3, 0.5, 0.02) == pytest.approx(0.59)
    # 0.004 at 0.5: zero after 8 ms, then 12 ms of acceleration at 0.3 the other way.
    assert ramp_toward(0.004, -1.0, 0.3, 0.5, 0.02) == pytest.approx(-0.3 * 0.012)
    assert ramp_toward(0.0, -1.0, 0.3, 0.5, 0.02) == pytest.approx(-0.006)


def test_ramp_reaches_a_near_target_exactly_and_an_infinite_rate_at_once():
    assert ramp_toward(0.999, 1.0, 0.3, 0.5, 0.02) == 1.0
    assert ramp_toward(0.0, 7.0, math.inf, math.inf, 0.02) == 7.0
    assert ramp_toward(3.0, -7.0, math.inf, math.inf, 0.02) == -7.0


def test_wheel_ramp_without_rates_passes_the_command_through_unchanged():
    ramp = WheelSetPointRamp(RampRates(), R, L)
    assert ramp.step(0.1, 7.3, H) == (0.1, 7.3)


def test_wheel_ramp_limits_translation_and_rotation_separately():
    ramp = WheelSetPointRamp(RampRates(0.3, 0.3, 1.0, 1.0), R, L)
    left, right = ramp.step(0.0, 7.0, H)
    # One step: v = 0.3 * 0.02 = 0.006 m/s and omega = 1.0 * 0.02 = 0.02 rad/s, written back
    # as wheel speeds R = (v + omega l) / r, L = (v - omega l) / r.
    assert right == pytest.approx((0.006 + 0.02 * L) / R)
    assert left == pytest.approx((0.006 - 0.02 * L) / R)


# ---- the presets -------------------------------------------------------------------------

def test_presets_are_sets_of_physical_parameters():
    assert physical_parameters('custom') == P3dxPhysicalParameters()
    for name in MOTOR_MODELS:
        preset = physical_parameters(name)
        changed = {f.name for f in fields(preset)
                   if getattr(preset, f.name) != getattr(P3dxPhysicalParameters(), f.name)}
        assert changed == set(MOTOR_MODELS[name]), name


def test_explicit_parameters_win_over_the_preset():
    assert physical_parameters('vrep', max_acceleration_m_s2=3.0).max_acceleration_m_s2 == 3.0
    assert physical_parameters('p3dx', trans_accel_m_s2=0.5).trans_accel_m_s2 == 0.5


def test_an_unknown_motor_model_is_refused_with_the_choices():
    with pytest.raises(InputError, match="vrep, p3dx, custom, got 'vrpe'"):
        physical_parameters('vrpe')


@pytest.mark.parametrize('field, value', [
    ('trans_accel_m_s2', 0.0), ('rot_decel_rad_s2', -1.0), ('trans_decel_m_s2', math.nan),
    ('rot_accel_rad_s2', -math.inf), ('max_acceleration_m_s2', math.inf),
])
def test_ramp_rates_must_be_positive_and_only_they_may_be_infinite(field, value):
    with pytest.raises(InputError, match=field):
        P3dxPhysicalParameters(**{field: value})


# ---- step responses ----------------------------------------------------------------------

def test_vrep_reaches_the_yaw_rate_of_line_1_of_table_1_within_0_15_s():
    samples = step_from_rest('vrep', 0.0, 7.0, 1.0)
    omega = 0.0975 * 7.0 / 0.33  # r (R - L) / 2l = 2.068 rad/s
    assert first_time_within(samples, 2, omega) <= 0.15


def test_p3dx_accelerates_at_the_trans_accel_ramp():
    samples = step_from_rest('p3dx', 0.5 / R, 0.5 / R, 2.0)
    by_time = {round(t, 6): v for t, v, _ in samples}
    # 0.3 m/s^2 from rest: 0.15 m/s at 0.5 s, 0.3 m/s at 1 s, within 5 %.
    assert by_time[0.5] == pytest.approx(0.15, rel=0.05)
    assert by_time[1.0] == pytest.approx(0.30, rel=0.05)
    assert samples[-1][1] == pytest.approx(0.5, rel=1e-3)


def test_p3dx_turns_at_the_rot_accel_ramp():
    samples = step_from_rest('p3dx', -5.0, 5.0, 2.0)
    by_time = {round(t, 6): w for t, _, w in samples}
    alpha = math.radians(100.0)  # 100 deg/s^2
    assert by_time[0.5] == pytest.approx(alpha * 0.5, rel=0.05)
    assert by_time[1.0] == pytest.approx(alpha * 1.0, rel=0.05)


def test_p3dx_brakes_at_the_trans_decel_ramp():
    physics = P3dxPhysics(parameters=physical_parameters('p3dx'))
    physics.set_wheel_targets(0.5 / R, 0.5 / R)
    physics.advance(3.0)
    physics.set_wheel_targets(0.0, 0.0)
    physics.advance(1.0)
    assert physics.body_twist[0] == pytest.approx(0.5 - 0.3, rel=0.05)


@pytest.mark.parametrize('motor_model', list(MOTOR_MODELS))
@pytest.mark.parametrize('left, right', [(5.128, 5.128), (0.0, 7.0), (-5.0, 5.0)])
def test_steady_speeds_stay_within_0_1_percent_of_the_kinematics(motor_model, left, right):
    _, v, omega = step_from_rest(motor_model, left, right, 6.0)[-1]
    v_kinematic = R * (left + right) / 2.0
    omega_kinematic = R * (right - left) / (2.0 * L)
    # 0.1 % of the speed; on the spin, of the rim speed (the caster's drag leaves a forward
    # creep of about 1e-6 m/s).
    rim_m_s = R * max(abs(left), abs(right))
    assert v == pytest.approx(v_kinematic, rel=1e-3, abs=1e-3 * rim_m_s)
    assert omega == pytest.approx(omega_kinematic, rel=1e-3, abs=1e-9)


def test_vrep_follows_table_1_within_the_measured_bounds():
    """
    Table 1 open loop on the core, then 1 s at rest: the gap to the exact model.

    Measured (bench/bench_motors.py): final 0.013 m, max 0.097 m. The final figure is the
    issue's target (<= 0.03 m); the maximum is the first pivot's heading lag (5.7 deg, the
    tyres' friction limits the spin-up) carried along the later arcs.
    """
    physics = P3dxPhysics(parameters=physical_parameters('vrep'))
    history = CommandHistory((0.0, 0.0, 0.0))
    worst, time_s = 0.0, 0.0
    for right, left, duration in ((7, 0, 8), (2, 1, 10), (6, 2, 10), (-4, -2, 10), (0, 0, 1)):
        history.set_wheel_speeds(time_s, WheelSpeeds(left=left, right=right))
        physics.set_wheel_targets(left, right)
        for _ in range(int(round(duration / physics.step_size_s))):
            physics.step()
            gap = physics.pose[:2] - history.pose_at(physics.time_s)[:2]
            worst = max(worst, math.hypot(*gap))
        time_s += duration
    # The exact end pose of Table 1 from [0, 0, 0], worked out arc by arc.
    final = math.hypot(*(physics.pose[:2] - (0.49625377, -0.49919418)))
    assert final <= 0.03
    assert 0.05 < worst < 0.11
