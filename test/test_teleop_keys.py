"""Specification of the teleop key decoding and the key -> twist -> hold-to-drive rules."""


from p3dx_kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.teleop_commands import (
    binding_for_key, Command, HoldToDrive, Motion, stepped_speed, top_speed_m_s,
    twist_for_motion)
from p3dx_kinematics.teleop_keys import (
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
