"""
A run's rosbag2 bag: the folder ``bag/`` in its run folder, one MCAP file and ``metadata.yaml``.

The layout that Jazzy's ``ros2 bag record -s mcap`` writes: rosbag2 metadata version 9,
MCAP profile ``ros2``, one schema per message type in ``ros2msg`` encoding (the message
definition with those of its fields' types, as rosbag2 concatenates them), one channel per
topic with its publishers' QoS (``offered_qos_profiles``), messages as CDR. It is written
by the ``rosbags`` library, which needs no ROS install. Two things differ from a bag of
``ros2 bag record``, and no reader depends on them: the MCAP file is ``bag/bag.mcap``
(``ros2 bag record`` numbers its split files, ``bag_0.mcap``; readers take the name from
``metadata.yaml``) and ``ros_distro`` says ``rosbags``.

Messages go to disk as they come, one MCAP chunk (1 MiB) at a time, so a long run never
holds its bag in memory. ``close`` writes the MCAP summary and then ``metadata.yaml``
(atomically): a folder without ``metadata.yaml`` is a bag cut short (a killed process).
A message is given as its CDR bytes, as a ROS subscription receives them, and its receive
time [ns] (path_plotter: simulation time), which becomes the MCAP log and publish time.
No rclpy.
"""

import contextlib
from dataclasses import dataclass
import functools
from pathlib import Path
import threading

from p3dx_kinematics.errors import InputError

BAG_FOLDER = 'bag'
"""Name of a run folder's bag."""
METADATA_FILE = 'metadata.yaml'
ROSBAG2_VERSION = 9
"""The rosbag2 metadata version of Jazzy (0.26)."""
INFINITE_NS = 9_223_372_036_854_775_807
"""rmw's infinite duration [ns] (RMW_DURATION_INFINITE): no deadline, lifespan or lease."""


@dataclass(frozen=True)
class OfferedQos:
    """
    The QoS a topic's publisher offers, as ``metadata.yaml`` names it (``ros2 bag play`` uses it).

    Policies are rmw's lower-case names: history ``keep_last``, ``keep_all``,
    ``system_default``; reliability ``reliable``, ``best_effort``; durability ``volatile``,
    ``transient_local``; liveliness ``automatic``, ``manual_by_topic``. Durations [ns].
    """

    history: str = 'keep_last'
    depth: int = 0
    reliability: str = 'reliable'
    durability: str = 'volatile'
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness: str = 'automatic'
    liveliness_lease_duration_ns: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False


def bag_folder(run_folder):
    """Return the bag folder of the run folder ``run_folder``."""
    return Path(run_folder) / BAG_FOLDER


def is_bag_folder(path):
    """Return whether ``path`` is a rosbag2 folder (it holds a ``metadata.yaml``)."""
    return (Path(path) / METADATA_FILE).is_file()


_TYPESTORE_LOCK = threading.Lock()


@functools.lru_cache(maxsize=None)
def _typestore():
    from rosbags.typesys import get_typestore, Stores

    return get_typestore(Stores.ROS2_JAZZY)


def preload_message_definitions():
    """Load the message definitions of Jazzy now (a few tenths of a second), e.g. in a thread."""
    with _TYPESTORE_LOCK:
        _typestore()


@functools.lru_cache(maxsize=None)
def message_definition(type_name):
    """
    Return ``(ros2msg definition text, RIHS01 type hash)`` of a Jazzy message type.

    ``type_name`` is written ``package/msg/Type``, e.g. ``nav_msgs/msg/Odometry``. Raises
    KeyError for a type that Jazzy's standard interfaces do not have.
    """
    with _TYPESTORE_LOCK:
        store = _typestore()
    if type_name not in store.types:
        raise KeyError(f'{type_name}: not a message type of ROS 2 Jazzy')
    text, _ = store.generate_msgdef(type_name, ros_version=2)
    return text, store.hash_rihs01(type_name)


def _rosbags_qos(offered):
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, \
        QosReliability, QosTime

    def duration(nanoseconds):
        return QosTime(*divmod(int(nanoseconds), 1_000_000_000))

    return Qos(QosHistory[offered.history.upper()], int(offered.depth),
               QosReliability[offered.reliability.upper()],
               QosDurability[offered.durability.upper()], duration(offered.deadline_ns),
               duration(offered.lifespan_ns), QosLiveliness[offered.liveliness.upper()],
               duration(offered.liveliness_lease_duration_ns),
               bool(offered.avoid_ros_namespace_conventions))


class BagWriter:
    """
    One rosbag2 MCAP bag, written message by message; ``close`` completes it.

    ``add_topic`` announces a topic (its type and offered QoS) before its first message;
    ``write`` appends a message. ``message_counts`` says how many each topic has. Any
    failure to write raises InputError naming the bag folder.
    """

    def __init__(self, folder):
        """Create the bag folder ``folder`` (it must not exist) and its MCAP file."""
        from rosbags.rosbag2 import StoragePlugin, Writer, WriterError

        self.folder = Path(folder)
        self._writer_error = WriterError
        self._connections = {}
        self.message_counts = {}
        self._closed = False
        with self._failing_as_input_error('cannot create the bag', WriterError):
            self._writer = Writer(self.folder, version=ROSBAG2_VERSION,
                                  storage_plugin=StoragePlugin.MCAP)
            self._writer.open()

    @contextlib.contextmanager
    def _failing_as_input_error(self, what, writer_error):
        """Turn an OSError or a rosbags WriterError into an InputError naming the bag."""
        try:
            yield
        except (OSError, writer_error) as error:
            detail = getattr(error, 'strerror', None) or error
            raise InputError(f'{what} {str(self.folder)!r} ({detail})') from error

    @property
    def topics(self):
        """Return the ``(topic, type name)`` pairs announced so far, in order."""
        return list(self._connections)

    def has_topic(self, topic, type_name):
        """Return whether ``topic`` with messages of ``type_name`` was announced."""
        return (topic, type_name) in self._connections

    def add_topic(self, topic, type_name, offered_qos=()):
        """
        Announce ``topic`` (``/odom``) with messages of ``type_name`` (``nav_msgs/msg/Odometry``).

        ``offered_qos`` lists an OfferedQos per publisher of the topic. Raises KeyError for a
        type that Jazzy does not have.
        """
        from rosbags.rosbag2 import WriterError

        key = (topic, type_name)
        if key in self._connections:
            raise ValueError(f'topic {topic} ({type_name}) is already in the bag {self.folder}')
        definition, type_hash = message_definition(type_name)
        with self._failing_as_input_error(f'cannot add topic {topic} to the bag', WriterError):
            self._connections[key] = self._writer.add_connection(
                topic, type_name, msgdef=definition, rihs01=type_hash,
                offered_qos_profiles=[_rosbags_qos(qos) for qos in offered_qos])
        self.message_counts.setdefault(topic, 0)

    def write(self, topic, type_name, data, receive_time_ns):
        """
        Append a message of ``topic``: its CDR bytes ``data``, received at ``receive_time_ns``.

        The topic must have been announced with ``type_name``.
        """
        if receive_time_ns < 0:
            raise ValueError(f'receive time {receive_time_ns} ns: expected >= 0')
        connection = self._connections[(topic, type_name)]
        try:
            self._writer.write(connection, int(receive_time_ns), data)
        except Exception:  # noqa: B902 - named below; the usual case pays no context manager
            with self._failing_as_input_error('cannot write to the bag', self._writer_error):
                raise
        self.message_counts[topic] += 1

    @property
    def closed(self):
        """Return whether the bag was completed or abandoned after a failure."""
        return self._closed

    def close(self):
        """Write the MCAP summary and ``metadata.yaml``: the bag is complete (idempotent)."""
        from rosbags.rosbag2 import WriterError

        if self._closed:
            return
        self._closed = True
        try:
            with self._failing_as_input_error('cannot complete the bag', WriterError):
                self._writer.close()
        except InputError:
            self._writer.abort()
            raise

    def abandon(self):
        """Close the MCAP file as it is, without summary or ``metadata.yaml`` (after a failure)."""
        if not self._closed:
            self._closed = True
            self._writer.abort()


QUEUE_LIMIT = 20000
"""Items queued at most for the bag thread; a caller then waits (bounded memory)."""
BATCH = 500
"""Items that wake the bag thread at once; fewer wait at most FLUSH_PERIOD_S."""
FLUSH_PERIOD_S = 0.2
"""Longest wait [s, wall clock] of a queued item before the bag thread writes it."""


class BagWriterThread:
    """
    Bags written in a thread of their own, one at a time, in the order of the calls.

    ``start_bag``, ``write`` and ``close`` only queue their work and return, so that encoding
    MCAP records and a slow disk never hold up the caller (a lockstep simulation): as
    rosbag2's own recorder writes from a cache in a thread of its own. The thread wakes for
    BATCH items or after FLUSH_PERIOD_S, not for each message (every wake-up would be a
    handover of Python's lock), and sleeps while nothing comes; it starts with the first
    bag. At most QUEUE_LIMIT items wait (the caller then waits: memory stays bounded);
    ``drain`` waits until everything queued so far is done.

    Each bag has a key (path_plotter: the run index): ``completed[key]`` is the folder and
    the message counts per topic of a completed bag, ``failures[key]`` the error line of a
    bag that could not be written (``on_error(line)`` is called with it, in the thread); the
    rest of that bag's messages are dropped.
    """

    def __init__(self, on_error):
        """Get ready; the thread starts with the first bag (a daemon: see ``stop``)."""
        import collections

        self._on_error = on_error
        self._items = collections.deque()
        self._wake = threading.Event()
        self._sleeping = False
        self._progress = threading.Condition()
        self._queued = self._done = 0
        self._bag = None
        self._key = None
        self.completed = {}
        self.failures = {}
        self._stopped = False
        self._thread = None

    def start_bag(self, folder, key):
        """Queue: create the bag ``folder`` (closing the open one first)."""
        if self._thread is None and not self._stopped:
            self._thread = threading.Thread(target=self._run, name='bag_writer', daemon=True)
            self._thread.start()
        self._put(self._open, folder, key)

    def write(self, topic, type_name, offered_qos, data, receive_time_ns):
        """
        Queue: append the CDR bytes ``data`` of a message of ``topic`` to the bag.

        ``offered_qos`` (a list of OfferedQos) announces the topic if the bag has not got
        it yet; None when the caller knows the bag has it.
        """
        self._put(self._write, topic, type_name, offered_qos, data, receive_time_ns)

    def close(self):
        """Queue: complete the open bag (summary, ``metadata.yaml``)."""
        self._put(self._close)

    def drain(self):
        """Wait until everything queued so far is done."""
        if self._stopped or self._thread is None:
            return
        target = self._queued
        self._wake.set()
        with self._progress:
            self._progress.wait_for(lambda: self._done >= target)

    def stop(self):
        """
        Complete the open bag, wait for it, and end the thread (idempotent).

        A process that ends without it (killed) leaves its bag cut short: the thread is a
        daemon, which does not keep the process alive.
        """
        if self._stopped:
            return
        if self._thread is not None:
            self.close()
            self._put(None)
            self._wake.set()
            self._thread.join()
        self._stopped = True

    def _put(self, function, *arguments):
        if self._stopped or self._thread is None:
            return
        if len(self._items) >= QUEUE_LIMIT:
            self._wake.set()
            with self._progress:
                self._progress.wait_for(lambda: len(self._items) < QUEUE_LIMIT // 2)
        self._items.append((function, arguments))
        self._queued += 1
        if self._sleeping or len(self._items) == BATCH:
            self._wake.set()

    def _run(self):
        preload_message_definitions()
        while True:
            if not self._items:
                # Nothing to do: sleep until something comes (an idle node costs nothing).
                self._sleeping = True
                self._wake.wait()
                self._sleeping = False
                self._wake.clear()
            # Then gather a batch: BATCH items, FLUSH_PERIOD_S, or a drain, whichever first.
            self._wake.wait(FLUSH_PERIOD_S)
            self._wake.clear()
            done = 0
            while self._items:
                function, arguments = self._items.popleft()
                done += 1
                if function is None:
                    self._finished(done)
                    return
                try:
                    function(*arguments)
                except Exception as error:  # noqa: B902 - a failed bag must not end the thread
                    self._fail(f'{error!r}')
            self._finished(done)

    def _finished(self, count):
        with self._progress:
            self._done += count
            self._progress.notify_all()

    def _open(self, folder, key):
        self._close()
        self._key = key
        try:
            self._bag = BagWriter(folder)
        except InputError as error:
            self._fail(str(error))

    def _write(self, topic, type_name, offered_qos, data, receive_time_ns):
        if self._bag is None:
            return
        try:
            if not self._bag.has_topic(topic, type_name):
                self._bag.add_topic(topic, type_name, offered_qos or ())
            self._bag.write(topic, type_name, data, receive_time_ns)
        except (InputError, KeyError) as error:
            self._fail(str(error))

    def _close(self):
        bag, self._bag = self._bag, None
        if bag is None:
            return
        try:
            bag.close()
        except InputError as error:
            self._fail(str(error))
            return
        self.completed[self._key] = (bag.folder, dict(bag.message_counts))

    def _fail(self, detail):
        if self._bag is not None:
            self._bag.abandon()
            self._bag = None
        if self._key not in self.failures:
            self.failures[self._key] = detail
            self._on_error(detail)
