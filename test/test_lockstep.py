"""Specification of the lockstep roster: who takes part and who still owes an answer."""

from p3dx_kinematics.ros.lockstep import LockstepRoster


def test_an_answer_from_an_unknown_client_joins_it():
    roster = LockstepRoster()
    assert roster.answer('/plotter', 0) == 'joined'
    assert roster.answer('/plotter', 20_000_000) == 'answered'
    assert roster.members == ['/plotter']


def test_the_awaited_sample_is_owed_by_every_member_that_has_not_answered_it():
    roster = LockstepRoster()
    roster.join('/plotter')
    roster.join('/controller')
    roster.await_sample(0)
    assert roster.owing() == ['/controller', '/plotter']
    roster.answer('/plotter', 0)
    assert roster.owing() == ['/controller']
    roster.answer('/controller', 0)
    assert roster.owing() == []
    roster.await_sample(20_000_000)
    assert roster.owing() == ['/controller', '/plotter']


def test_an_answer_to_another_sample_does_not_count():
    roster = LockstepRoster()
    roster.answer('/plotter', 12_340_000_000)  # of an earlier simulator's run
    roster.await_sample(0)
    assert roster.owing() == ['/plotter']


def test_an_early_answer_counts_when_the_sample_is_awaited_later():
    # A client answered the sample a paused simulator published; start then awaits it.
    roster = LockstepRoster()
    roster.answer('/controller', 0)
    roster.await_sample(0)
    assert roster.owing() == []


def test_a_client_that_left_is_not_waited_for_and_its_late_answers_are_ignored():
    roster = LockstepRoster()
    roster.join('/controller')
    roster.await_sample(0)
    assert roster.leave('/controller') is True
    assert roster.owing() == []
    assert roster.answer('/controller', 0) == 'ignored'
    assert len(roster) == 0
    assert roster.join('/controller') is True  # it may come back explicitly


def test_a_dropped_client_rejoins_with_its_next_answer():
    roster = LockstepRoster()
    roster.join('/stalled')
    roster.await_sample(40_000_000)
    roster.drop(roster.owing())
    assert roster.owing() == [] and len(roster) == 0
    assert roster.answer('/stalled', 60_000_000) == 'joined'


def test_nothing_is_owed_before_a_sample_is_awaited():
    roster = LockstepRoster()
    roster.join('/plotter')
    assert roster.owing() == []
    assert roster.leave('/never_joined') is False
