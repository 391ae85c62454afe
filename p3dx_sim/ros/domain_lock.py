"""
One simulator per ROS domain on this machine, decided at once by a lock file.

Every simulator holds an exclusive ``flock`` on ``<tmp>/p3dx_sim-<net>-domain<N>.lock``
(``<net>``: the network namespace, which DDS discovery does not cross) from before its
first message to its end; the kernel releases it when the process ends, however it ends.
A second simulator on the machine finds it held at once, with no discovery delay: it is
the newcomer, and it stops before it publishes anything, naming the holder, which the
holder writes into the file. (Simulators on other hosts are the graph's business:
``clock_guard``.) With ``ROS_AUTOMATIC_DISCOVERY_RANGE=OFF`` processes do not discover
each other, so two simulators do not meet and no lock is taken.
"""

import contextlib
import fcntl
import json
import os
import tempfile


def lock_path(domain_id):
    """Return the lock file of ``domain_id`` for this machine's network namespace."""
    try:
        network = os.stat('/proc/self/ns/net').st_ino
    except OSError:
        network = 'host'
    return os.path.join(tempfile.gettempdir(), f'p3dx_sim-{network}-domain{domain_id}.lock')


class DomainLock:
    """The simulator's hold on its ROS domain (see the module docstring)."""

    def __init__(self, domain_id):
        """Prepare the lock of ``domain_id``; nothing is held yet."""
        self.path = lock_path(domain_id)
        self._fd = None

    def acquire(self, holder):
        """
        Take the lock and write ``holder`` (a JSON-ready dict) into it; return None.

        If another process holds it, return what that one wrote about itself (a dict,
        empty when it had not written it yet) and hold nothing.
        """
        if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').upper() == 'OFF':
            return None
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        except PermissionError:  # another user's file in /tmp: it can still be locked
            fd = os.open(self.path, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            other = _read_holder(fd)
            os.close(fd)
            return other
        self._fd = fd
        with contextlib.suppress(OSError):  # read-only: the holder stays anonymous
            os.ftruncate(fd, 0)
            os.pwrite(fd, json.dumps(holder).encode(), 0)
        return None

    def release(self):
        """Let the domain go (the process's end does it too)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def _read_holder(fd):
    with contextlib.suppress(OSError, ValueError):
        holder = json.loads(os.pread(fd, 4096, 0).decode() or '{}')
        if isinstance(holder, dict):
            return holder
    return {}
