"""
What the hand-in commands share: one-line errors, signals, reading run folders.

A user mistake (a folder that is not a run, an unwritable --out) prints
``<prog>: error: <what>`` on stderr and exits with 2, without a traceback. Ctrl-C, SIGTERM
and SIGHUP end a command with one line and exit code 128 + the signal's number (130, 143,
129), as the nodes do; every file is written to a temporary file and renamed, so none is
left half-written.
"""

import argparse
import signal
import sys

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.runs.run_folder import load_run

EXIT_USAGE = 2
_signals_received = []


class OneLineArgumentParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message):
        """Print ``<prog>: error: message`` and exit with code 2."""
        self.exit(EXIT_USAGE, f'{self.prog}: error: {message} (see --help)\n')


def end_on_signals():
    """Make SIGTERM and SIGHUP end the command as Ctrl-C does (a KeyboardInterrupt)."""
    for number in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(number, _interrupt)


def _interrupt(signal_number, _frame):
    _signals_received.append(signal_number)
    raise KeyboardInterrupt


def interrupted_exit_code():
    """Return 128 + the number of the signal that ended the command (Ctrl-C: 130)."""
    return 128 + (_signals_received[0] if _signals_received else signal.SIGINT)


def run_on_runs(prog, paths, work):
    """
    Return ``(exit code, work(runs))``: the runs of ``paths`` loaded, ``work`` done on them.

    A user mistake (InputError) prints one line ``<prog>: error: ...`` and gives code 2, an
    interruption one line and 128 + the signal; the result is then None.
    """
    end_on_signals()
    try:
        runs = load_runs(paths)
        return 0, (runs, work(runs))
    except InputError as error:
        print(f'{prog}: error: {error}', file=sys.stderr)
        return EXIT_USAGE, None
    except KeyboardInterrupt:
        print(f'{prog}: interrupted; no file is left half-written', file=sys.stderr)
        return interrupted_exit_code(), None


def load_runs(paths):
    """
    Return the SavedRun of every path, in order; the first bad one raises InputError.

    A folder given twice (say ``latest`` and the folder it points to) is refused too.
    """
    runs = []
    for path in paths:
        run = load_run(path)
        for earlier in runs:
            if earlier.folder == run.folder:
                raise InputError(f'{path}: the run folder {run.folder} is given twice')
        runs.append(run)
    return runs
