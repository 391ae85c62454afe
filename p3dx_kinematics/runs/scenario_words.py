"""
A scenario node's words as a recorder files them: which run each is about, which events are new.

A word is one decoded ``scenario_info`` (``p3dx_kinematics.ros.scenario_info.ScenarioInfo``:
title, metrics, final, ``t_s``, events with ``events_from`` and ``events_of``). It may cross
a sim reset on its way: the scenario node's word about the run that the reset ended can come
after the first sample of the next run, and a word about the next run (teleop saw the clock
go back) before it. ``run_spoken_of`` tells them apart by ``t_s``, the sim time the word
speaks at. Each event travels once; ``EventNumbering`` keeps a repeated message from adding
it twice and counts those lost on the way. No rclpy here.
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
