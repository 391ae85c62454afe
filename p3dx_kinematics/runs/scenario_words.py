"""
A scenario node's words as a recorder files them: which run each is about, which events are new.

A word is one decoded ``scenario_info`` (``p3dx_kinematics.ros.scenario_info.ScenarioInfo``:
title, metrics, final, ``t_s``, ``clock_resets``, events with ``events_from`` and
``events_of``). It may cross a sim reset on its way: the scenario node's word about the run
that the reset ended can come after the first sample of the next run, and a word about the
next run (teleop saw the clock go back) before it. ``WordRuns`` tells them apart by the
clock resets the publisher counts, the same in every word of one run; a publisher's first
word, and a word that does not count them, go by ``t_s``, the sim time the word speaks at
(``run_spoken_of``). Each event travels once; ``EventNumbering`` keeps a repeated message
from adding it twice and counts those lost on the way. No rclpy here.
"""

CURRENT, ENDED, NEXT = 'current', 'ended', 'next'
NEXT_RUN_MARGIN_S = 1.0
"""A word this much [s] before the run's last sample is about a run after a reset not seen
yet: a node's clock lags the odom stamps by a sample or two, never by a second."""
STAMP_TOLERANCE_S = 1e-9
"""Same-stamp tolerance [s]: sim-time stamps are whole nanoseconds."""


def run_spoken_of(t_s, last_s, ended_last_s=None):
    """
    Return which run a word at sim time ``t_s`` [s] is about: CURRENT, ENDED or NEXT.

    ``last_s`` is the current run's last sample (None: no sample yet), ``ended_last_s`` the
    last sample of a run that a reset ended and that still waits for its word (None: none).
    A word later than the current run's last sample and near the ended run's end is the
    ended run's; one well before the current run's last sample is the next run's.
    """
    if t_s is None or last_s is None:
        return CURRENT
    if ended_last_s is not None and t_s > last_s + STAMP_TOLERANCE_S \
            and t_s >= ended_last_s - NEXT_RUN_MARGIN_S:
        return ENDED
    if t_s < last_s - NEXT_RUN_MARGIN_S:
        return NEXT
    return CURRENT


class WordRuns:
    """
    The recorder run each publisher (``events_of``) spoke of last, with its clock resets.

    A word with as many resets as its publisher's word before is about that word's run,
    and one with more is about a run that many later: a word held up on the way (a loaded
    machine, a simulation many times faster than real time) still goes to its run, however
    far the samples are ahead of its ``t_s``.
    """

    def __init__(self):
        """Start having heard no one."""
        self._last = {}

    def spoken_of(self, word, current, last_s, held=None, held_last_s=None):
        """
        Return which run ``word`` is about: CURRENT, ENDED or NEXT; remember it.

        ``current`` is the recorder's run index, ``last_s`` [s] its last sample (None: none
        yet), ``held`` the index of a run a reset ended that waits for its word (None: none)
        and ``held_last_s`` [s] that run's last sample.
        """
        counted = word.clock_resets is not None and word.events_of is not None
        known = self._last.get(word.events_of) if counted else None
        if known is None:
            run = run_spoken_of(word.t_s, last_s, held_last_s)
        else:
            resets, index = known
            spoken = index + max(0, word.clock_resets - resets)
            run = NEXT if spoken > current else ENDED if spoken == held else CURRENT
        if counted:
            filed = current + 1 if run == NEXT else held if run == ENDED else current
            self._last[word.events_of] = (word.clock_resets, filed)
        return run


class EventNumbering:
    """The count of events a recorder has had from the publisher it hears (``events_of``)."""

    def __init__(self):
        """Start having heard no one."""
        self._source = None
        self._expected = 0

    def fresh(self, word):
        """
        Return ``(events of word not seen before, how many were lost before them)``.

        A repeated message adds nothing, one after a lost message says how many were lost,
        a new publisher (a restarted node) counts from 0. A message of the whole list (no
        ``events_from``) is returned as it is: it replaces the run's list.
        """
        if word.events_from is None:
            return word.events, 0
        if word.events_of != self._source:
            self._source, self._expected = word.events_of, 0
        missing = max(0, word.events_from - self._expected)
        seen = max(0, self._expected - word.events_from)
        self._expected = max(self._expected, word.events_from + len(word.events))
        return word.events[seen:], missing


def file_word(recording, word, events, missing):
    """Put what ``word`` says, with its fresh ``events`` and ``missing`` count, into a run."""
    whole_list = word.events_from is None
    recording.set_info(title=word.title, metrics=word.metrics, final=word.final,
                       exact_label=word.exact_label, events=events if whole_list else None)
    if not whole_list:
        recording.add_events(events)
    recording.missing_events += missing
    if word.final and word.end_s is not None:
        recording.exact_end_s = float(word.end_s)
