"""
A process started by one of the package's launch files ends when that launch is gone.

``ros2 launch`` stopped by SIGTERM (or SIGKILL) ends without signalling the processes it
started (upstream launch: "using SIGTERM can result in orphaned processes"): they would
run on, holding the ROS domain. So the package's launch files give every process they
start the environment variable ``P3DX_LAUNCH_PID``, the launch's own process id; a node
that finds it watches that process and, once it is gone, ends as on SIGHUP (its
controlling process gone): robot stopped, run saved. A node started by hand (a shell,
``ros2 run``) has no such variable and is never ended this way.

Under those launch files a node also exits 0 after a signal that interrupted its task
(launch logs any other exit code as ``[ERROR] process has died``; the node's own log line
and the run's metrics say ``interrupted``, and so does the launch's last line).
"""

import os
import select

LAUNCH_PID_VARIABLE = 'P3DX_LAUNCH_PID'
INTERRUPTED_LINE = 'interrupted by'
"""The start of a task node's log line after a signal ended its task (the launch reads it)."""


class LaunchParentWatch:
    """Whether the launch process named by ``P3DX_LAUNCH_PID`` has ended (Linux: a pidfd)."""

    def __init__(self, environ=None):
        """Look for the variable in ``environ`` (default ``os.environ``) and open the watch."""
        text = (os.environ if environ is None else environ).get(LAUNCH_PID_VARIABLE, '')
        self.pid = int(text) if text.strip().isdigit() and int(text) > 1 else None
        self._pidfd = None
        self._gone = False
        if self.pid is None:
            return
        try:
            self._pidfd = os.pidfd_open(self.pid)
        except ProcessLookupError:
            self._gone = True  # ended before this process got here
        except (AttributeError, OSError):
            # No pidfd (another OS, an old kernel): whether the parent is still that process.
            self._pidfd = None

    @property
    def active(self):
        """Return whether this process was started by one of the package's launch files."""
        return self.pid is not None

    def gone(self):
        """Return whether the launch process has ended (never, for a process started by hand)."""
        if self._gone or self.pid is None:
            return self._gone
        if self._pidfd is not None:
            self._gone = bool(select.select([self._pidfd], [], [], 0.0)[0])
        else:
            self._gone = os.getppid() != self.pid and not _alive(self.pid)
        return self._gone


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
