"""scenario_info both ways, and how a recorder files each word: the run it is about, new events."""

import json

from p3dx_kinematics.ros.scenario_info import decode, encode, ScenarioInfo
from p3dx_kinematics.runs.scenario_words import CURRENT, ENDED, EventNumbering, NEXT, \
    run_spoken_of, WordRuns
import pytest


def test_a_message_goes_there_and_back_unchanged():
    info = ScenarioInfo(scenario='profile', title='profile t.txt', metrics={'segments': 4},
                        final=False, exact_label=None, t_s=8.0, events=[(8.0, 'line 3')],
                        events_from=1, events_of='a1b2', clock_resets=2)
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
    ('{"clock_resets": 1.5}', '"clock_resets" must be a count >= 0'),
    ('not json', 'Expecting value'),
])
def test_a_malformed_message_is_a_value_error_that_says_what_is_wrong(text, fragment):
    with pytest.raises(ValueError, match=fragment):
        decode(text)


@pytest.mark.parametrize('t_s, last_s, ended_last_s, run', [
    (None, 5.0, None, CURRENT),     # a node that has handled no sample yet
    (3.0, None, None, CURRENT),     # the first word, before any sample
    (5.02, 5.0, None, CURRENT),     # a node one sample ahead of the recorder
    (4.5, 5.0, None, CURRENT),      # a clock a little behind
    (0.0, 5.0, None, NEXT),         # the clock went back: about the run after a reset
    (6.48, 0.02, 6.48, ENDED),      # the word about the run the reset ended
    (0.04, 0.02, 6.48, CURRENT),    # the new run's own word, one sample ahead
])
def test_a_word_goes_to_the_run_it_speaks_of(t_s, last_s, ended_last_s, run):
    assert run_spoken_of(t_s, last_s, ended_last_s) == run


def counted(t_s, clock_resets, source='a'):
    return ScenarioInfo(t_s=t_s, events_of=source, clock_resets=clock_resets)


def test_a_counted_word_goes_to_its_run_by_the_resets_not_by_its_time():
    runs = WordRuns()
    assert runs.spoken_of(counted(None, 0), 0, None) == CURRENT
    # 0 s against samples at 5 s: by time the next run's, by the count this one's.
    assert run_spoken_of(0.0, 5.0) == NEXT
    assert runs.spoken_of(counted(0.0, 0), 0, 5.0) == CURRENT
    assert runs.spoken_of(counted(0.0, 1), 0, 5.0) == NEXT      # teleop saw time go back
    assert runs.spoken_of(counted(0.1, 1), 0, 5.0) == NEXT      # still before that run
    assert runs.spoken_of(counted(0.2, 1), 1, 0.1) == CURRENT   # the recorder is there now
    # A word of the run a reset ended, which is held for it, comes after the reset.
    ending = WordRuns()
    assert ending.spoken_of(counted(6.0, 0, 'b'), 0, 6.0) == CURRENT
    assert ending.spoken_of(counted(0.0, 0, 'b'), 1, 0.02, held=0, held_last_s=6.48) == ENDED
    # Without the count (a hand-written publisher), or a publisher's first word: by time.
    assert ending.spoken_of(ScenarioInfo(t_s=0.0), 0, 5.0) == NEXT
    assert WordRuns().spoken_of(counted(0.0, 0, 'c'), 0, 5.0) == NEXT


def test_events_are_numbered_per_publisher_repeats_add_nothing_losses_are_counted():
    numbering = EventNumbering()

    def word(events_from, count, source='a'):
        return ScenarioInfo(events=[(float(events_from + i), 'e') for i in range(count)],
                            events_from=events_from, events_of=source)
    assert numbering.fresh(word(0, 2)) == ([(0.0, 'e'), (1.0, 'e')], 0)
    assert numbering.fresh(word(0, 2)) == ([], 0)  # the same message again
    assert numbering.fresh(word(1, 2)) == ([(2.0, 'e')], 0)  # overlapping
    assert numbering.fresh(word(5, 1)) == ([(5.0, 'e')], 2)  # 3 and 4 were lost
    assert numbering.fresh(word(0, 1, 'b')) == ([(0.0, 'e')], 0)  # a restarted node
