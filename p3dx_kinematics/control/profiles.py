"""
Wheel-speed profile files (assignment point 3): parsing, validation and the segment timeline.

The seed's format, one item per line::

    N                       # the number of segments, a positive integer
    right left duration     # N lines: right and left wheel speed [rad/s], duration [s]

What real files contain is accepted too: CRLF or CR line ends, a UTF-8 byte-order mark,
tabs or several spaces between the numbers, blank lines anywhere, and ``#`` comments (a
whole line, or the rest of a line after a number). Wheel speeds are positive when the wheel
drives the robot forward; each pair holds for its duration, one after the other.

Anything else is refused with an :class:`~p3dx_kinematics.errors.InputError` whose one
message names the file, the line number, the offending text and what was expected.
"""

import bisect
from dataclasses import dataclass
import math
from pathlib import Path
import re

from p3dx_kinematics.errors import InputError, quote_input
from p3dx_kinematics.kinematics.robot_geometry import P3DX_MAX_WHEEL_SPEED_RAD_S
from p3dx_kinematics.kinematics.wheel_model import WheelSpeeds
from p3dx_kinematics.package_paths import available_resources, find_resource

COMMENT_MARK = '#'
PROFILE_SUFFIX = '.txt'
_DECIMAL_COMMA = re.compile(r'^[+-]?\d*,\d+$')


@dataclass(frozen=True)
class ProfileSegment:
    """
    One line of a profile: wheel speeds [rad/s] held for ``duration_s`` [s].

    ``start_s`` is the segment's start relative to the start of the profile (the sum of
    the durations before it); ``line_number`` is its line in the file (1-based).
    """

    right_rad_s: float
    left_rad_s: float
    duration_s: float
    start_s: float
    line_number: int

    @property
    def wheels(self):
        """Return the segment's WheelSpeeds [rad/s]."""
        return WheelSpeeds(left=self.left_rad_s, right=self.right_rad_s)

    @property
    def end_s(self):
        """Return the end [s] of the segment relative to the start of the profile."""
        return self.start_s + self.duration_s


class WheelSpeedProfile:
    """
    A validated sequence of wheel-speed segments on a timeline that starts at 0 s.

    Segment ``i`` is in force on ``[start_time + start_i, start_time + start_(i+1))``; after
    the last one the profile is over and the wheels are to stand still.
    """

    def __init__(self, segments, source='<profile>'):
        """Keep ``segments`` (ProfileSegment, in order, back to back) read from ``source``."""
        self.segments = tuple(segments)
        if not self.segments:
            raise InputError(f'{source}: a profile needs at least one segment')
        self.source = str(source)

    @property
    def name(self):
        """Return the file name of the source (for titles and logs)."""
        return Path(self.source).name

    @property
    def total_duration_s(self):
        """Return the duration [s] of the whole profile."""
        return self.segments[-1].end_s

    def __len__(self):
        """Return the number of segments."""
        return len(self.segments)

    def __iter__(self):
        """Iterate over the segments in order."""
        return iter(self.segments)

    def __getitem__(self, index):
        """Return segment ``index``."""
        return self.segments[index]

    def switch_times(self, start_time_s=0.0):
        """
        Return the absolute start times [s] of every segment, then the end of the profile.

        These floats are THE switch times: the node switches on them and the exact model is
        fed with them, so both agree to the last bit.
        """
        start = float(start_time_s)
        return [start + segment.start_s for segment in self.segments] + [
            start + self.total_duration_s]

    def count_shorter_than(self, period_s):
        """Return how many segments last less than ``period_s`` [s] (an odom period)."""
        return sum(segment.duration_s < period_s for segment in self.segments)

    def segment_index_at(self, time_s, start_time_s=0.0):
        """
        Return the index of the segment in force at ``time_s``, or None before or after.

        Times are absolute [s]; the profile starts at ``start_time_s``.
        """
        return segment_index_in(self.switch_times(start_time_s), time_s)

    def segment_at(self, time_s, start_time_s=0.0):
        """Return the ProfileSegment in force at ``time_s`` [s], or None outside the profile."""
        index = self.segment_index_at(time_s, start_time_s)
        return None if index is None else self.segments[index]

    def wheel_speeds_at(self, time_s, start_time_s=0.0):
        """Return the WheelSpeeds [rad/s] commanded at ``time_s``: zero outside the profile."""
        segment = self.segment_at(time_s, start_time_s)
        return WheelSpeeds(0.0, 0.0) if segment is None else segment.wheels

    def schedule_on(self, history, start_time_s):
        """
        Feed every segment, then the final stop, into a CommandHistory at its switch time.

        The whole profile is known in advance, so the exact model holds each command from
        its nominal switch time, whatever the rate at which anything is later queried.
        """
        switches = self.switch_times(start_time_s)
        for segment, switch_s in zip(self.segments, switches):
            history.set_wheel_speeds(switch_s, segment.wheels)
        history.set_wheel_speeds(switches[-1], WheelSpeeds(0.0, 0.0))
        return history


def segment_index_in(switch_times_s, time_s):
    """
    Return the index of the segment in force at ``time_s``, or None before or after.

    ``switch_times_s`` are ``WheelSpeedProfile.switch_times()``: the segments' absolute start
    times [s], then the profile's end. A binary search: a call costs O(log n) for n segments.
    """
    if time_s < switch_times_s[0] or time_s >= switch_times_s[-1]:
        return None
    return bisect.bisect_right(switch_times_s, time_s) - 1


def parse_profile(text, source='<string>', max_wheel_speed_rad_s=P3DX_MAX_WHEEL_SPEED_RAD_S):
    """
    Parse the text of a profile file and return a validated WheelSpeedProfile.

    ``source`` names the file in error messages; every wheel speed must satisfy
    ``|speed| <= max_wheel_speed_rad_s`` [rad/s].
    """
    if text.startswith('\ufeff'):
        text = text[1:]
    lines = [(number, _strip_comment(raw), raw.strip())
             for number, raw in enumerate(text.splitlines(), start=1)]
    content = [(number, body, raw) for number, body, raw in lines if body]
    if not content:
        raise InputError(
            f'{source}: the file is empty (no data, only blank lines or comments); expected '
            'a first line with the number of segments N, then N lines "right left duration"')
    count_line, count_body, count_raw = content[0]
    count = _parse_count(count_body, count_raw, source, count_line)
    data = content[1:]
    if len(data) > count:
        number, _, raw = data[count]
        raise InputError(
            f'{source}, line {number}: {quote_input(raw)}: more data lines than the {count} '
            f'declared on line {count_line}; fix the count or remove the extra lines')
    if len(data) < count:
        last_line = len(lines)
        raise InputError(
            f'{source}, line {last_line}: the file ends after {len(data)} data line(s) but '
            f'line {count_line} ({quote_input(count_raw)}) declares {count}; expected {count} '
            'lines "right left duration"')
    segments = []
    start_s = 0.0
    for number, body, raw in data:
        right, left, duration = _parse_segment(
            body, raw, source, number, max_wheel_speed_rad_s)
        segments.append(ProfileSegment(right, left, duration, start_s, number))
        start_s += duration
    return WheelSpeedProfile(segments, source)


def load_profile(name_or_path, max_wheel_speed_rad_s=P3DX_MAX_WHEEL_SPEED_RAD_S):
    """
    Read and validate a profile: a bare file name is looked up in the package's resources/.

    Anything with a directory part (or an existing file in the working directory) is a
    path. A missing file is reported with the list of the profiles shipped in resources/.
    """
    path = find_resource(str(name_or_path))
    if not path.is_file():
        available = ', '.join(available_resources(PROFILE_SUFFIX)) or 'none'
        what = 'is not a file' if path.exists() else 'not found'
        raise InputError(
            f'profile file "{name_or_path}" {what} (looked for {path}); profiles available '
            f'in resources/: {available}')
    try:
        text = path.read_text(encoding='utf-8-sig')
    except UnicodeDecodeError as error:
        raise InputError(
            f'{path}: not a UTF-8 text file (byte {error.start}); expected a plain text '
            'profile') from None
    except OSError as error:
        raise InputError(f'{path}: cannot be read: {error.strerror}') from None
    return parse_profile(text, str(path), max_wheel_speed_rad_s)


def _strip_comment(raw_line):
    return raw_line.split(COMMENT_MARK, 1)[0].strip()


def _parse_count(body, raw, source, line_number):
    tokens = body.split()
    expected = 'expected the number of segments N, a positive integer such as 4'
    if len(tokens) != 1:
        raise InputError(
            f'{source}, line {line_number}: {quote_input(raw)}: {expected}, alone on the line')
    try:
        count = int(tokens[0])
    except ValueError:
        raise InputError(
            f'{source}, line {line_number}: {quote_input(raw)} is not a positive integer; '
            f'{expected}'
        ) from None
    if count <= 0:
        raise InputError(
            f'{source}, line {line_number}: {quote_input(raw)}: the count must be at least 1; '
            f'{expected}')
    return count


def _parse_segment(body, raw, source, line_number, max_wheel_speed_rad_s):
    where = f'{source}, line {line_number}: {quote_input(raw)}'
    expected = 'expected three numbers "right left duration" (rad/s, rad/s, s)'
    tokens = body.split()
    if len(tokens) != 3:
        hint = ''
        if ',' in body:
            hint = ('; separate the numbers with spaces or tabs, not commas, and write '
                    'decimals with a point (1.5)')
        raise InputError(f'{where}: {len(tokens)} value(s) found, {expected}{hint}')
    values = []
    for token, what in zip(tokens, ('right wheel speed', 'left wheel speed', 'duration')):
        try:
            value = float(token)
        except ValueError:
            hint = ''
            if _DECIMAL_COMMA.match(token):
                hint = f' (use a decimal point: {token.replace(",", ".")})'
            elif ',' in token:
                hint = ' (separate the numbers with spaces or tabs, not commas)'
            raise InputError(
                f'{where}: the {what} {quote_input(token)} is not a number{hint}; {expected}'
            ) from None
        if not math.isfinite(value):
            raise InputError(
                f'{where}: the {what} {quote_input(token)} is not a finite number; {expected}')
        values.append(value)
    right, left, duration = values
    for value, what in ((right, 'right wheel speed'), (left, 'left wheel speed')):
        if abs(value) > max_wheel_speed_rad_s:
            raise InputError(
                f'{where}: the {what} {value:g} rad/s is beyond max_wheel_speed; expected '
                f'|speed| <= {max_wheel_speed_rad_s:g} rad/s')
    if duration <= 0.0:
        raise InputError(f'{where}: the duration {duration:g} s must be > 0 s')
    return right, left, duration
