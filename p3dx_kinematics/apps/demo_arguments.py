"""
The command line of ``p3dx_demo``: its own arguments, written as for ``ros2 launch``.

``name:=value`` (or ``--name value``) for p3dx_demo itself, ``--ros-args ...`` passed on to
every node; checked before any node exists (numbers, gains, the goal and start, the GUI),
and the ``--ros-args`` parameters checked against the scenario's nodes once they are built.
"""

import argparse
import math

from p3dx_kinematics.control.polar_control import DEFAULT_K_ALPHA, DEFAULT_K_BETA, \
    DEFAULT_K_RHO, PolarGains
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.gui.qt_display import qt_window_problem
from p3dx_kinematics.kinematics.limits import check_pose, limit_problem, MAX_ANGLE_RAD, \
    MAX_COORDINATE_M
from p3dx_kinematics.number_expressions import parse_number
from p3dx_kinematics.ros.parameter_names import closest_name, undeclared_names
from p3dx_kinematics.ros.parameters import declared_parameter_names, ros_argument_parameters
from p3dx_sim.physics.motor_models import DEFAULT_MOTOR_MODEL, MOTOR_MODELS

SCENARIOS = ('profile', 'go_to_pose', 'teleop')
# How to give p3dx_demo the parameters it sets on its nodes itself; the others it sets
# for each scenario (use_sim_time, scenario, initial_pose, wait_for_clients) cannot change.
DEMO_ARGUMENT_HINT = {
    'results_dir': 'write results_dir:={value} before --ros-args',
    'show': 'write show:={value} before --ros-args',
    'profile': 'write profile:={value} before --ros-args',
    'speed': 'write speed:={value} before --ros-args',
    'real_time_factor': 'write real_time_factor:={value} before --ros-args',
    'motor_model': 'write motor_model:={value} before --ros-args',
    'run_name': 'write run_name:={value} before --ros-args',
    'video': 'write video:={value} before --ros-args',
    'bag': 'write bag:={value} before --ros-args',
    'k_rho': 'write k_rho:={value} before --ros-args',
    'k_alpha': 'write k_alpha:={value} before --ros-args',
    'k_beta': 'write k_beta:={value} before --ros-args',
    'goal': 'write the goal as x:=... y:=... theta:=... before --ros-args',
}


def build_argument_parser():
    """Return the parser of p3dx_demo's own arguments (launch-file names)."""
    parser = argparse.ArgumentParser(
        prog='p3dx_demo',
        description='Run p3dx_kinematics scenarios in one process (no ros2 launch needed).',
        epilog='Arguments as in the launch files, name:=value, e.g. p3dx_demo go_to_pose '
               'x:=10 y:=5 theta:=1.57 k_rho:=3 real_time_factor:=0; any other parameter of a '
               'node: --ros-args -p name:=value')
    parser.add_argument('scenarios', nargs='+', choices=SCENARIOS, metavar='SCENARIO',
                        help='one or more of: ' + ', '.join(SCENARIOS))
    parser.add_argument('--profile', default='taller2_profile.txt',
                        help='profile scenario: file in resources/ or a path')
    parser.add_argument('--x', default='40', help='go_to_pose goal x [m]')
    parser.add_argument('--y', default='40', help='go_to_pose goal y [m]')
    parser.add_argument('--theta', default='pi/2',
                        help='go_to_pose goal heading [rad]; pi/2, -3*pi/4 work too')
    for name, default, law in (('k_rho', DEFAULT_K_RHO, 'v = k_rho rho'),
                               ('k_alpha', DEFAULT_K_ALPHA, 'omega = k_alpha alpha + ...'),
                               ('k_beta', DEFAULT_K_BETA, 'omega = ... + k_beta beta')):
        parser.add_argument(f'--{name}', default=None,
                            help=f'go_to_pose gain of {law} [1/s] (default {default:g}; '
                                 'unstable gains are refused: docs/go_to_pose.md)')
    parser.add_argument('--start', default='',
                        help='start pose x,y,theta [m, m, rad] (default: 0,0,-pi for '
                             'go_to_pose, 0,0,0 otherwise)')
    parser.add_argument('--speed', type=float, default=0.5, help='teleop speed [m/s]')
    parser.add_argument('--gui', type=str.lower, choices=('true', 'false'), default='false',
                        help='teleop: also open the speed GUI window')
    parser.add_argument('--real_time_factor', type=float, default=1.0,
                        help='1.0 real time, 0 as fast as possible')
    parser.add_argument('--motor_model', choices=tuple(MOTOR_MODELS), default=DEFAULT_MOTOR_MODEL,
                        help='simulator motor preset (see docs/simulator.md)')
    parser.add_argument('--results_dir', default='',
                        help='results folder (empty: the default results/)')
    parser.add_argument('--run_name', default='',
                        help='suffix of the run folders: results/<scenario>/<time>_<run_name>')
    parser.add_argument('--show', type=str.lower, choices=('true', 'false', 'auto'),
                        default='auto',
                        help='live plot window (auto: when a display exists)')
    parser.add_argument('--video', type=str.lower, choices=('true', 'false'), default='false',
                        help='also write run.mp4 into each run folder (p3dx_replay), after '
                             'the data files and figures')
    parser.add_argument('--bag', type=str.lower, choices=('true', 'false'), default='true',
                        help='record each run as a rosbag2 bag (MCAP) in its folder, bag/ '
                             '(docs/bags.md); false: no bag')
    parser.add_argument('--timeout', type=float, default=600.0,
                        help='wall-clock safety limit per scenario [s]')
    return parser


def split_ros_arguments(argv):
    """
    Split argv (program name first) into ``(own arguments, ROS arguments)``.

    The ROS arguments run from ``--ros-args`` to a closing ``--`` (or the end). This split
    must come before rclpy sees argv: rcl would take the launch-style ``name:=value``
    tokens outside ``--ros-args`` for (deprecated) remapping rules.
    """
    tokens = list(argv[1:])
    if '--ros-args' not in tokens:
        return tokens, []
    start = tokens.index('--ros-args')
    end = tokens.index('--', start) + 1 if '--' in tokens[start:] else len(tokens)
    return tokens[:start] + tokens[end:], tokens[start:end]


GAIN_NAMES = ('k_rho', 'k_alpha', 'k_beta')


def launch_style_to_options(argv):
    """
    Turn ``name:=value`` tokens into ``--name=value`` for argparse.

    One token, so that a value that starts with a minus (``theta:=-3*pi/4``) is not taken
    for an option.
    """
    options = []
    for token in argv:
        if ':=' in token and not token.startswith('-'):
            name, value = token.split(':=', 1)
            options.append(f'--{name}={value}')
        else:
            options.append(token)
    return options


def check_options(options):
    """
    Turn the goal and start into numbers; raise InputError for values no scenario can use.

    The goal and start take the number expressions of pose_calculator (``pi/2``); an error
    names the argument as it was typed (``theta:=pj``).
    """
    for name, limit, unit in (('x', MAX_COORDINATE_M, 'm'), ('y', MAX_COORDINATE_M, 'm'),
                              ('theta', MAX_ANGLE_RAD, 'rad')):
        text = getattr(options, name)
        value = parse_number(text, f'{name}:={text}')
        problem = limit_problem(value, limit, f'{name}:={text}: {name}', unit)
        if problem is not None:
            raise InputError(problem)
        setattr(options, name, value)
    check_gains(options)
    if options.start:
        parts = options.start.split(',')
        if len(parts) != 3:
            raise InputError(f'start:={options.start}: expected x,y,theta '
                             '(three numbers separated by commas, e.g. start:=0,0,-pi)')
        options.start = check_pose([parse_number(part, f'start:={options.start}')
                                    for part in parts], f'start:={options.start}:')
    else:
        options.start = None
    if options.gui == 'true':
        if 'teleop' not in options.scenarios:
            raise InputError('gui:=true: the speed GUI changes the teleop speed; run the '
                             'teleop scenario (p3dx_demo teleop gui:=true)')
        window_problem = qt_window_problem()
        if window_problem is not None:
            raise InputError(f'gui:=true: {window_problem}')
    if not (math.isfinite(options.timeout) and options.timeout > 0.0):
        raise InputError(f'timeout:={options.timeout:g}: expected a wall-clock limit > 0 s '
                         'per scenario, e.g. timeout:=600')


def check_gains(options):
    """
    Turn the gain arguments given into numbers in ``options.gains``; refuse unstable gains.

    Raises InputError with the stability conditions (``PolarGains.check``) before any node
    exists, and when gains are given without the go_to_pose scenario.
    """
    given = {name: getattr(options, name) for name in GAIN_NAMES
             if getattr(options, name) is not None}
    options.gains = {name: parse_number(text, f'{name}:={text}') for name, text in given.items()}
    if not options.gains:
        return
    if 'go_to_pose' not in options.scenarios:
        typed = ' '.join(f'{name}:={text}' for name, text in given.items())
        raise InputError(f'{typed}: the gains are those of the go_to_pose scenario; run '
                         f'p3dx_demo go_to_pose {typed}')
    defaults = {'k_rho': DEFAULT_K_RHO, 'k_alpha': DEFAULT_K_ALPHA, 'k_beta': DEFAULT_K_BETA}
    PolarGains(**{**defaults, **options.gains}).check()


def unknown_argument_problem(parser, tokens):
    """
    Return the error line about the first ``name:=value`` that p3dx_demo does not take, or None.

    The line names the closest argument it has, and says how a node's parameter is given.
    """
    # argparse keeps its options in _actions; --help lists the same names.
    known = {option[2:] for action in parser._actions for option in action.option_strings
             if option.startswith('--')} - {'help'}
    for token in tokens:
        name, separator, value = token.partition(':=')
        if separator and not token.startswith('-') and name not in known:
            closest = closest_name(name, known)
            hint = f'did you mean {closest}:=?' if closest else 'see p3dx_demo --help'
            return (f'{token}: p3dx_demo has no argument {name} ({hint}); a parameter of a '
                    f'node is given as --ros-args -p {name}:={value}')
    return None


def ros_argument_problems(nodes, set_by_demo):
    """
    Return the error lines about the ``--ros-args`` parameters given to a scenario's nodes.

    A parameter that p3dx_demo sets itself (``set_by_demo``, names) would be overridden
    silently, one that no node of the scenario declares ignored silently: both are refused.
    """
    given = {}
    for node in nodes:
        given.update(ros_argument_parameters(node))
    declared = set().union(*(declared_parameter_names(node) for node in nodes))
    problems = []
    for name in sorted(set(given) & set(set_by_demo)):
        value = given[name].value
        hint = DEMO_ARGUMENT_HINT.get(name, 'it cannot be changed here').format(value=value)
        problems.append(f'--ros-args -p {name}:={value}: p3dx_demo sets {name} itself; {hint}')
    for name, closest in undeclared_names(given, declared):
        hint = f'; did you mean {closest}?' if closest else ''
        problems.append(f'--ros-args -p {name}:={given[name].value}: no node of the '
                        f'scenario has a parameter {name}{hint}')
    return problems
