"""Specification of the teleop key decoding and the key -> twist -> hold-to-drive rules."""


from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.teleop.commands import (
    binding_for_key, braking_deceleration_m_s2, Command, HoldToDrive, key_map_lines, Motion,
    release_note, status_line, stepped_speed, stepped_speeds, top_speed_m_s,
    twist_for_motion)
from p3dx_kinematics.teleop.keys import (
    decode_keys, KEY_CTRL_C, KEY_DOWN, KEY_ESC, KEY_LEFT, KEY_RIGHT, KEY_UNKNOWN, KEY_UP,
    KeyDecoder, QueueKeySource)
import pytest


def test_arrow_keys_in_normal_and_application_cursor_mode():
    assert decode_keys(b'\x1b[A\x1b[B\x1b[C\x1b[D') == [KEY_UP, KEY_DOWN, KEY_RIGHT, KEY_LEFT]
    assert decode_keys(b'\x1bOA\x1bOD') == [KEY_UP, KEY_LEFT]


def test_arrow_with_modifier_is_still_the_arrow():
    assert decode_keys(b'\x1b[1;5A\x1b[1;2C') == [KEY_UP, KEY_RIGHT]


def test_wasd_and_symbols_are_plain_characters():
    assert decode_keys(b'wasdq e+-') == ['w', 'a', 's', 'd', 'q', ' ', 'e', '+', '-']


def test_ctrl_c_is_a_key_in_raw_mode():
    assert decode_keys(b'w\x03') == ['w', KEY_CTRL_C]


def test_sequence_split_across_reads_is_completed_by_the_next_read():
    decoder = KeyDecoder(esc_timeout_s=0.05)
    assert decoder.feed(b'w\x1b', 0.0) == ['w']
    assert decoder.pending
    assert decoder.feed(b'[', 0.01) == []
    assert decoder.feed(b'Ds', 0.02) == [KEY_LEFT, 's']
    assert not decoder.pending


def test_split_sequence_is_not_broken_by_a_flush_before_the_timeout():
    decoder = KeyDecoder(esc_timeout_s=0.05)
    decoder.feed(b'\x1b[', 0.0)
    assert decoder.flush(0.04) == []
    assert decoder.feed(b'B', 0.045) == [KEY_DOWN]


def test_lone_esc_is_reported_after_the_timeout_and_never_waits_for_more():
    decoder = KeyDecoder(esc_timeout_s=0.05)
    assert decoder.feed(b'\x1b', 1.0) == []
    assert decoder.flush(1.02) == []
    assert decoder.flush(1.05) == [KEY_ESC]
    assert decoder.feed(b'w', 1.1) == ['w']


def test_esc_then_a_key_after_the_timeout_gives_both():
    decoder = KeyDecoder(esc_timeout_s=0.05)
    decoder.feed(b'\x1b', 0.0)
    assert decoder.feed(b'w', 0.5) == [KEY_ESC, 'w']


def test_double_esc_and_alt_key():
    assert decode_keys(b'\x1b\x1b[A') == [KEY_ESC, KEY_UP]
    assert decode_keys(b'\x1bw') == [KEY_ESC, 'w']


def test_unknown_sequences_are_swallowed_whole():
    assert decode_keys(b'\x1b[15~w\x1b[2~') == [KEY_UNKNOWN, 'w', KEY_UNKNOWN]


def test_utf8_character_split_across_reads():
    decoder = KeyDecoder()
    assert decoder.feed('ñ'.encode()[:1], 0.0) == []
    assert decoder.feed('ñ'.encode()[1:], 0.0) == ['ñ']


def test_queue_key_source_returns_each_key_once():
    source = QueueKeySource()
    source.push('w', KEY_UP)
    assert source.poll() == ['w', KEY_UP]
    assert source.poll() == []


def test_key_map_is_natural_and_case_insensitive():
    assert binding_for_key(KEY_UP) is binding_for_key('w') is binding_for_key('W') \
        is Motion.FORWARD
    assert binding_for_key(KEY_DOWN) is binding_for_key('s') is Motion.BACKWARD
    assert binding_for_key(KEY_LEFT) is binding_for_key('a') is Motion.TURN_LEFT
    assert binding_for_key(KEY_RIGHT) is binding_for_key('d') is Motion.TURN_RIGHT
    assert binding_for_key('q') is Motion.FORWARD_LEFT
    assert binding_for_key('e') is Motion.FORWARD_RIGHT
    assert binding_for_key(' ') is binding_for_key('k') is Motion.STOP
    assert binding_for_key('+') is Command.SPEED_UP
    assert binding_for_key('-') is Command.SPEED_DOWN
    assert binding_for_key('h') is Command.HELP
    assert binding_for_key(KEY_CTRL_C) is Command.QUIT
    assert binding_for_key('9') is None


def test_twists_follow_speed_and_turn_radius():
    assert twist_for_motion(Motion.FORWARD, 0.5, 0.5) == (0.5, 0.0)
    assert twist_for_motion(Motion.BACKWARD, 0.5, 0.5) == (-0.5, 0.0)
    assert twist_for_motion(Motion.TURN_LEFT, 0.5, 0.5) == (0.0, 1.0)
    assert twist_for_motion(Motion.TURN_RIGHT, 0.8, 0.5) == (0.0, -1.6)
    assert twist_for_motion(Motion.FORWARD_LEFT, 0.4, 0.5) == pytest.approx((0.4, 0.8))
    assert twist_for_motion(Motion.BACKWARD_LEFT, 0.4, 0.5) == pytest.approx((-0.4, -0.8))
    assert twist_for_motion(Motion.STOP, 0.4, 0.5) == (0.0, 0.0)


def test_fast_arc_is_scaled_down_keeping_its_curvature():
    geometry = DifferentialDriveGeometry()
    top = geometry.max_linear_speed_m_s
    linear, angular = twist_for_motion(Motion.FORWARD_LEFT, top, 0.5, geometry)
    # Outer (right) wheel exactly at its limit: r phi_dot = v + l omega = top.
    assert linear + geometry.half_separation_m * angular == pytest.approx(top)
    assert linear / angular == pytest.approx(0.5)


def test_top_speed_is_the_rounded_wheel_limit_and_saturates_to_it():
    assert top_speed_m_s() == 1.2
    assert twist_for_motion(Motion.FORWARD, 1.2, 0.5) == pytest.approx((0.0975 * 12.3, 0.0))


def test_speed_keys_scale_and_stay_within_limits():
    assert stepped_speed(0.5, Command.SPEED_UP, 1.2) == pytest.approx(0.55)
    assert stepped_speed(0.55, Command.SPEED_DOWN, 1.2) == pytest.approx(0.5)
    assert stepped_speed(1.15, Command.SPEED_UP, 1.19925) == 1.19925
    assert stepped_speed(0.01, Command.SPEED_DOWN, 1.2) == 0.01


def test_hold_to_drive_stops_key_timeout_after_the_last_press():
    hold = HoldToDrive(0.6)
    assert hold.press(Motion.FORWARD, 10.0)
    assert not hold.press(Motion.FORWARD, 10.3)  # key repeat: same motion
    assert not hold.expire(10.8)
    assert hold.expire(10.9)
    assert hold.motion is Motion.STOP
    assert not hold.expire(11.0)  # only once


def test_hold_to_drive_latches_with_zero_timeout():
    hold = HoldToDrive(0.0)
    hold.press(Motion.TURN_LEFT, 0.0)
    assert not hold.expire(1e6)
    assert hold.motion is Motion.TURN_LEFT


def test_frozen_clock_expires_nothing_and_a_clock_going_back_stops():
    hold = HoldToDrive(0.6)
    hold.press(Motion.FORWARD, 5.0)
    assert not hold.expire(5.0)  # simulation paused: time stands still
    assert hold.expire(0.0)  # simulation reset: sim time back to 0


def test_negative_timeout_is_refused():
    with pytest.raises(ValueError):
        HoldToDrive(-1.0)


def test_a_repeating_key_ends_repeat_timeout_after_its_last_press():
    hold = HoldToDrive(0.6, repeat_timeout_s=0.2)
    hold.press(Motion.FORWARD, 0.0)
    assert not hold.expire(0.5)  # the terminal's delay before the first repeat
    hold.press(Motion.FORWARD, 0.5)  # a repeat: from now on 0.2 s
    hold.press(Motion.FORWARD, 0.53)
    assert not hold.expire(0.72)
    assert hold.expire(0.73)
    hold.press(Motion.FORWARD, 1.0)  # a new press after the stop is a tap again
    assert not hold.expire(1.5)
    assert hold.expire(1.6)


def test_a_different_motion_key_is_a_new_tap():
    hold = HoldToDrive(0.6, repeat_timeout_s=0.2)
    hold.press(Motion.FORWARD, 0.0)
    hold.press(Motion.FORWARD, 0.5)
    hold.press(Motion.TURN_LEFT, 0.55)
    assert not hold.expire(1.1)
    assert hold.expire(1.15)


def test_repeat_timeout_is_capped_by_key_timeout():
    hold = HoldToDrive(0.3, repeat_timeout_s=1.0)
    hold.press(Motion.BACKWARD, 0.0)
    hold.press(Motion.BACKWARD, 0.1)
    assert hold.expire(0.4)


def test_linear_and_turning_keys_step_one_speed_and_both_keys_keep_the_radius():
    # omega_s = v_s / R = 0.5 / 0.5 = 1.0 rad/s at the start.
    assert stepped_speeds(0.5, 0.5, Command.SPEED_UP, 1.2) == (0.55, 0.5)
    speed, radius = stepped_speeds(0.5, 0.5, Command.LINEAR_UP, 1.2)
    assert (speed, speed / radius) == pytest.approx((0.55, 1.0))
    speed, radius = stepped_speeds(0.5, 0.5, Command.LINEAR_DOWN, 1.2)
    assert (speed, speed / radius) == pytest.approx((0.455, 1.0))
    speed, radius = stepped_speeds(0.5, 0.5, Command.TURN_UP, 1.2)
    assert (speed, speed / radius) == pytest.approx((0.5, 1.1))
    speed, radius = stepped_speeds(0.5, 0.5, Command.TURN_DOWN, 1.2)
    assert (speed, speed / radius) == pytest.approx((0.5, 0.909))
    # R stays within its range: 0.5 m/s over 0.05 m is the fastest turn, 10 rad/s.
    assert stepped_speeds(0.5, 0.05, Command.TURN_UP, 1.2) == (0.5, 0.05)
    assert binding_for_key('r') is Command.LINEAR_UP and binding_for_key('G') is Command.TURN_DOWN


def test_key_map_fits_80_columns_and_names_every_bound_key():
    lines = key_map_lines(10.0, 10.0)  # the widest figures the parameters allow
    assert len(lines) == 4 and max(len(line) for line in lines) <= 79
    assert lines[0] == ('Hold a key to drive; released, stops 10.00 s after a tap, 10.00 s '
                        'after holding')
    text = ' '.join(lines)
    for key in 'wiasjdlqueozmc.,kxhrftg+-':
        assert f' {key} ' in f' {text} ' or f' {key}' in text, key
    latched = key_map_lines(0.0, 0.2)[0]
    assert latched == 'Hold a key to drive; keys latch (key_timeout 0): space stops'


def test_status_line_at_its_longest_is_79_columns():
    widest = status_line('stopped', 1.2, 24.0, Motion.FORWARD_RIGHT, -1.2, -7.27)
    assert widest == ('STOPPED | set 1.20 m/s 24.00 rad/s | keys ignored      v -1.20 w -7.27 '
                      '| h keys')
    running = status_line('running', 1.2, 24.0, Motion.FORWARD_RIGHT, 0.9, -1.8)
    assert running == ('running | set 1.20 m/s 24.00 rad/s | forward-right arc v +0.90 w -1.80 '
                       '| h keys')
    assert len(widest) == len(running) == 79
    assert status_line(None, 0.5, 1.0, Motion.STOP, 0.0, 0.0).startswith('no sim  | ')


VREP_CONFIG = {'motor_model': 'vrep', 'physical_parameters': {
    'max_acceleration_m_s2': 20.0, 'friction_coefficient': 0.8, 'caster_load_share': 0.2,
    'trans_decel_m_s2': None}}


def test_braking_is_the_smallest_of_ramp_motor_and_grip():
    # Grip: 0.8 * 9.81 m/s^2 * (1 - 0.2) of the weight on the driven tyres = 6.2784 m/s^2.
    assert braking_deceleration_m_s2(VREP_CONFIG) == pytest.approx(6.2784)
    ramped = {'physical_parameters': dict(VREP_CONFIG['physical_parameters'],
                                          trans_decel_m_s2=0.3)}
    assert braking_deceleration_m_s2(ramped) == 0.3
    assert braking_deceleration_m_s2({'motor_model': 'other'}) is None


def test_release_note_gives_the_run_on_distance():
    # 0.9 m/s * 0.2 s + 0.9^2 / (2 * 6.2784) = 0.18 + 0.0645 = 0.24 m.
    note = release_note(VREP_CONFIG, 0.9, 0.6, 0.2)
    assert note == 'motor_model vrep: brakes at 6.3 m/s^2; at 0.90 m/s a held key runs on ~0.24 m'
    assert len(note) <= 79
    assert release_note(VREP_CONFIG, 0.9, 0.0, 0.2) is None  # latched keys: no release
