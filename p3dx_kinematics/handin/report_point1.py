"""
Point 1 of the report: the pose after consecutive motions, worked step by step in tables.

The working is the library's (``motion_sequence.solve_motions``, the same call as
``pose_calculator --method both``), fed with the motions the run's metrics saved; it is
typeset as one table per method, a column per motion and a row per partial result, so it
reads like the hand calculation it replaces. No rclpy.
"""

import math

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.language import _
from p3dx_kinematics.handin.report_blocks import Equation, Heading, Paragraph, Table
from p3dx_kinematics.handin.report_sections import angle_as_pi, arc_blocks, pose_text
from p3dx_kinematics.kinematics.motion_sequence import (ASSIGNMENT_INITIAL_POSE,
                                                        ASSIGNMENT_MOTIONS, METHODS, Motion,
                                                        ROBOT_FRAME, solve_motions)

# The course's 2019 solution of the assignment's task: [11.4455, 0.2192, -pi/8], the Euler
# x and y with another theta.
ORIGINAL_SOLUTION_THETA = '−π/8'


def saved_motions(metrics, where):
    """Return ``(initial_pose, [Motion])`` saved in a pose_calculator run's metrics."""
    try:
        initial = tuple(float(v) for v in metrics['initial_pose'])
        motions = [Motion(str(m['frame']), tuple(float(v) for v in m['velocity']),
                          float(m['duration_s'])) for m in metrics['motions']]
    except (KeyError, TypeError, ValueError, InputError) as error:
        raise InputError(f'{where}: expected initial_pose and motions (frame, velocity, '
                         f'duration_s) as pose_calculator --results-dir writes them '
                         f'({error})') from None
    if len(initial) != 3:
        raise InputError(f'{where}: initial_pose must be 3 numbers, got {len(initial)}')
    return initial, motions


def vector(values, digits=4):
    """Return numbers as ``[a, b, c]`` with ``digits`` decimals and true minus signs."""
    # round() first, + 0.0 after: sin(-pi) = -1.2e-16 reads 0.000, not -0.000
    return '[' + ', '.join(f'{round(float(v), digits) + 0.0:.{digits}f}'.replace('-', '−')
                           for v in values) + ']'


def _matrix(rows):
    return '\n'.join(vector(row, 3) for row in rows)


def working_table(steps, method):
    """
    Return the working of one method: a column per motion, a row per partial result.

    ``steps`` are ``solve_motions`` steps of ``method`` ('exact' or 'euler').
    """
    header = (_('quantity'),) + tuple(_('motion {index}').format(index=s.index)
                                      for s in steps)
    times, t = [], 0.0
    for step in steps:
        times.append(f'{t:g} → {t + step.motion.duration_s:g}')
        t += step.motion.duration_s

    def frame(step):
        return _('robot R') if step.motion.frame == ROBOT_FRAME else _('global I')

    rows = [
        (_('frame of the velocity'),) + tuple(frame(s) for s in steps),
        (_('velocity given [m/s, m/s, rad/s]'),)
        + tuple(vector(s.motion.velocity) for s in steps),
        (_('t [s]'),) + tuple(times),
        (_('start pose ξ_I [m, m, rad]'),) + tuple(vector(s.start_pose) for s in steps),
        (_('R(θ)⁻¹ at the start'),) + tuple(
            _matrix(s.rotation_inverse) if s.motion.frame == ROBOT_FRAME else '–'
            for s in steps),
        (_('ξ̇_I = R(θ)⁻¹ ξ̇_R at the start'),)
        + tuple(vector(s.global_velocity) for s in steps),
    ]
    if method == 'exact':
        rows += [
            (_('Δθ = θ̇ t [rad]'),)
            + tuple(f'{s.displacement[2]:.4f}'.replace('-', '−') for s in steps),
            (_('arc chord in the start frame R [m]'),) + tuple(
                vector(s.arc_chord_robot) if s.arc_chord_robot is not None else '–'
                for s in steps),
            (_('displacement in I = R(θ)⁻¹ · chord'),) + tuple(
                vector(s.displacement) if s.arc_chord_robot is not None
                else vector(s.displacement) + ' = ξ̇_I t' for s in steps),
        ]
    else:
        rows.append((_('displacement = ξ̇_I t'),)
                    + tuple(vector(s.displacement) for s in steps))
    rows.append((_('end pose ξ_I [m, m, rad]'),) + tuple(vector(s.end_pose) for s in steps))
    return Table(header, tuple(rows))


def pose_calculator_blocks(run, _context=None):
    """Return the body of point 1: parameters, equations, the working, the result."""
    initial, motions = saved_motions(run.metrics, run.metrics_path)
    results = {method: solve_motions(initial, motions, method) for method in METHODS}
    rows = tuple((str(i), _('robot R') if m.frame == ROBOT_FRAME else _('global I'),
                  ', '.join(f'{v:g}' for v in m.velocity), f'{m.duration_s:g}')
                 for i, m in enumerate(motions, start=1))
    exact, euler = (results[method][-1].end_pose if results[method] else initial
                    for method in METHODS)
    total_s = sum(m.duration_s for m in motions)
    blocks = [
        Heading(3, _('Parameters')),
        Paragraph(_('Start pose ξ_I0 = {pose}; the motions, each velocity held '
                    'constant:').format(pose=pose_text(initial))),
        Table((_('motion'), _('frame'), _('velocity [ẋ, ẏ, θ̇] [m/s, m/s, rad/s]'),
               _('duration [s]')), rows),
        Heading(3, _('Equations')),
        Paragraph(_('R(θ) maps vectors of the global frame I into the robot frame R '
                    '(Siegwart); a robot-frame velocity seen in I is ξ̇_I = R(θ)⁻¹ ξ̇_R:')),
        Equation(r'\dot{x}_I = \cos\theta\,\dot{x}_R - \sin\theta\,\dot{y}_R,\qquad '
                 r'\dot{y}_I = \sin\theta\,\dot{x}_R + \cos\theta\,\dot{y}_R,\qquad '
                 r'\dot{\theta}_I = \dot{\theta}_R'),
        *arc_blocks(),
        Paragraph(_('A velocity constant in frame I moves the robot on a straight line: '
                    'ξ_1 = ξ_0 + ξ̇_I t. For comparison, one Euler step per motion, with '
                    'R(θ_0)⁻¹ taken at the motion’s start, as the course’s 2019 solution '
                    'computed it; it equals the exact result only while θ̇ = 0:')),
        Equation(r'\xi_1 = \xi_0 + R(\theta_0)^{-1}\,\dot{\xi}_R\,t'),
        Heading(3, _('Working, step by step')),
        Paragraph(_('The exact motion (closed-form arcs), computed by '
                    'p3dx_kinematics/kinematics/motion_sequence.py, the library that '
                    'pose_calculator --method both prints:')),
        working_table(results['exact'], 'exact'),
        Paragraph(_('One Euler step per motion, for comparison:')),
        working_table(results['euler'], 'euler'),
        Heading(3, _('Result')),
        Table((_('method'), 'x [m]', 'y [m]', 'θ [rad]', 'θ [°]'),
              tuple((method, f'{p[0]:.4f}', f'{p[1]:.4f}', f'{p[2]:.4f}',
                     f'{math.degrees(p[2]):.2f}')
                    for method, p in ((_('exact (arcs)'), exact),
                                      (_('one Euler step per motion'), euler)))),
        Paragraph(_('Answer: after {time} s the robot is at x = {x} m, y = {y} m, '
                    'θ = {theta} rad ({degrees}°), in the global frame I (the exact motion '
                    'along the arcs).').format(
                        time=f'{total_s:g}', x=f'{exact[0]:.4f}', y=f'{exact[1]:.4f}',
                        theta=f'{angle_as_pi(exact[2])}{exact[2]:.4f}',
                        degrees=f'{math.degrees(exact[2]):.2f}')),
        Paragraph(_('The Euler result is {distance} m from the exact one: the robot turns '
                    'while it moves, so it follows arcs, not straight lines.').format(
                        distance=f'{math.hypot(*(euler - exact)[:2]):.4f}')),
    ]
    if initial == ASSIGNMENT_INITIAL_POSE and tuple(motions) == ASSIGNMENT_MOTIONS:
        blocks.append(Paragraph(_(
            'The course’s 2019 solution gives the Euler x and y with θ = {original}; the '
            'headings of the motions add up to −5π/8 − π/4 · 2 = −9π/8, that is 7π/8 '
            'wrapped, as in both rows above.').format(original=ORIGINAL_SOLUTION_THETA)))
    return blocks
