"""Specification of RunKeeper: the runs of one recorder, resets, held runs, and the saves."""

import contextlib
import json
import time

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.ros.scenario_info import ScenarioInfo
from p3dx_kinematics.runs.folders import RunFolders
from p3dx_kinematics.runs.run_keeper import AbortPoints, RunKeeper
import pytest

PERIOD_S = 0.02  # odom period of the simulator below (50 Hz)


class Logger:
    """A node logger's three levels, kept as (level, message)."""

    def __init__(self):
        self.lines = []

    def info(self, message):
        self.lines.append(('info', message))

    def warning(self, message):
        self.lines.append(('warning', message))

    def error(self, message):
        self.lines.append(('error', message))


def keeper_in(tmp_path, logger=None, **hooks):
    folders = RunFolders(tmp_path, 'profile', clock=lambda: time.localtime(0))
    keeper = RunKeeper('profile', folders, logger or Logger(), **hooks)
    keeper.set_simulator({'publish_rate_hz': 1.0 / PERIOD_S})
    return keeper


def drive(keeper, first, count, start_s=0.0):
    """Record ``count`` odom samples k = first, ... at start_s + k * PERIOD_S, x = 0.1 k."""
    return [keeper.record_odom(start_s + k * PERIOD_S, (0.1 * k, 0.0, 0.0), 0.5, 0.0)
            for k in range(first, first + count)]


def test_an_older_stamp_ends_the_run_and_starts_the_next_with_its_own_index(tmp_path):
    keeper = keeper_in(tmp_path)
    drive(keeper, 0, 5)
    result, = drive(keeper, 0, 1)  # the sim was reset: time 0 again
    assert result.reset_from_s == pytest.approx(4 * PERIOD_S)
    assert result.ended.run_index == 0 and len(result.ended.recording.sim) == 5
    assert keeper.run_index == 1 and keeper.run_size() == (1, 1)


def test_a_step_of_more_than_one_and_a_half_periods_is_a_gap_with_its_missing_samples(tmp_path):
    keeper = keeper_in(tmp_path)
    drive(keeper, 0, 3)
    result, = drive(keeper, 6, 1)  # samples 3, 4 and 5 lost
    assert result.gap == {'from_s': pytest.approx(2 * PERIOD_S),
                          'to_s': pytest.approx(6 * PERIOD_S), 'missing_samples': 3}
    assert drive(keeper, 7, 1)[0].gap is None


def test_a_run_that_waits_for_its_final_word_is_held_and_saved_when_the_word_comes(tmp_path):
    keeper = keeper_in(tmp_path)
    keeper.file_info(ScenarioInfo(final=False, t_s=0.0))
    drive(keeper, 0, 5)
    ended = drive(keeper, 0, 1)[0].ended
    assert keeper.end_run(ended, since='t0') == [] and keeper.holding_run
    # The word about the ended run comes after the first sample of the next run.
    completed, missing = keeper.file_info(ScenarioInfo(final=True, t_s=4 * PERIOD_S,
                                                       metrics={'aborted': 'reset'}))
    assert completed is ended and missing == 0 and not keeper.holding_run
    saved = keeper.save_if_worth(completed, 'reset')
    assert saved.metrics['outcome'] == 'aborted' and saved.metrics['samples'] == 5
    assert keeper.final_infos == 1


def test_a_held_run_is_given_up_only_when_its_wait_is_over(tmp_path):
    keeper = keeper_in(tmp_path)
    keeper.file_info(ScenarioInfo(final=False, t_s=0.0))
    drive(keeper, 0, 5)
    keeper.end_run(drive(keeper, 0, 1)[0].ended, since=10.0)
    assert keeper.take_held(expired=lambda since: since < 10.0) is None
    assert keeper.take_held(expired=lambda since: since <= 10.0).run_index == 0
    assert not keeper.holding_run


def test_a_lone_sample_without_a_final_word_is_not_saved_and_says_which_run_the_files_keep(
        tmp_path):
    logger = Logger()
    keeper = keeper_in(tmp_path, logger)
    drive(keeper, 0, 5)
    keeper.save_current('reset')
    drive(keeper, 0, 1)
    assert keeper.save_current('shutdown') is None
    assert logger.lines[-1] == ('info', 'run 1 has a single sample and no final word of its '
                                'scenario: not saved (the files keep run 0)')
    assert [save.run_index for save in keeper.saved_runs] == [0]


def test_a_lone_sample_with_its_final_word_is_the_whole_run(tmp_path):
    keeper = keeper_in(tmp_path)
    drive(keeper, 0, 1)
    keeper.file_info(ScenarioInfo(final=True, t_s=0.0))
    assert keeper.save_current('stopped').metrics['samples'] == 1


def test_exact_poses_from_before_the_reset_are_kept_for_the_next_run(tmp_path):
    keeper = keeper_in(tmp_path)
    for k in range(5):
        keeper.record_exact(k * PERIOD_S, (0.1 * k, 0.0, 0.0))
    drive(keeper, 0, 5)
    keeper.record_exact(0.0, (0.0, 1.0, 0.0))  # the next run's, before its first odom
    drive(keeper, 0, 1)
    assert keeper.recording_snapshot().exact.poses.tolist() == [[0.0, 1.0, 0.0]]


def test_the_exact_stream_is_complete_at_the_end_s_of_the_final_word(tmp_path):
    """A scenario node that has gone while the simulation ran on: odom goes on, ideal_odom not."""
    keeper = keeper_in(tmp_path)
    keeper.file_info(ScenarioInfo(final=False, t_s=0.0))
    for k in range(10):
        keeper.record_exact(k * PERIOD_S, (0.1 * k, 0.0, 0.0))
    drive(keeper, 0, 25)  # odom up to 0.48 s, ideal_odom up to 0.18 s
    assert keeper.missing_for_save() == ['ideal_odom up to 0.480 s (has 0.180 s)',
                                         'final scenario_info']
    keeper.file_info(ScenarioInfo(final=True, t_s=9 * PERIOD_S, end_s=10 * PERIOD_S))
    assert keeper.missing_for_save() == ['ideal_odom up to 0.200 s (has 0.180 s)']
    keeper.record_exact(10 * PERIOD_S, (1.0, 0.0, 0.0))
    assert keeper.missing_for_save() == []
    assert keeper.recording_snapshot().exact_end_s == pytest.approx(10 * PERIOD_S)


def test_a_final_word_without_end_s_leaves_the_exact_stream_to_the_simulated_one(tmp_path):
    keeper = keeper_in(tmp_path)
    for k in range(10):
        keeper.record_exact(k * PERIOD_S, (0.1 * k, 0.0, 0.0))
    drive(keeper, 0, 25)
    keeper.file_info(ScenarioInfo(final=True, t_s=9 * PERIOD_S))
    assert keeper.missing_for_save() == ['ideal_odom up to 0.480 s (has 0.180 s)']
    drive(keeper, 0, 1)  # a reset: the next run knows nothing of the last one's end
    assert keeper.recording_snapshot().exact_end_s is None


def test_a_third_signal_after_the_data_leaves_the_data_and_skips_the_figures(tmp_path):
    figures = []

    def check():  # the signal latch's, once a third signal came
        raise KeyboardInterrupt

    keeper = keeper_in(tmp_path, write_figures=lambda *args: figures.append(args) or {},
                       abort=AbortPoints(deferred=contextlib.nullcontext,
                                         abortable=contextlib.nullcontext, check=check))
    drive(keeper, 0, 5)
    with pytest.raises(KeyboardInterrupt):
        keeper.save_current('shutdown')
    folder = tmp_path / 'profile' / '19700101-000000'
    assert sorted(path.name for path in folder.iterdir()) == [
        'profile_metrics.json', 'profile_trajectory.csv']
    assert json.loads((folder / 'profile_metrics.json').read_text())['samples'] == 5
    assert figures == []
    assert not keeper.has_unsaved_data  # a later shutdown does not save it all again


def test_a_bag_that_cannot_be_completed_is_a_failed_save_but_the_data_are_written(tmp_path):
    def close_bag(run_index):
        raise InputError(f'bag of run {run_index}: disk full')

    keeper = keeper_in(tmp_path, close_bag=close_bag)
    drive(keeper, 0, 5)
    saved = keeper.save_current('stopped')
    assert keeper.failed_saves == ['results of run 0 not (all) saved: bag of run 0: disk full']
    assert sorted(saved.paths) == ['metrics_json', 'trajectory_csv']
    assert keeper.save_current('request') is None  # nothing new to save


def test_a_bag_is_completed_only_by_the_saves_that_end_the_run(tmp_path):
    closed = []
    keeper = keeper_in(tmp_path, close_bag=lambda run_index: closed.append(run_index))
    drive(keeper, 0, 5)
    keeper.save_current('request')
    drive(keeper, 5, 1)
    keeper.save_current('shutdown')
    assert closed == [0]
