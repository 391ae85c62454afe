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

Users share the file: its first creator makes it writable by all (0666, whatever the
umask), so every user's simulator can name itself in it. One that cannot write it (a
file an older version left 0644) holds the lock all the same, unnamed; what the file
still says is then an earlier holder's, so a record is believed only while its process
lives and started before the record's ``started_unix_s`` (a pid can be reused).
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
        fd = _open_shared(self.path)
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


def _open_shared(path):
    """Open the lock file at ``path``, made writable by every user if this call creates it."""
    try:
        return os.open(path, os.O_RDWR)
    except FileNotFoundError:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:  # another simulator made it just now
            return _open_shared(path)
        os.fchmod(fd, 0o666)  # the umask took the others' write bit
        return fd
    except PermissionError:  # another user's file that an older version left 0644
        return os.open(path, os.O_RDONLY)


def _read_holder(fd):
    with contextlib.suppress(OSError, ValueError):
        holder = json.loads(os.pread(fd, 4096, 0).decode() or '{}')
        if isinstance(holder, dict):
            return holder if record_is_current(holder) else {}
    return {}


def record_is_current(holder):
    """
    Return whether ``holder`` (a lock file's record) can be the lock's holder now.

    True when it names no process (a record without ``pid``), or when its process lives and
    started no later than the record's ``started_unix_s`` [s since 1970] (when given): a
    record whose process is gone, or whose pid a newer process reuses, is an earlier
    holder's, left in a file the present holder could not write.
    """
    pid = holder.get('pid')
    if not isinstance(pid, int):
        return 'pid' not in holder
    started = _process_start_unix_s(pid)
    if started is None:
        return False
    recorded = holder.get('started_unix_s')
    return not isinstance(recorded, (int, float)) or started <= recorded + 1.0


def _process_start_unix_s(pid):
    """Return when process ``pid`` started [s since 1970], or None if there is none."""
    try:
        with open(f'/proc/{pid}/stat') as stream:
            fields = stream.read().rsplit(')', 1)[1].split()
        with open('/proc/stat') as stream:
            boot = next(float(line.split()[1]) for line in stream if line.startswith('btime'))
    except (OSError, IndexError, StopIteration, ValueError):
        return None
    return boot + int(fields[19]) / os.sysconf('SC_CLK_TCK')  # field 22 of stat(5)
