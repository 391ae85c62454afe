"""p3dx_demo's own arguments: the go_to_pose gains, and one helpful line for an unknown one."""

import json

from p3dx_kinematics.apps import demo_arguments, p3dx_demo as demo
from p3dx_kinematics.control.polar_control import DEFAULT_K_ALPHA, DEFAULT_K_BETA
import pytest
from ros_harness import latest_run


def error_line(capsys):
    """Return stderr, asserting it is a single line."""
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.e2e
def test_go_to_pose_k_rho_3_runs_with_k_rho_3_in_its_metrics(tmp_path):
    assert demo.main(['p3dx_demo', 'go_to_pose', 'k_rho:=3', 'real_time_factor:=0',
                      'show:=false', 'bag:=false', f'results_dir:={tmp_path}']) == 0
    metrics = json.loads((latest_run(tmp_path, 'go_to_pose') / 'go_to_pose_metrics.json')
                         .read_text())
    assert (metrics['k_rho'], metrics['k_alpha'], metrics['k_beta']) == (
        3.0, DEFAULT_K_ALPHA, DEFAULT_K_BETA)
    assert 'k_rho=3,' in metrics['title']
    assert metrics['goal_reached'] is True


@pytest.mark.parametrize('arguments, condition', [
    (['k_rho:=30'], 'k_alpha - k_rho > 0 is required, got k_alpha=20.0, k_rho=30.0'),
    (['k_beta:=1.5'], 'k_beta < 0 is required (Siegwart sign), got k_beta=1.5'),
    (['k_rho:=-1', 'k_alpha:=8', 'k_beta:=-1.5'], 'k_rho > 0 is required, got k_rho=-1.0'),
])
def test_unstable_gains_are_refused_with_the_stability_conditions(capsys, arguments, condition):
    assert demo.main(['p3dx_demo', 'go_to_pose', *arguments]) == demo.EXIT_USAGE
    line = error_line(capsys)
    assert line.startswith('p3dx_demo: error: go_to_pose gains are not locally stable: ')
    assert condition in line
    assert line.endswith('(conditions k_rho > 0, k_beta < 0, k_alpha - k_rho > 0)')


def test_gains_take_number_expressions_and_a_bad_one_is_named_as_typed(capsys):
    options = demo_arguments.build_argument_parser().parse_args(
        demo_arguments.launch_style_to_options(
            ['go_to_pose', 'k_rho:=3', 'k_alpha:=8', 'k_beta:=-3/2']))
    demo_arguments.check_options(options)
    assert options.gains == {'k_rho': 3.0, 'k_alpha': 8.0, 'k_beta': -1.5}
    assert demo.main(['p3dx_demo', 'go_to_pose', 'k_alpha:=eight']) == demo.EXIT_USAGE
    assert 'k_alpha:=eight' in error_line(capsys)


def test_gains_without_the_go_to_pose_scenario_are_refused(capsys):
    assert demo.main(['p3dx_demo', 'profile', 'k_rho:=3']) == demo.EXIT_USAGE
    assert error_line(capsys) == (
        'p3dx_demo: error: k_rho:=3: the gains are those of the go_to_pose scenario; run '
        'p3dx_demo go_to_pose k_rho:=3')


def test_help_lists_the_gains(capsys):
    with pytest.raises(SystemExit):
        demo.main(['p3dx_demo', '--help'])
    text = capsys.readouterr().out
    for name in ('k_rho', 'k_alpha', 'k_beta'):
        assert f'--{name}' in text
    assert 'k_rho:=3' in ' '.join(text.split())


@pytest.mark.parametrize('token, hint', [
    ('k_rh:=3', 'did you mean k_rho:=?'),
    ('real_time:=0', 'did you mean real_time_factor:=?'),
    ('max_linear_speed:=0.5', 'see p3dx_demo --help'),
])
def test_an_unknown_argument_gets_one_line_with_the_closest_and_the_ros_args_form(
        capsys, token, hint):
    assert demo.main(['p3dx_demo', 'go_to_pose', token]) == demo.EXIT_USAGE
    name, value = token.split(':=')
    assert error_line(capsys) == (
        f'p3dx_demo: error: {token}: p3dx_demo has no argument {name} ({hint}); a parameter '
        f'of a node is given as --ros-args -p {name}:={value}')
