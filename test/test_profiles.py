"""Specification of the wheel-speed profile files: what is accepted, what is refused and how."""

import dataclasses
import errno
import math
from pathlib import Path

import numpy as np
from p3dx_kinematics.control.profiles import load_profile, parse_profile
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.command_history import CommandHistory
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics, WheelSpeeds
from p3dx_kinematics.package_paths import resources_directory
import pytest
from reference_kinematics import pose_after_segments

TABLE_1 = [(7.0, 0.0, 8.0), (2.0, 1.0, 10.0), (6.0, 2.0, 10.0), (-4.0, -2.0, 10.0)]
SHIPPED = ['taller2_profile.txt', 'square_profile.txt', 'figure_eight_profile.txt',
           'reverse_manoeuvre_profile.txt']


def triples(profile):
    return [(s.right_rad_s, s.left_rad_s, s.duration_s) for s in profile]


def refused(text, source='p.txt', **kwargs):
    with pytest.raises(InputError) as caught:
        parse_profile(text, source, **kwargs)
    return str(caught.value)


# ---- shipped files -------------------------------------------------------------------

def test_taller2_profile_is_table_1_in_the_seed_format():
    path = resources_directory() / 'taller2_profile.txt'
    assert path.read_text() == '4\n7 0 8\n2 1 10\n6 2 10\n-4 -2 10\n'
    profile = load_profile('taller2_profile.txt')
    assert triples(profile) == TABLE_1
    assert [s.start_s for s in profile] == [0.0, 8.0, 18.0, 28.0]
    assert profile.total_duration_s == 38.0
    assert profile.name == 'taller2_profile.txt'


@pytest.mark.parametrize('name', SHIPPED)
def test_every_shipped_profile_loads_within_the_p3dx_limits(name):
    profile = load_profile(name)
    assert len(profile) >= 2
    for segment in profile:
        assert max(abs(segment.right_rad_s), abs(segment.left_rad_s)) <= 12.3
        assert segment.duration_s > 0.0


@pytest.mark.parametrize('name', ['square_profile.txt', 'figure_eight_profile.txt'])
def test_closed_examples_come_back_to_the_start_pose(name):
    profile = load_profile(name)
    history = profile.schedule_on(CommandHistory([0.0, 0.0, 0.0]), 0.0)
    pose = history.pose_at(profile.total_duration_s)
    # The files round the wheel speeds to 1e-6 rad/s, hence millimetre-level closure.
    assert np.allclose(pose, [0.0, 0.0, 0.0], atol=1e-4)


def test_reverse_manoeuvre_backs_into_the_bay_facing_up():
    profile = load_profile('reverse_manoeuvre_profile.txt')
    history = profile.schedule_on(CommandHistory([0.0, 0.0, 0.0]), 0.0)
    assert any(s.right_rad_s < 0 and s.left_rad_s < 0 for s in profile)
    assert np.allclose(history.pose_at(profile.total_duration_s),
                       [1.95 - 0.8, -0.8, math.pi / 2], atol=1e-4)


# ---- accepted variants ---------------------------------------------------------------

@pytest.mark.parametrize('text', [
    '4\r\n7 0 8\r\n2 1 10\r\n6 2 10\r\n-4 -2 10\r\n',
    '\ufeff4\n7 0 8\n2 1 10\n6 2 10\n-4 -2 10\n',
    '4\n7\t0\t8\n2  1   10\n\t6 2 10\t\n  -4 -2 10',
    '4\n7 0 8\n2 1 10\n6 2 10\n-4 -2 10\n\n\n  \n',
    '# Table 1\n\n4   # segments\n7 0 8  # first\n# a remark\n2 1 10\n\n6 2 10\n-4 -2 10#end\n',
    '4\r7 0 8\r2 1 10\r6 2 10\r-4 -2 10\r',
    '4\n7.0 0.0 8.0\n+2 1e0 10\n6 2.0 1.0e1\n-4 -2 10.\n',
])
def test_accepted_variants_give_table_1(text):
    assert triples(parse_profile(text, 'variant.txt')) == TABLE_1


def test_segments_remember_their_line_numbers():
    profile = parse_profile('# c\n2\n\n1 1 1\n# c\n2 2 2\n', 'x.txt')
    assert [s.line_number for s in profile] == [4, 6]


def test_a_speed_exactly_at_the_limit_is_accepted():
    profile = parse_profile('1\n12.3 -12.3 1\n')
    assert triples(profile) == [(12.3, -12.3, 1.0)]


def test_a_lower_max_wheel_speed_is_honoured():
    assert 'beyond max_wheel_speed' in refused('1\n6 0 1\n', max_wheel_speed_rad_s=5.0)


# ---- refusals: one message with file, line and text ----------------------------------

def test_missing_file_lists_the_available_profiles():
    with pytest.raises(InputError) as caught:
        load_profile('no_such_profile.txt')
    message = str(caught.value)
    assert 'no_such_profile.txt' in message and 'not found' in message
    for name in SHIPPED:
        assert name in message


def test_missing_path_is_reported(tmp_path):
    with pytest.raises(InputError, match='not found'):
        load_profile(tmp_path / 'gone.txt')


def test_a_directory_is_not_a_profile(tmp_path):
    with pytest.raises(InputError, match='is not a file'):
        load_profile(tmp_path)


def test_a_path_is_read_as_a_path(tmp_path):
    path = tmp_path / 'mine.txt'
    path.write_bytes(b'\xef\xbb\xbf1\r\n1 2 3\r\n')
    profile = load_profile(str(path))
    assert triples(profile) == [(1.0, 2.0, 3.0)]
    assert profile.source == str(path)


def test_a_file_that_cannot_be_read_is_reported(tmp_path, monkeypatch):
    path = tmp_path / 'locked.txt'
    path.write_text('1\n1 1 1\n')

    def refuse(*_args, **_kwargs):
        raise PermissionError(errno.EACCES, 'Permission denied')
    monkeypatch.setattr(Path, 'read_text', refuse)
    with pytest.raises(InputError, match=f'^{path}: cannot be read: Permission denied$'):
        load_profile(path)


def test_binary_file_is_refused(tmp_path):
    path = tmp_path / 'bin.txt'
    path.write_bytes(b'\xff\xfe\x00\x01')
    with pytest.raises(InputError, match='not a UTF-8 text file'):
        load_profile(path)


@pytest.mark.parametrize('text', ['', '\n\n  \n', '# only a comment\n', '\ufeff'])
def test_empty_file_is_refused(text):
    message = refused(text)
    assert message.startswith('p.txt: the file is empty')
    assert 'number of segments' in message


@pytest.mark.parametrize('first, line', [
    ('four', 1), ('4.0', 1), ('0', 1), ('-2', 1), ('4 5', 1), ('7 0 8', 1), ('# c\n1.5', 2)])
def test_count_line_that_is_not_a_positive_integer_reports_line_number(first, line):
    message = refused(first + '\n1 1 1\n')
    shown = first.splitlines()[-1]
    assert message.startswith(f'p.txt, line {line}: "{shown}"')
    assert 'positive integer' in message


def test_fewer_data_lines_than_declared():
    message = refused('4\n7 0 8\n2 1 10\n\n')
    assert message.startswith('p.txt, line 4:')
    assert 'after 2 data line(s)' in message and 'declares 4' in message


def test_one_data_line_fewer_than_declared_is_refused():
    message = refused('3\n7 0 8\n2 1 10\n')
    assert message.startswith('p.txt, line 3: the file ends after 2 data line(s)')
    assert 'line 1 ("3") declares 3' in message


def test_exactly_the_declared_count_is_accepted():
    assert triples(parse_profile('2\n7 0 8\n2 1 10\n')) == [(7.0, 0.0, 8.0), (2.0, 1.0, 10.0)]


def test_one_data_line_more_than_declared_is_refused():
    message = refused('2\n7 0 8\n2 1 10\n6 2 10\n')
    assert message.startswith('p.txt, line 4: "6 2 10": more data lines than the 2 declared')


def test_more_data_lines_than_declared_names_the_first_extra_line():
    message = refused('2\n7 0 8\n2 1 10\n6 2 10\n-4 -2 10\n')
    assert message.startswith('p.txt, line 4: "6 2 10": more data lines than the 2')


@pytest.mark.parametrize('line, found', [('7 0', 2), ('7 0 8 9', 4), ('7', 1)])
def test_a_line_without_three_numbers(line, found):
    message = refused(f'2\n1 1 1\n{line}\n')
    assert message.startswith(f'p.txt, line 3: "{line}": {found} value(s) found')
    assert 'three numbers' in message


def test_comma_separated_values_get_a_hint():
    message = refused('1\n7,0,8\n')
    assert message.startswith('p.txt, line 2: "7,0,8"')
    assert 'not commas' in message


def test_decimal_comma_gets_a_hint():
    message = refused('1\n1,5 2 10\n')
    assert message.startswith('p.txt, line 2: "1,5 2 10": the right wheel speed "1,5"')
    assert 'use a decimal point: 1.5' in message


def test_a_word_is_not_a_number():
    message = refused('2\n1 1 1\n2 fast 10   # oops\n')
    assert message.startswith('p.txt, line 3: "2 fast 10   # oops": the left wheel speed "fast"')
    assert 'is not a number' in message


@pytest.mark.parametrize('token', ['nan', 'inf', '-Infinity', '1e400'])
def test_non_finite_values_are_refused(token):
    message = refused(f'1\n1 1 {token}\n')
    assert f'line 2: "1 1 {token}": the duration "{token}" is not a finite number' in message


@pytest.mark.parametrize('duration', ['0', '-1', '0.0'])
def test_duration_must_be_positive(duration):
    message = refused(f'1\n1 1 {duration}\n')
    assert message.startswith(f'p.txt, line 2: "1 1 {duration}": the duration')
    assert 'must be > 0 s' in message


@pytest.mark.parametrize('line, which', [('13 0 1', 'right'), ('0 -12.31 1', 'left')])
def test_wheel_speed_beyond_the_limit(line, which):
    message = refused(f'1\n{line}\n')
    assert message.startswith(f'p.txt, line 2: "{line}": the {which} wheel speed')
    assert 'beyond max_wheel_speed' in message and '12.3 rad/s' in message


def test_the_loaded_file_name_is_in_the_message(tmp_path):
    path = tmp_path / 'bad.txt'
    path.write_text('1\n1 1 0\n')
    with pytest.raises(InputError, match=f'^{path}, line 2'):
        load_profile(path)


# ---- the timeline --------------------------------------------------------------------

def test_segment_at_follows_the_cumulative_durations():
    profile = parse_profile('4\n7 0 8\n2 1 10\n6 2 10\n-4 -2 10\n')
    t0 = 3.25
    assert profile.switch_times(t0) == [3.25, 11.25, 21.25, 31.25, 41.25]
    assert profile.segment_index_at(3.0, t0) is None
    assert profile.segment_index_at(3.25, t0) == 0
    assert profile.segment_index_at(11.25 - 1e-9, t0) == 0
    assert profile.segment_index_at(11.25, t0) == 1
    assert profile.segment_at(30.0, t0).line_number == 4
    assert profile.segment_index_at(41.25, t0) is None
    assert profile.wheel_speeds_at(35.0, t0) == WheelSpeeds(left=-2.0, right=-4.0)
    assert profile.wheel_speeds_at(50.0, t0) == WheelSpeeds(0.0, 0.0)


def test_the_timeline_starts_at_time_0_by_default():
    profile = parse_profile('2\n7 0 8\n2 1 10\n')
    assert profile.switch_times() == [0.0, 8.0, 18.0]
    assert profile.segment_index_at(0.0) == 0 and profile.segment_index_at(-0.5) is None
    assert profile.segment_at(17.9).line_number == 3 and profile.segment_at(18.0) is None
    assert profile.wheel_speeds_at(7.99) == WheelSpeeds(left=0.0, right=7.0)
    assert profile.wheel_speeds_at(8.5) == WheelSpeeds(left=1.0, right=2.0)
    assert profile.wheel_speeds_at(-0.01) == WheelSpeeds(0.0, 0.0)


def test_segments_are_read_only():
    segment = parse_profile('1\n1 1 1\n')[0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        segment.duration_s = 2.0


def test_schedule_on_gives_the_closed_form_pose_of_table_1():
    kinematics = DifferentialDriveKinematics()
    profile = load_profile('taller2_profile.txt')
    history = profile.schedule_on(CommandHistory([0.5, -1.0, 0.3], 2.0, kinematics), 2.0)
    pose = pose_after_segments([0.5, -1.0, 0.3], TABLE_1)
    assert np.allclose(history.pose_at(40.0), pose, atol=1e-12)
    # After the profile the robot stands still.
    assert np.allclose(history.pose_at(100.0), pose, atol=1e-12)
    assert np.allclose(history.body_velocity_at(40.0), 0.0)


def test_a_huge_line_is_quoted_cut_to_80_characters_with_its_length():
    line = '1 ' * 5_000_000  # 10 MB of numbers on one line
    message = refused(f'1\n{line}\n')
    shown = line.strip()[:80]
    assert f'"{shown}..." (9999999 characters)' in message
    assert len(message) < 400


def test_a_nul_byte_is_quoted_escaped_not_raw():
    message = refused('1\n1 1\x00 2\n')
    assert '\x00' not in message and '"1 1\\x00 2"' in message


def test_segments_shorter_than_a_period_are_counted():
    profile = parse_profile('3\n1 1 0.005\n2 2 0.5\n1 1 0.0199\n')
    assert profile.count_shorter_than(0.02) == 2
    assert profile.count_shorter_than(0.005) == 0
