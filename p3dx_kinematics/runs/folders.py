"""
One folder per run: ``<results_dir>/<scenario>/<YYYYmmdd-HHMMSS>[_<run_name>]/``.

No run ever overwrites another: every run gets a folder of its own, named by the local
wall-clock time at which it is first asked for (path_plotter: when the run's bag opens, or
at its first save without a bag; with ``-2``, ``-3`` ... when two runs start in the same
second) and the optional ``run_name``. ``<results_dir>/<scenario>/latest`` is a
symbolic link to the newest run folder of the scenario, replaced atomically. The files
inside keep their names (``<scenario>_trajectory.png`` ...), so a folder copied elsewhere
still says what it holds. No rclpy.
"""

import os
from pathlib import Path
import re
import time

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.runs.run_folder import METRICS_SUFFIX

LATEST = 'latest'
TIME_FORMAT = '%Y%m%d-%H%M%S'
RUN_NAME_PATTERN = re.compile(r'[A-Za-z0-9][A-Za-z0-9._-]{0,63}')
RUN_FOLDER_PATTERN = re.compile(r'(\d{8}-\d{6})(?:-(\d+))?(?:_.+)?$')


def check_run_name(run_name):
    """Return ``run_name`` if it is empty or a safe folder suffix, else raise InputError."""
    run_name = str(run_name)
    if run_name and not RUN_NAME_PATTERN.fullmatch(run_name):
        raise InputError(
            f'run_name {run_name[:80]!r}: expected up to 64 letters, digits, ".", "_" or "-", '
            'starting with a letter or digit (it becomes part of a folder name)')
    return run_name


class RunFolders:
    """The run folders of one scenario under ``results_dir``; ``folder(run)`` per run."""

    def __init__(self, results_dir, scenario, run_name='', clock=time.localtime):
        """Name folders with ``run_name`` (checked) and the local time from ``clock``."""
        self.scenario_dir = Path(results_dir).expanduser() / str(scenario)
        self.run_name = check_run_name(run_name)
        self._clock = clock
        self._folders = {}

    def folder(self, run_key):
        """
        Return the folder of run ``run_key`` (any hashable), creating it on the first call.

        Raises InputError naming the path if it cannot be created.
        """
        if run_key not in self._folders:
            self._folders[run_key] = self._create()
        return self._folders[run_key]

    def _create(self):
        stem = time.strftime(TIME_FORMAT, self._clock())
        if self.run_name:
            stem += f'_{self.run_name}'
        try:
            self.scenario_dir.mkdir(parents=True, exist_ok=True)
            for attempt in range(1, 1000):
                path = self.scenario_dir / (stem if attempt == 1 else f'{stem}-{attempt}')
                try:
                    path.mkdir()
                    return path
                except FileExistsError:
                    continue
        except OSError as error:
            raise InputError(f'cannot create a run folder in {str(self.scenario_dir)!r} '
                             f'({error.strerror or error}); expected a writable '
                             'results_dir') from error
        raise InputError(f'{str(self.scenario_dir)!r}: no free run folder name for {stem!r}')

    def point_latest(self, folder):
        """Make ``<scenario>/latest`` point at ``folder`` (atomically; relative link)."""
        link = self.scenario_dir / LATEST
        temporary = self.scenario_dir / f'.{LATEST}.{os.getpid()}.tmp'
        try:
            if temporary.is_symlink() or temporary.exists():
                temporary.unlink()
            temporary.symlink_to(Path(folder).name, target_is_directory=True)
            os.replace(temporary, link)
        except OSError as error:
            raise InputError(f'cannot point {str(link)!r} at {str(folder)!r} '
                             f'({error.strerror or error})') from error


def latest_run_folder(results_dir, scenario):
    """Return the newest run folder of ``scenario`` under ``results_dir``, or None."""
    link = Path(results_dir).expanduser() / str(scenario) / LATEST
    return link.resolve() if link.is_dir() else None


def run_folders(results_dir, scenario):
    """
    Return the saved run folders of ``scenario`` under ``results_dir``, oldest first.

    A saved run is a folder with a metrics JSON; folders named ``<time>[-N][_name]`` are
    ordered by that time and N, any other saved run (renamed by hand) by its modification
    time, after them when newer. ``latest`` and hidden folders are not runs of their own.
    """
    scenario_dir = Path(results_dir).expanduser() / str(scenario)
    if not scenario_dir.is_dir():
        return []
    found = []
    for path in scenario_dir.iterdir():
        if path.name == LATEST or path.name.startswith('.') or path.is_symlink() \
                or not path.is_dir() or not any(path.glob('*' + METRICS_SUFFIX)):
            continue
        match = RUN_FOLDER_PATTERN.match(path.name)
        if match:
            stamp = time.mktime(time.strptime(match.group(1), TIME_FORMAT))
            found.append((stamp, int(match.group(2) or 1), path))
        else:
            found.append((path.stat().st_mtime, 0, path))
    return [path for _stamp, _counter, path in sorted(found)]


def newest_run_folder(results_dir, scenario):
    """Return the newest saved run folder of ``scenario`` under ``results_dir``, or None."""
    folders = run_folders(results_dir, scenario)
    return folders[-1] if folders else None
