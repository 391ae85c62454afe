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
holds its bag in memory (path_plotter's bags are written by a process of their own,
``runs.bag_writer_process``). ``close`` writes the MCAP summary and then ``metadata.yaml``
(atomically): a folder without ``metadata.yaml`` is a bag cut short (its writer killed).
A message is given as its CDR bytes, as a ROS subscription receives them, and its receive
time [ns] (path_plotter: simulation time), which becomes the MCAP log and publish time.
No rclpy.
"""

import contextlib
from dataclasses import dataclass
import functools
from pathlib import Path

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


@functools.lru_cache(maxsize=None)
def _typestore():
    from rosbags.typesys import get_typestore, Stores

    return get_typestore(Stores.ROS2_JAZZY)


def preload_message_definitions():
    """Load the message definitions of Jazzy now (a few tenths of a second), before a bag."""
    _typestore()


@functools.lru_cache(maxsize=None)
def message_definition(type_name):
    """
    Return ``(ros2msg definition text, RIHS01 type hash)`` of a Jazzy message type.

    ``type_name`` is written ``package/msg/Type``, e.g. ``nav_msgs/msg/Odometry``. Raises
    KeyError for a type that Jazzy's standard interfaces do not have.
    """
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
