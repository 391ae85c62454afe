"""
The runs of one recorder (path_plotter) and their saves.

Which run a sample belongs to, a run held after a sim reset, whether a run is worth
saving, and the save with its abort points. A recorder records one run at a time
(``RunRecording``). An odom stamp older than the run's last one (a sim reset) starts the
next run: the run that ended, if it has unsaved data, is saved at once, or held until its
scenario node's final word says how the reset ended it (``end_run``, ``file_info``; the
recorder saves it as it is when the word does not come, ``take_held``). ideal_odom
samples and scenario_info words of the next run that come before its first odom sample are
kept for it. Two neighbouring odom stamps more than 1.5 periods apart are a gap
(``runs.recording.sample_gap``).

A run of a single sample is saved only when the scenario's final word came with it (a goal
reached where the robot stands): it is then the whole run; otherwise it is a sample after a
reset, and its files would replace those of the run before it. A save writes, into the
run's folder (``runs.folders``), the CSV and the JSON first (``runs.run_folder``), whatever
signals come meanwhile, then completes the run's bag when the save ends the run, points
``latest`` at the folder, and then writes the figures and the video, which a signal may
abort (``AbortPoints``: the process's, ``ros.signal_latch``, given by the recorder). The
figures, the video and the bag are the recorder's (``write_figures``, ``write_video``,
``close_bag``): they import matplotlib or ROS, which this module does not.

Thread-safe: the samples come in the recorder's callbacks, snapshots are taken from
another thread (the live window). No rclpy, no matplotlib.
"""

import contextlib
from dataclasses import dataclass, field
import threading

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.runs.recording import RunRecording, sample_gap, STAMP_TOLERANCE_S
from p3dx_kinematics.runs.run_folder import write_run_data
from p3dx_kinematics.runs.scenario_words import ENDED, EventNumbering, file_word, NEXT, \
    WordRuns

# ideal_odom samples older than the run's last one, held for the run after a reset.
MAX_PENDING_EXACT = 10000
# The saves that end a run, and so complete its bag.
RUN_ENDING_SAVES = ('stopped', 'reset', 'shutdown')


@dataclass
class RunSave:
    """One save of a run: its index (0, 1, ... per reset), why, its folder, files, figures."""

    run_index: int
    reason: str
    folder: object = None
    paths: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)


@dataclass(frozen=True)
class EndedRun:
    """A run that a sim reset ended: its index, its recording, and its version then."""

    run_index: int
    recording: RunRecording
    version: int


@dataclass(frozen=True)
class OdomResult:
    """
    What one odom sample did to the runs.

    ``reset_from_s``: the last stamp [s] of the run it ended (a sim reset), or None;
    ``ended``: that run if it has unsaved data (an EndedRun); ``gap``: the gap before the
    sample (``sample_gap``), or None.
    """

    reset_from_s: float = None
    ended: EndedRun = None
    gap: dict = None


def _nothing():
    return None


@dataclass(frozen=True)
class AbortPoints:
    """
    Where a signal may end a save; by default nowhere (a recorder without a signal latch).

    ``deferred()``: a context in which signals wait (the data files); ``abortable()``: a
    context a signal may end at once (the figures); ``check()``: raises if a signal asked
    for the save to end (between the steps).
    """

    deferred: object = contextlib.nullcontext
    abortable: object = contextlib.nullcontext
    check: object = _nothing


class RunKeeper:
    """
    The current run, the run held after a reset, and the saves of one recorder.

    ``saved_runs`` (a list of RunSave) and ``failed_saves`` (error messages) grow with every
    save; ``final_infos`` counts the scenario's final words received. ``logger`` has
    ``info``, ``warning`` and ``error`` (a node's logger). ``write_figures(folder,
    recording)`` and ``write_video(folder)`` return the paths they wrote (a dict);
    ``close_bag(run_index)`` completes the run's bag and returns its folder (or None), or
    raises InputError.
    """

    def __init__(self, scenario, run_folders, logger, write_figures=None, write_video=None,
                 close_bag=None, abort=AbortPoints()):
        """Start an empty run 0 of ``scenario``, saved into ``run_folders`` (RunFolders)."""
        self.run_folders = run_folders
        self.saved_runs = []
        self.failed_saves = []
        self.final_infos = 0
        self._logger = logger
        self._write_figures = write_figures
        self._write_video = write_video
        self._close_bag = close_bag
        self._abort = abort
        self._lock = threading.Lock()
        self._recording = RunRecording(scenario)
        self._run_index = 0
        self._version = 0
        self._saved_version = 0
        self._snapshot_key = None
        # A run ended by a sim reset before its scenario's final word, and since when it is
        # held (the recorder's clock): saved when the word comes, or when the recorder says.
        self._held = None
        self._held_since = None
        self._pending_exact = []
        self.pending_info = []
        self._event_numbering = EventNumbering()
        self._word_runs = WordRuns()

    # ---- state --------------------------------------------------------------------------

    @property
    def run_index(self):
        """Return the index of the current run (0 for the first, +1 per reset)."""
        return self._run_index

    @property
    def has_unsaved_data(self):
        """Return whether the current run has samples or info not yet saved."""
        with self._lock:
            return self._dirty_locked()

    def run_size(self):
        """Return the index of the current run and its number of odom samples."""
        with self._lock:
            return self._run_index, len(self._recording.sim)

    @property
    def holding_run(self):
        """Return whether a run ended by a sim reset waits for its scenario's final word."""
        return self._held is not None

    def recording_snapshot(self):
        """Return a copy of the current run (a RunRecording) that the caller may keep."""
        with self._lock:
            return self._recording.copy()

    def snapshot_if_changed(self):
        """Return a copy of the current run if it changed since the last call, else None."""
        with self._lock:
            key = (self._run_index, self._version)
            if key == self._snapshot_key:
                return None
            self._snapshot_key = key
            return self._recording.copy()

    def _dirty_locked(self):
        return self._recording.has_data and self._version != self._saved_version

    def missing_for_save(self):
        """Return what the current run still waits for to be complete (empty: nothing)."""
        with self._lock:
            recording = self._recording
            missing = []
            # The exact stream goes with the simulated one, up to where the final word says
            # it ended (a scenario node that has gone while the simulation runs on).
            exact_until_s = recording.sim.last_time_s
            if recording.exact_end_s is not None:
                exact_until_s = min(exact_until_s, recording.exact_end_s)
            if recording.has_exact \
                    and recording.exact.last_time_s < exact_until_s - STAMP_TOLERANCE_S:
                missing.append(f'ideal_odom up to {exact_until_s:.3f} s (has '
                               f'{recording.exact.last_time_s:.3f} s)')
            # teleop gives no final word when the speed window stops the run; the other
            # scenarios always do, and it may come after the simulator's 'stopped'.
            if recording.final is False or (recording.final is None
                                            and recording.scenario != 'teleop'):
                missing.append('final scenario_info')
            if recording.scenario == 'go_to_pose' and recording.goal is None:
                # Latched on a topic of its own, it may come after a run of one sample.
                missing.append('goal_pose')
            return missing

    def over_before_its_samples(self):
        """
        Return whether the current run, never saved, has its final word and unsaved data.

        Asked when the simulation had stopped already: the run then ended before its
        samples came to this recorder (a goal reached at the first sample, while the
        recorder did not know the simulator yet), and is over all the same.
        """
        with self._lock:
            return (self._recording.final is True and self._saved_version == 0
                    and self._dirty_locked())

    # ---- samples and words --------------------------------------------------------------

    def record_odom(self, time_s, pose, v_m_s, omega_rad_s):
        """
        Record the simulated pose ``[x, y, theta]`` (I) and twist at sim time ``time_s``.

        A stamp older than the run's last one starts the next run first. Returns an
        OdomResult.
        """
        reset_from_s = ended = gap = None
        with self._lock:
            last = self._recording.sim.last_time_s
            period_s = self._odom_period_s()
            if last is not None and time_s < last:
                reset_from_s = last
                ended = self._start_next_run_locked()
            elif last is not None and period_s is not None:
                gap = sample_gap(last, time_s, period_s)
            if self._recording.add_sim_pose(time_s, pose):
                self._recording.sim_twists.add(time_s, v_m_s, omega_rad_s)
                self._version += 1
        return OdomResult(reset_from_s, ended, gap)

    def _odom_period_s(self):
        """Return the simulator's odom period [s] (its p3dx_sim/config), or None."""
        rate = (self._recording.simulator or {}).get('publish_rate_hz')
        return 1.0 / rate if isinstance(rate, (int, float)) and rate > 0 else None

    def _start_next_run_locked(self):
        """Begin the run after a sim reset; return the run that ended, if it has unsaved data."""
        ended = EndedRun(self._run_index, self._recording, self._version) \
            if self._dirty_locked() else None
        self._recording = self._recording.new_run()
        self._run_index += 1
        self._version = self._saved_version = 0
        for pending_time_s, pending_pose in self._pending_exact:
            self._recording.add_exact_pose(pending_time_s, pending_pose)
        self._pending_exact = []
        for word in self.pending_info:
            file_word(self._recording, *word)
            self._version += 1
        self.pending_info = []
        return ended

    def end_run(self, ended, since):
        """
        Return the runs to save now of ``ended`` (an EndedRun), which a sim reset ended.

        A scenario node that gives a final word (``final`` false until then) sees the reset
        too and says how its run ended; that word may come just after the reset: the run is
        then held (since ``since``, the recorder's time), and the run held before it, if
        any, is to be saved now. Any other run is to be saved now.
        """
        if ended.recording.final is not False:
            return [ended]
        with self._lock:
            older, self._held = self._held, ended
            self._held_since = since
        return [] if older is None else [older]

    def take_held(self, expired=None):
        """
        Return the held run (an EndedRun) and stop holding it, or None.

        With ``expired``, only if ``expired(since)`` says its wait is over (``since`` as
        given to ``end_run``).
        """
        with self._lock:
            if self._held is None or (expired is not None and not expired(self._held_since)):
                return None
            held, self._held = self._held, None
            return held

    def record_exact(self, time_s, pose):
        """
        Record the exact pose ``[x, y, theta]`` (I) at sim time ``time_s``.

        A stamp older than the run's last one came before the first odom of the next run
        (a sim reset): it is kept for that run.
        """
        with self._lock:
            last = self._recording.exact.last_time_s
            if last is not None and time_s < last:
                if len(self._pending_exact) < MAX_PENDING_EXACT:
                    self._pending_exact.append((time_s, pose))
                return
            if self._recording.add_exact_pose(time_s, pose):
                self._version += 1

    def record_wheel_speeds(self, time_s, left_rad_s, right_rad_s):
        """Record the measured wheel speeds [rad/s] at sim time ``time_s``."""
        with self._lock:
            self._recording.wheel_speeds.add(time_s, left_rad_s, right_rad_s)

    def record_wheel_command(self, time_s, left_rad_s, right_rad_s):
        """Record the scenario node's wheel command [rad/s] for the sample at ``time_s``."""
        with self._lock:
            self._recording.wheel_commands.add(time_s, left_rad_s, right_rad_s)

    def file_info(self, info):
        """
        File a scenario_info word (a ScenarioInfo) with the run it speaks of (WordRuns).

        Only the events since the word before are added. Returns ``(completed, missing)``:
        the held run its final word completed (an EndedRun, to save now) or None, and the
        number of the scenario's events lost before this word.
        """
        completed = None
        with self._lock:
            events, missing = self._event_numbering.fresh(info)
            held = self._held
            run = self._word_runs.spoken_of(
                info, self._run_index, self._recording.sim.last_time_s,
                None if held is None else held.run_index,
                None if held is None else held.recording.sim.last_time_s)
            if run == NEXT:
                self.pending_info.append((info, events, missing))
            elif run == ENDED:
                file_word(self._held.recording, info, events, missing)
                if self._held.recording.final:
                    completed, self._held = self._held, None
            else:
                file_word(self._recording, info, events, missing)
                self._version += 1
            if info.final:
                self.final_infos += 1
        return completed, missing

    def set_simulator(self, config):
        """Record what the simulator said of itself (a dict); return whether it changed."""
        with self._lock:
            if config == self._recording.simulator:
                return False
            self._recording.set_simulator(config)
            self._version += 1
            return True

    def set_goal(self, goal):
        """Record the goal pose ``(x, y, theta)`` in I."""
        with self._lock:
            if self._recording.goal != list(goal):
                self._recording.set_goal(goal)
                self._version += 1

    def mark_interrupted(self, signal_name):
        """
        Mark the current run, if unsaved, as ended by a signal: metrics ``interrupted``.

        Not a run whose scenario node has sent its final record: that run ended before the
        signal came (under launch, the scenario node's exit brings the signal).
        """
        with self._lock:
            if self._dirty_locked() and not self._recording.final \
                    and 'interrupted' not in self._recording.scenario_metrics:
                self._recording.set_info(metrics={**self._recording.scenario_metrics,
                                                  'interrupted': signal_name})
                self._version += 1

    # ---- saving -------------------------------------------------------------------------

    def save_current(self, reason='request'):
        """Save the current run if it has unsaved data; return the RunSave or None."""
        with self._lock:
            if not self._dirty_locked():
                return None
            if reason == 'stopped':
                self._recording.note_simulation_stopped()
            run = EndedRun(self._run_index, self._recording.copy(), self._version)
        return self.save_if_worth(run, reason)

    def save_if_worth(self, run, reason):
        """Save ``run`` (an EndedRun) unless it is a lone sample without a final word."""
        if len(run.recording.sim) < 2 and not run.recording.final:
            kept = f' (the files keep run {run.run_index - 1})' if run.run_index else ''
            self._logger.info(
                f'run {run.run_index} has a single sample and no final word of its scenario: '
                f'not saved{kept}')
            return None
        return self._save(run, reason)

    def _save(self, run, reason):
        run_index, recording = run.run_index, run.recording
        try:
            # The data first, whatever signals come meanwhile; the figures may be aborted.
            with self._abort.deferred():
                metrics = recording.metrics()
                folder = self.run_folders.folder(run_index)
                paths = write_run_data(folder, recording, metrics)
                paths.update(self._complete_bag(run_index, reason))
                self.run_folders.point_latest(folder)
                # The data are on disk: a shutdown after a third signal, which ends the
                # figures or the video below, must not save the run all over again.
                with self._lock:
                    if run_index == self._run_index:
                        self._saved_version = max(self._saved_version, run.version)
            self._abort.check()
            if self._write_figures is not None:
                with self._abort.abortable():  # matplotlib only: a third signal may end it
                    paths.update(self._write_figures(folder, recording))
            if self._write_video is not None:
                self._abort.check()
                paths.update(self._write_video(folder))
        except Exception as error:  # noqa: B902 - a failed save must not end the recording
            detail = str(error) if isinstance(error, InputError) else repr(error)
            message = f'results of run {run_index} not (all) saved: {detail}'
            self._logger.error(message)
            self.failed_saves.append(message)
            return None
        saved = RunSave(run_index=run_index, reason=reason, folder=folder, paths=paths,
                        metrics=metrics)
        self.saved_runs.append(saved)
        error_m = metrics.get('final_position_error_m')
        self._logger.info(
            f'run {run_index} saved ({reason}): {metrics["samples"]} samples, '
            f'{metrics["sim_duration_s"]:.2f} s'
            + ('' if error_m is None else f', final position error {error_m:.4f} m')
            + f', into {folder}')
        if metrics['gaps']:
            self._logger.warning(
                f'run {run_index} has {len(metrics["gaps"])} gap(s) in its record: '
                f'{metrics["missing_samples"]} odom sample(s) missing (metrics "gaps")')
        return saved

    def _complete_bag(self, run_index, reason):
        """
        Complete the bag of run ``run_index`` when a save ends the run; return ``{'bag': path}``.

        A failed bag is a failed save (``failed_saves``), but the other files are written.
        """
        if reason not in RUN_ENDING_SAVES or self._close_bag is None:
            return {}
        try:
            folder = self._close_bag(run_index)
        except InputError as error:
            message = f'results of run {run_index} not (all) saved: {error}'
            self.failed_saves.append(message)
            return {}
        return {} if folder is None else {'bag': folder}
