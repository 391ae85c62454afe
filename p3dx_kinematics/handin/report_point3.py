"""
Point 3 of the report: the wheel-speed profile, the twist each line commands, the model.

The profile's lines come from the run's metrics (``profile_segments``), else from the
profile file it names; v, ω and the radius of each line follow from the wheel kinematics
with the run's r and l. No rclpy.
"""

import math
from pathlib import Path

from p3dx_kinematics.handin.language import _
from p3dx_kinematics.handin.report_blocks import Heading, Paragraph, Table
from p3dx_kinematics.handin.report_sections import (arc_blocks, number, simulator_blocks,
                                                    simulator_geometry,
                                                    wheel_kinematics_blocks)


def profile_segments(metrics):
    """Return the profile's segments as dicts (line, right, left, duration) or None."""
    segments = metrics.get('profile_segments')
    if isinstance(segments, list) and segments:
        return segments
    path = metrics.get('profile_path')
    if path and Path(path).is_file():
        from p3dx_kinematics.control.profiles import load_profile
        return [{'line': s.line_number, 'right_rad_s': s.right_rad_s,
                 'left_rad_s': s.left_rad_s, 'duration_s': s.duration_s}
                for s in load_profile(path)]
    return None


def profile_table(segments, r_m, separation_m):
    """Return the table of the profile's lines and the twist each one commands."""
    rows = []
    start = 0.0
    for segment in segments:
        right, left = segment['right_rad_s'], segment['left_rad_s']
        duration = segment['duration_s']
        v = r_m * (right + left) / 2.0 if r_m else math.nan
        omega = r_m * (right - left) / separation_m if r_m and separation_m else math.nan
        radius = f'{v / omega:.3f}' if omega else _('∞ (straight)')
        rows.append((str(segment['line']), number(right), number(left), number(duration),
                     f'{start:g}–{start + duration:g}', f'{v:.4f}', f'{omega:.4f}', radius))
        start += duration
    return Table((_('line'), 'φ̇_R [rad/s]', 'φ̇_L [rad/s]', _('duration [s]'), _('time [s]'),
                  'v [m/s]', 'ω [rad/s]', _('radius v/ω [m]')), tuple(rows))


def profile_blocks(run, _context=None):
    """Return the body of point 3: the profile table, the simulator, the equations."""
    metrics = run.metrics
    r_m, separation_m = simulator_geometry(metrics)
    blocks = [Heading(3, _('Parameters')),
              Paragraph(_('Profile file: {file} ({segments} segments, {duration} s).').format(
                  file=metrics.get('profile_file', _('not recorded')),
                  segments=metrics.get('segments', '?'),
                  duration=number(metrics.get('profile_duration_s', math.nan))))]
    segments = profile_segments(metrics)
    if segments is None:
        blocks.append(Paragraph(_('The run does not record the profile’s lines (neither '
                                  'profile_segments in its metrics nor a readable '
                                  'profile_path).')))
    else:
        blocks += [Paragraph(_('The profile’s lines and the twist each one commands (v, ω '
                               'from the wheel kinematics below, with the r and l of the '
                               'run):')),
                   profile_table(segments, r_m, separation_m)]
    blocks += simulator_blocks(metrics)
    blocks.append(Heading(3, _('Equations')))
    if r_m and separation_m:
        blocks += wheel_kinematics_blocks(r_m, separation_m)
    blocks += arc_blocks()
    blocks.append(Paragraph(_('The exact model (ideal_odom) holds each wheel-speed command '
                              'along its exact arc from the instant it acts; the position '
                              'error is the distance between the simulated robot and the '
                              'exact model at each odom sample.')))
    return blocks
