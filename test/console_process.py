"""
A console script of the venv run as a process of its own, for the end-to-end tests.

Its stderr goes to a file the test reads while it runs (``wait_for`` a line); every wait
has a safety net of ``LIMIT_S`` [s, wall clock] against a hang, never a measured time.
"""

from pathlib import Path
import subprocess
import sys
import time

BIN = Path(sys.executable).parent
LIMIT_S = 90.0
"""Safety net [s, wall clock] of every wait: a loaded machine is slow, a hang is longer."""


class ConsoleProcess:
    """A console script of the venv in a process of its own; its stderr goes to a file."""

    def __init__(self, tmp_path, name, *arguments):
        self.log = tmp_path / f'{name}_{time.monotonic_ns()}.err'
        self._stream = open(self.log, 'w')
        self.popen = subprocess.Popen([str(BIN / name), *arguments], stdin=subprocess.DEVNULL,
                                      stdout=subprocess.DEVNULL, stderr=self._stream)

    @property
    def stderr(self):
        return self.log.read_text(errors='replace')

    def wait_for(self, text, limit_s=LIMIT_S):
        """Wait until ``text`` is in stderr; fail if the process ends first."""
        deadline = time.monotonic() + limit_s
        while text not in self.stderr:
            assert self.popen.poll() is None, f'ended with {self.popen.returncode}:\n{self.stderr}'
            assert time.monotonic() < deadline, f'no {text!r} in:\n{self.stderr}'
            time.sleep(0.01)

    def signal(self, number):
        """Send signal ``number`` to the process."""
        self.popen.send_signal(number)

    def ended_or(self, condition, limit_s=LIMIT_S):
        """Wait until the process has ended or ``condition()``; return whether it runs."""
        deadline = time.monotonic() + limit_s
        while self.popen.poll() is None and not condition():
            assert time.monotonic() < deadline, f'neither ended nor ready:\n{self.stderr}'
            time.sleep(0.01)
        return self.popen.poll() is None

    def end(self, limit_s=LIMIT_S):
        """Wait for the process to end; return its exit code."""
        try:
            return self.popen.wait(timeout=limit_s)
        finally:
            self.close()

    def close(self):
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait()
        self._stream.close()
