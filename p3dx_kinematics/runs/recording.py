"""
The time series of one simulation run and its summary figures (no rclpy, no matplotlib).

A run holds two pose streams in the global frame I, each stamped with simulation time [s]:
the simulated robot (``odom``) and, when the scenario publishes it, the exact kinematic
model (``ideal_odom``). The two streams come at their own rates and offsets, so the error of
the simulated robot at an odom stamp t is taken against the exact pose interpolated to t
(linear in x and y; the heading by wrapping the difference between the two neighbouring
exact samples), never against whichever message happened to arrive last. Odom samples
outside the time span of the exact stream have no error value (NaN): they are left out of
the error figures.

Sign conventions: ``heading_error = wrap(theta_sim - theta_exact)`` and
``heading_error_to_goal = wrap(theta_sim - theta_goal)``, both in (-pi, pi].

The simulator publishes odom at a fixed period of sim time (its ``publish_rate``), so two
neighbouring stamps further apart than ``GAP_FACTOR`` periods mean that samples were lost on
the way (a recorder that was stopped, a transport that dropped them): a gap of the record,
which the metrics list (``gaps``).
"""

import bisect
import math

import numpy as np
from p3dx_kinematics.kinematics.angles import wrap_angle
from p3dx_kinematics.kinematics.robot_geometry import P3DX_WHEEL_RADIUS_M, P3DX_WHEEL_SEPARATION_M
from p3dx_kinematics.runs.run_folder import event_entry

# Why a run ended by the user's hand ended (metric ``ended_by_user``): the simulation was
# stopped (the speed window's Stop, p3dx_ctl stop) or the driver quit the keyboard.
SIMULATION_STOPPED = 'the simulation was stopped'
DRIVER_QUIT = 'the driver quit teleop_keyboard'
ENDED_BY_USER_REASONS = (SIMULATION_STOPPED, DRIVER_QUIT)
# What the exact pose stream is when the scenario node does not say.
DEFAULT_EXACT_LABEL = 'exact model (ideal_odom)'
GAP_FACTOR = 1.5
"""Two odom stamps more than this many sample periods apart have samples missing between."""
STAMP_TOLERANCE_S = 1e-9
"""Stamps are whole nanoseconds: a sample within this of a stamp [s] is the one at it."""


class PoseSeries:
    """
    A growable, time-ordered series of planar poses ``(t [s], x [m], y [m], theta [rad])``.

    Storage doubles when full, so appending tens of thousands of samples stays cheap and
    the arrays handed out are views, not copies.
    """

    def __init__(self, capacity=1024):
        """Start empty with room for ``capacity`` samples."""
        self._data = np.empty((max(int(capacity), 1), 4))
        self._count = 0

    def __len__(self):
        """Return the number of samples."""
        return self._count

    @property
    def last_time_s(self):
        """Return the stamp [s] of the newest sample, or None when empty."""
        return float(self._data[self._count - 1, 0]) if self._count else None

    def append(self, time_s, x_m, y_m, theta_rad):
        """
        Append a sample; return False (and drop it) unless its stamp is newer than the last.

        A repeated stamp (a paused simulation republishing) or an older one (a message of an
        earlier run) is not part of this run's time series.
        """
        if self._count and not time_s > self._data[self._count - 1, 0]:
            return False
        if self._count == len(self._data):
            grown = np.empty((2 * len(self._data), 4))
            grown[:self._count] = self._data[:self._count]
            self._data = grown
        self._data[self._count] = (time_s, x_m, y_m, wrap_angle(theta_rad))
        self._count += 1
        return True

    @property
    def times_s(self):
        """Return the stamps [s] (a read-only view)."""
        return self._view(0)

    @property
    def poses(self):
        """Return the poses as an (N, 3) array of ``[x, y, theta]`` (a read-only view)."""
        view = self._data[:self._count, 1:4]
        view.flags.writeable = False
        return view

    def copy(self):
        """Return an independent duplicate, for handing a snapshot to another thread."""
        duplicate = PoseSeries(capacity=max(self._count, 1))
        duplicate._data[:self._count] = self._data[:self._count]
        duplicate._count = self._count
        return duplicate

    def _view(self, column):
        view = self._data[:self._count, column]
        view.flags.writeable = False
        return view


class StampedPairs:
    """
    Pairs of numbers keyed by sim-time stamp, read back at the odom stamps.

    For the streams that come with each odom sample on other topics: the measured twist
    ``(v [m/s], omega [rad/s])``, the measured wheel speeds and the commanded ones
    ``(left, right)`` [rad/s]. Stamps are matched to the nanosecond.
    """

    def __init__(self, values=None):
        """Start empty (or with a copy of ``values``, a dict of stamp [ns] -> pair)."""
        self._values = dict(values or {})

    def __len__(self):
        """Return the number of stamps held."""
        return len(self._values)

    def add(self, time_s, first, second):
        """Hold the pair for ``time_s`` (a later pair for the same stamp replaces it)."""
        self._values[round(float(time_s) * 1e9)] = (float(first), float(second))

    def at(self, times_s):
        """Return an (N, 2) array of the pairs at ``times_s``; NaN where there is none."""
        missing = (math.nan, math.nan)
        return np.array([self._values.get(round(t * 1e9), missing) for t in times_s],
                        dtype=float).reshape(-1, 2)

    def copy(self):
        """Return an independent duplicate."""
        return StampedPairs(self._values)


def interpolate_poses(times_s, poses, query_times_s):
    """
    Return the poses of a time-ordered series interpolated to ``query_times_s``.

    x and y are linear in time; the heading moves from one sample to the next by the wrapped
    difference of the two (the shorter way round), which assumes the heading turns less than
    pi between two samples. Query times outside ``[times_s[0], times_s[-1]]`` give NaN rows.
    Returns an (M, 3) array ``[x, y, theta]`` with theta in (-pi, pi].
    """
    times_s = np.asarray(times_s, dtype=float)
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    query = np.asarray(query_times_s, dtype=float)
    result = np.full((len(query), 3), np.nan)
    if len(times_s) == 0 or len(query) == 0:
        return result
    inside = (query >= times_s[0]) & (query <= times_s[-1])
    if not inside.any():
        return result
    # Summing the wrapped steps makes the heading continuous, so a linear interpolation
    # of it is the interpolation of the wrapped difference between neighbours.
    steps = wrap_angle(np.diff(poses[:, 2]))
    continuous_heading = poses[0, 2] + np.concatenate(([0.0], np.cumsum(steps)))
    q = query[inside]
    result[inside, 0] = np.interp(q, times_s, poses[:, 0])
    result[inside, 1] = np.interp(q, times_s, poses[:, 1])
    result[inside, 2] = wrap_angle(np.interp(q, times_s, continuous_heading))
    return result


def path_length_m(poses):
    """Return the length [m] of the polyline through the (x, y) of ``poses``."""
    xy = np.asarray(poses, dtype=float).reshape(-1, 3)[:, :2]
    if len(xy) < 2:
        return 0.0
    return float(np.hypot(*np.diff(xy, axis=0).T).sum())


def sample_gap(previous_s, time_s, period_s):
    """
    Return the gap between two neighbouring odom stamps [s], or None when there is none.

    A gap is ``{'from_s', 'to_s', 'missing_samples'}``: the last stamp before it, the first
    after it, and how many samples of period ``period_s`` [s] should have come between.
    """
    step_s = time_s - previous_s
    if not step_s > GAP_FACTOR * period_s:
        return None
    return {'from_s': float(previous_s), 'to_s': float(time_s),
            'missing_samples': int(round(step_s / period_s)) - 1}


class RunRecording:
    """
    The simulated and exact pose streams of one run, the goal, and the scenario's info.

    ``scenario`` is the file-name prefix (``teleop``, ``profile``, ``go_to_pose``); ``title``
    and ``scenario_metrics`` come from the scenario node (``scenario_info``), and so does
    ``final`` (True once the node has published its last info, False before, None when the
    node does not say); ``goal`` is ``[x, y, theta]`` in frame I (``goal_pose``) or None;
    ``simulator`` is what the simulator said of itself (``p3dx_sim/config``: motor model,
    step, physical parameters), a dict, or None; ``exact_label`` says what the exact pose
    stream is (the scenario node's ``exact_label``: an ideal twin, an open-loop replay);
    ``events`` are the scenario's moments worth marking, ``(sim time [s], label)`` in time
    order (a profile segment starts, the controller turns in place); ``missing_events``
    counts the scenario's events that never reached the recorder; ``exact_end_s`` is the
    stamp [s, sim time] of the scenario's last exact pose, from its final word
    (``end_s``), or None while the exact stream may go on with the simulated one.
    """

    def __init__(self, scenario, title='', goal=None, simulator=None,
                 exact_label=DEFAULT_EXACT_LABEL):
        """Start an empty run of ``scenario``."""
        self.scenario = str(scenario)
        self.title = str(title)
        self.exact_label = str(exact_label)
        self.goal = None if goal is None else _pose3(goal)
        self.simulator = None if simulator is None else dict(simulator)
        self.scenario_metrics = {}
        self.final = None
        self.events = []
        self.missing_events = 0
        self.exact_end_s = None
        self.sim = PoseSeries()
        self.exact = PoseSeries()
        self.sim_twists = StampedPairs()
        self.wheel_speeds = StampedPairs()
        self.wheel_commands = StampedPairs()

    @property
    def has_data(self):
        """Return whether the run holds any simulated pose."""
        return len(self.sim) > 0

    @property
    def has_exact(self):
        """Return whether the run holds any exact pose."""
        return len(self.exact) > 0

    def add_sim_pose(self, time_s, pose):
        """Record the simulated pose ``[x, y, theta]`` at sim time ``time_s``; see PoseSeries."""
        return self.sim.append(float(time_s), *_pose3(pose))

    def add_exact_pose(self, time_s, pose):
        """Record the exact pose ``[x, y, theta]`` at sim time ``time_s``; see PoseSeries."""
        return self.exact.append(float(time_s), *_pose3(pose))

    def set_goal(self, goal):
        """Set the goal pose ``[x, y, theta]`` (frame I), or None for no goal."""
        self.goal = None if goal is None else _pose3(goal)

    def set_info(self, title=None, metrics=None, final=None, exact_label=None, events=None):
        """Update the title, the metrics and the events (replacing them), final, the label."""
        if title is not None:
            self.title = str(title)
        if exact_label is not None:
            self.exact_label = str(exact_label)
        if events is not None:
            self.events = sorted((float(time_s), str(label)) for time_s, label in events)
        if metrics is not None:
            self.scenario_metrics = dict(metrics)
        if final is not None:
            self.final = bool(final)

    def add_events(self, events):
        """
        Add ``events`` ((sim time [s], label) pairs) to the run's, kept in time order.

        They come in time order, so each is appended at the end (a constant cost per event);
        one that is earlier than the last is put in its place.
        """
        for time_s, label in events:
            event = (float(time_s), str(label))
            if self.events and event < self.events[-1]:
                bisect.insort(self.events, event)
            else:
                self.events.append(event)

    def set_simulator(self, config):
        """Set what the simulator said of itself (a dict), or None."""
        self.simulator = None if config is None else dict(config)

    @property
    def motor_model(self):
        """Return the simulator's motor model (``vrep``, ``p3dx``, ...), or None if unknown."""
        return None if self.simulator is None else self.simulator.get('motor_model')

    def copy(self):
        """Return an independent duplicate: a snapshot another thread may read or plot."""
        duplicate = RunRecording(self.scenario, self.title, self.goal, self.simulator,
                                 self.exact_label)
        duplicate.scenario_metrics = dict(self.scenario_metrics)
        duplicate.final = self.final
        duplicate.events = list(self.events)
        duplicate.missing_events = self.missing_events
        duplicate.exact_end_s = self.exact_end_s
        duplicate.sim = self.sim.copy()
        duplicate.exact = self.exact.copy()
        duplicate.sim_twists = self.sim_twists.copy()
        duplicate.wheel_speeds = self.wheel_speeds.copy()
        duplicate.wheel_commands = self.wheel_commands.copy()
        return duplicate

    def new_run(self):
        """
        Return an empty run of the same scenario that keeps the title, goal and simulator.

        The scenario's metrics describe the finished run, so they are not carried over.
        """
        return RunRecording(self.scenario, self.title, self.goal, self.simulator,
                            self.exact_label)

    def sample_period_s(self):
        """
        Return the odom period [s]: the simulator's ``1 / publish_rate_hz`` when it said it.

        Else the median of the stamps' steps (None with fewer than two samples).
        """
        rate = (self.simulator or {}).get('publish_rate_hz')
        if isinstance(rate, (int, float)) and not isinstance(rate, bool) and rate > 0:
            return 1.0 / rate
        steps = np.diff(self.sim.times_s)
        return float(np.median(steps)) if len(steps) else None

    def gaps(self):
        """Return the gaps of the odom stamps (see ``sample_gap``), in time order."""
        period_s = self.sample_period_s()
        times = self.sim.times_s
        if period_s is None or len(times) < 2:
            return []
        steps = np.diff(times)
        return [sample_gap(times[i], times[i + 1], period_s)
                for i in np.flatnonzero(steps > GAP_FACTOR * period_s)]

    def exact_at_sim_times(self):
        """Return the exact pose interpolated to every odom stamp, (N, 3), NaN outside."""
        return interpolate_poses(self.exact.times_s, self.exact.poses, self.sim.times_s)

    def errors(self):
        """Return ``(position_error_m, heading_error_rad)`` per odom sample (NaN: no value)."""
        exact = self.exact_at_sim_times()
        sim = self.sim.poses
        position = np.hypot(sim[:, 0] - exact[:, 0], sim[:, 1] - exact[:, 1])
        heading = np.full(len(sim), np.nan)
        valid = ~np.isnan(exact[:, 2])
        heading[valid] = wrap_angle(sim[valid, 2] - exact[valid, 2])
        return position, heading

    def distance_to_goal_m(self):
        """Return the distance [m] from each simulated pose to the goal (NaN without a goal)."""
        sim = self.sim.poses
        if self.goal is None:
            return np.full(len(sim), np.nan)
        return np.hypot(sim[:, 0] - self.goal[0], sim[:, 1] - self.goal[1])

    def note_simulation_stopped(self):
        """
        Record that the simulation was stopped while this run was recorded.

        A scenario that gives no final word of its own (teleop) ends when the user stops
        the simulation: its run is then ``ended_by_user`` (SIMULATION_STOPPED), unless the
        scenario already said why. A scenario with a final word decides its outcome itself.
        """
        if self.final is None and not self.scenario_metrics.get('ended_by_user'):
            self.scenario_metrics = {**self.scenario_metrics,
                                     'ended_by_user': SIMULATION_STOPPED}

    def outcome(self):
        """
        Return how the run ended, from the scenario's own word.

        ``ended_by_user`` (a run without a final word of its own, teleop, ended by its
        user: its ``ended_by_user`` reason, one of ENDED_BY_USER_REASONS; it stays so when
        a signal ends the processes afterwards), ``interrupted`` (a signal: its
        ``interrupted`` metric), ``aborted`` (the scenario gave up: its ``aborted`` reason),
        ``completed`` (its final info came), else ``unfinished`` (no final word: a scenario
        node that vanished, or a recording of a robot driven by something else).
        """
        if self.scenario_metrics.get('ended_by_user'):
            return 'ended_by_user'
        if self.scenario_metrics.get('interrupted'):
            return 'interrupted'
        if self.scenario_metrics.get('aborted'):
            return 'aborted'
        return 'completed' if self.final else 'unfinished'

    def commanded_twists(self):
        """
        Return the commanded ``(v [m/s], omega [rad/s])`` per odom sample, (N, 2), NaN: none.

        From the commanded wheel speeds with the simulator's r and 2l (its
        ``p3dx_sim/config``; the P3-DX figures when it did not say).
        """
        geometry = self.simulator or {}
        radius = geometry.get('wheel_radius_m', P3DX_WHEEL_RADIUS_M)
        separation = geometry.get('wheel_separation_m', P3DX_WHEEL_SEPARATION_M)
        wheels = self.wheel_commands.at(self.sim.times_s)
        left, right = wheels[:, 0], wheels[:, 1]
        return np.column_stack((radius * (right + left) / 2.0,
                                radius * (right - left) / separation))

    def phases(self):
        """Return the number of the latest event at each odom sample (0 before the first)."""
        event_times = [time_s for time_s, _ in self.events]
        return np.searchsorted(event_times, self.sim.times_s + 1e-9, side='right')

    def csv_rows(self):
        """
        Return the rows of the trajectory CSV (``run_folder.CSV_COLUMNS``), one per odom sample.

        Missing values (no exact pose at that stamp, no goal, no wheel command) are NaN.
        """
        times = self.sim.times_s
        exact = self.exact_at_sim_times()
        position, heading = self.errors()
        table = np.column_stack((times, self.sim.poses, exact, position, heading,
                                 self.distance_to_goal_m(), self.sim_twists.at(times),
                                 self.wheel_speeds.at(times), self.wheel_commands.at(times),
                                 self.commanded_twists(), self.phases()))
        return table.tolist()

    def metrics(self):
        """
        Return the summary figures of the run as a JSON-ready dict (None: no value).

        The scenario's own metrics are merged in; a computed figure of the same name wins.
        (In lockstep the run ends on the sample the scenario node decided on, so its figures
        and these agree.)
        """
        times = self.sim.times_s
        sim = self.sim.poses
        position, heading = self.errors()
        valid = ~np.isnan(position)
        gaps = self.gaps()
        figures = dict(self.scenario_metrics)
        figures.update({
            'scenario': self.scenario,
            'title': self.title,
            'samples': len(self.sim),
            'exact_samples': len(self.exact),
            'error_samples': int(valid.sum()),
            'sim_start_time_s': _number(times[0]) if len(times) else None,
            'sim_end_time_s': _number(times[-1]) if len(times) else None,
            'sim_duration_s': _number(times[-1] - times[0]) if len(times) else 0.0,
            'path_length_sim_m': path_length_m(sim),
            'path_length_exact_m': path_length_m(self.exact.poses) if self.has_exact else None,
            'final_pose_sim': _pose_list(sim[-1]) if len(sim) else None,
            'final_pose_exact': (_pose_list(self.exact.poses[-1]) if self.has_exact
                                 else None),
            'final_position_error_m': None,
            'max_position_error_m': None,
            'rms_position_error_m': None,
            'final_heading_error_rad': None,
            'final_heading_error_deg': None,
            'max_abs_heading_error_deg': None,
            'outcome': self.outcome(),
            'exact_model': self.exact_label,
            'events': [event_entry(time_s, label) for time_s, label in self.events],
            'missing_events': self.missing_events,
            'gaps': gaps,
            'missing_samples': sum(gap['missing_samples'] for gap in gaps),
            'simulator': self.simulator,
        })
        if valid.any():
            last = np.flatnonzero(valid)[-1]
            figures.update({
                'final_position_error_m': _number(position[last]),
                'max_position_error_m': _number(position[valid].max()),
                'rms_position_error_m': _number(np.sqrt(np.mean(position[valid] ** 2))),
                'final_heading_error_rad': _number(heading[last]),
                'final_heading_error_deg': _number(math.degrees(heading[last])),
                'max_abs_heading_error_deg': _number(
                    math.degrees(np.abs(heading[valid]).max())),
            })
        if self.goal is not None:
            figures['goal'] = _pose_list(self.goal)
            figures['final_distance_to_goal_m'] = None
            figures['final_heading_error_to_goal_rad'] = None
            figures['final_heading_error_to_goal_deg'] = None
            if len(sim):
                to_goal = wrap_angle(sim[-1, 2] - self.goal[2])
                figures['final_distance_to_goal_m'] = _number(
                    math.hypot(sim[-1, 0] - self.goal[0], sim[-1, 1] - self.goal[1]))
                figures['final_heading_error_to_goal_rad'] = _number(to_goal)
                figures['final_heading_error_to_goal_deg'] = _number(math.degrees(to_goal))
        return figures


def _pose3(pose):
    values = [float(v) for v in pose]
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ValueError(f'expected a finite pose [x, y, theta], got {pose!r}')
    return values


def _number(value):
    value = float(value)
    return value if math.isfinite(value) else None


def _pose_list(pose):
    return [float(pose[0]), float(pose[1]), float(pose[2])]
