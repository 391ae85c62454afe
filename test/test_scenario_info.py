"""The scenario_info format, both ways: what a scenario node says and what the recorder reads."""

import json

from p3dx_kinematics.ros.scenario_info import decode, encode, ScenarioInfo
import pytest


def test_a_message_goes_there_and_back_unchanged():
    info = ScenarioInfo(scenario='profile', title='profile t.txt', metrics={'segments': 4},
                        final=False, exact_label=None, t_s=8.0, events=[(8.0, 'line 3')],
                        events_from=1, events_of='a1b2')
    assert decode(encode(info)) == info


def test_what_is_not_said_is_left_out_but_t_s_is_always_there():
    data = json.loads(encode(ScenarioInfo(scenario='teleop', title='speed 0.50 m/s')))
    assert data == {'scenario': 'teleop', 'title': 'speed 0.50 m/s', 'metrics': {},
                    't_s': None, 'events': []}
    assert decode(json.dumps(data)).final is None  # teleop gives no final word


def test_a_message_of_the_whole_list_has_no_events_from():
    info = decode(json.dumps({'events': [{'t_s': 1, 'label': 'x'}, {'t_s': 2, 'label': 'y'}]}))
    assert info.events == [(1.0, 'x'), (2.0, 'y')] and info.events_from is None


@pytest.mark.parametrize('text, fragment', [
    ('[1, 2]', 'not a JSON object'),
    ('{"metrics": [1]}', '"metrics" is not a JSON object'),
    ('{"events": [{"t_s": 1}]}', 'malformed'),
    ('{"events": [{"t_s": "NaN", "label": "x"}]}', 'an event t_s must be a finite number'),
    ('{"t_s": Infinity}', '"t_s" must be a finite number'),
    ('{"events_from": -1}', '"events_from" must be a count >= 0'),
    ('{"events_from": true}', '"events_from" must be a count >= 0'),
    ('not json', 'Expecting value'),
])
def test_a_malformed_message_is_a_value_error_that_says_what_is_wrong(text, fragment):
    with pytest.raises(ValueError, match=fragment):
        decode(text)
