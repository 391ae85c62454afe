"""Specification of the undeclared-parameter check (issue 15, item 8): names only."""

from p3dx_kinematics.ros.parameter_names import closest_name, undeclared_message, undeclared_names

SIMULATOR = {'wheel_radius', 'wheel_separation', 'max_wheel_speed', 'cmd_timeout',
             'use_sim_time'}


def test_a_misspelt_name_is_reported_with_the_declared_name_it_resembles():
    assert undeclared_names({'wheel_radiu': 0.1, 'cmd_timeout': 1.0}, SIMULATOR) == [
        ('wheel_radiu', 'wheel_radius')]


def test_a_name_like_nothing_declared_has_no_suggestion():
    assert undeclared_names(['frobnicate'], SIMULATOR) == [('frobnicate', None)]


def test_declared_names_and_qos_overrides_are_not_reported():
    given = ['use_sim_time', 'qos_overrides./clock.publisher.depth']
    assert undeclared_names(given, SIMULATOR) == []


def test_the_closest_of_several_candidates_wins():
    assert closest_name('results_dri', {'results_dir', 'redraw_rate', 'scenario'}) == \
        'results_dir'


def test_the_message_names_the_parameter_the_node_and_the_suggestion():
    assert undeclared_message('kalpha', 'k_alpha', '/go_to_pose') == (
        'parameter kalpha (given on the command line or in a params file) is not a '
        'parameter of /go_to_pose: ignored; did you mean k_alpha?')
