"""
path_plotter's bag of each run: the CDR bytes of its topics, into the run folder's ``bag/``.

Each topic has one subscription, ``raw=True``: its callback gets the CDR bytes as they
were received, which go into the bag (``p3dx_kinematics.runs.bag_writer``) as they are; a
topic that path_plotter also reads is deserialised once from them for its callback. Topic
names in the bag are the resolved ones, as in the ROS graph (``/robot1/odom`` in a
namespace). A message's receive stamp is the node clock's time when it arrives: with
``use_sim_time`` (path_plotter) the last ``/clock``, as ``ros2 bag record --use-sim-time``
stamps.

Which bag a message goes into: a run's bag opens at the run's second odom sample (a run of
fewer than two samples is never saved) in the run's folder, and gets first the last message
of each latched topic (``robot_description``, ``/tf_static``, ``scenario_info`` ...) from
before, then the messages held since the previous bag closed (at most ``PENDING_LIMIT``), so
that each bag is complete in itself. It closes when path_plotter saves the run at its end
(the simulation stopped, a reset, a shutdown), and as soon as the receive time goes back (the
simulation was reset): what comes after waits for the next run. Held messages older than a
time jump are dropped.
"""

import collections
import importlib.util
import struct
import threading
import time

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.runs.bag_writer import bag_folder, OfferedQos
from p3dx_kinematics.runs.bag_writer_process import BagWriterProcess
from rclpy.serialization import deserialize_message

PENDING_LIMIT = 10000
"""Messages held at most between two bags (the oldest go first)."""


def clock_message_ns(data):
    """
    Return the time [ns] in the CDR bytes of a rosgraph_msgs/Clock message.

    The message is one builtin_interfaces/Time (int32 sec, uint32 nanosec) right after the
    4-byte encapsulation header, whose second byte says the byte order (1: little endian).
    """
    sec, nanosec = struct.unpack_from('<iI' if data[1] else '>iI', data, 4)
    return sec * 1_000_000_000 + nanosec


def message_type_name(msg_type):
    """Return the ROS type name of a message class, e.g. ``nav_msgs/msg/Odometry``."""
    package, kind = msg_type.__module__.split('.')[:2]
    return f'{package}/{kind}/{msg_type.__name__}'


def offered_qos(endpoint_infos):
    """Return the OfferedQos of each publisher in ``endpoint_infos`` (rclpy TopicEndpointInfo)."""
    offered = []
    for info in endpoint_infos:
        qos = info.qos_profile
        offered.append(OfferedQos(
            history=qos.history.name.lower(), depth=int(qos.depth),
            reliability=qos.reliability.name.lower(), durability=qos.durability.name.lower(),
            deadline_ns=qos.deadline.nanoseconds, lifespan_ns=qos.lifespan.nanoseconds,
            liveliness=qos.liveliness.name.lower(),
            liveliness_lease_duration_ns=qos.liveliness_lease_duration.nanoseconds,
            avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions)))
    return offered


class _Topic:
    """A recorded topic: resolved name, ROS type name, whether its state is latched."""

    def __init__(self, name, type_name, latched):
        self.name, self.type_name, self.latched = name, type_name, latched
        self.subscription = None


class BagRecorder:
    """
    The bags of one path_plotter: a bag per run, in ``run_folder(run_index)/bag``.

    ``run_folder(run_index)`` returns (creating it) the folder of a run. With ``enabled``
    false nothing is recorded and ``subscribe`` makes ordinary subscriptions. The bags are
    written by a process of their own (``runs.bag_writer_process.BagWriterProcess``): a
    callback here only stamps and buffers its message. A bag that cannot be written is
    logged as an error once and abandoned; the recording goes on, and ``close_run`` says so.
    """

    def __init__(self, node, run_folder, enabled=True):
        """Record for ``node`` (its clock gives the receive stamps)."""
        self._node = node
        self._run_folder = run_folder
        self.enabled = bool(enabled)
        if self.enabled and importlib.util.find_spec('rosbags') is None:
            # The results matter more than the bag: record without it and say why.
            node.get_logger().warning(
                'bag is true, but the rosbags package is not installed (pip install '
                'rosbags, see requirements.txt): no bag/ in the run folders')
            self.enabled = False
        # Sim time: the receive stamp is the last /clock, as the node clock would say (read
        # from the recorded /clock itself, which costs a tenth of asking the node clock).
        self._sim_time = bool(node.get_parameter('use_sim_time').value)
        self._clock_ns = 0
        self._topics = {}
        self._sample_topics = {}
        self._open_run = None
        self._announced = set()
        self._closed_runs = set()
        self._failed_runs = {}
        self._pending = collections.deque(maxlen=PENDING_LIMIT)
        self._latched = {}
        self._sequence = 0
        self._last_receive_ns = None
        self._lock = threading.RLock()
        self._worker = None
        self._worker_completed = self._worker_failures = {}
        if self.enabled:
            self._worker = BagWriterProcess(self._on_worker_error)
            self._worker_completed = self._worker.completed
            self._worker_failures = self._worker.failures

    # ---- subscriptions ------------------------------------------------------------------

    def subscribe(self, msg_type, topic, callback, qos, latched=False, run_sample=False):
        """
        Subscribe ``callback(msg)`` to ``topic`` and, when recording, record the topic.

        ``latched``: the topic is state (transient local) that each bag starts with. The
        message is in the bag before the callback runs, unless ``run_sample`` (odom): the
        callback is then ``callback(msg, data)``, ``data`` the CDR bytes (None when not
        recording), and it records them with ``write_sample`` once it knows their run.
        """
        if not self.enabled:
            if run_sample:
                return self._node.create_subscription(
                    msg_type, topic, lambda message: callback(message, None), qos)
            return self._node.create_subscription(msg_type, topic, callback, qos)
        entry = _Topic(self._node.resolve_topic_name(topic), message_type_name(msg_type),
                       latched)

        def on_message(data):
            # A raw take and deserialize_message cost about what a typed take does (rclpy
            # 7.1), and the bag gets the bytes as they came.
            message = deserialize_message(data, msg_type)
            if run_sample:
                callback(message, data)
                return
            self._receive(entry, data)
            callback(message)
        entry.subscription = self._node.create_subscription(msg_type, topic, on_message, qos,
                                                            raw=True)
        self._topics[entry.name] = entry
        if run_sample:
            # write_sample's topic as the caller names it: no name resolution per sample.
            self._sample_topics[topic] = entry
        return entry.subscription

    def record(self, msg_type, topic, qos, latched=False):
        """
        Record ``topic`` (of ``msg_type``) into the bags; nothing else reads it here.

        A topic recorded before with another type is recorded with this one from now on.
        """
        if not self.enabled:
            return
        entry = _Topic(self._node.resolve_topic_name(topic), message_type_name(msg_type),
                       latched)
        previous = self._topics.get(entry.name)
        if previous is not None:
            if previous.type_name == entry.type_name:
                return
            self._node.destroy_subscription(previous.subscription)
        entry.subscription = self._node.create_subscription(
            msg_type, topic, lambda data: self._receive(entry, data), qos, raw=True)
        self._topics[entry.name] = entry

    def record_clock(self, msg_type, qos):
        """Record ``/clock`` (of ``msg_type``, rosgraph_msgs/Clock); it gives the sim time."""
        if not self.enabled:
            return
        entry = _Topic(self._node.resolve_topic_name('/clock'), message_type_name(msg_type),
                       False)

        def on_clock(data):
            self._clock_ns = clock_message_ns(data)
            self._receive(entry, data)
        entry.subscription = self._node.create_subscription(msg_type, '/clock', on_clock, qos,
                                                            raw=True)
        self._topics[entry.name] = entry

    @property
    def clock_ns(self):
        """Return the sim time [ns] of the last ``/clock`` recorded (0 before the first)."""
        return self._clock_ns

    # ---- messages -----------------------------------------------------------------------

    def write_sample(self, topic, data, run_index, run_samples):
        """
        Record the CDR bytes ``data`` of a message of ``topic`` (as given to ``subscribe``).

        The message is sample N of a run (odom, subscribed with ``run_sample``):
        ``run_index`` is the run that holds the sample, ``run_samples`` is N: the run's bag
        opens at its second sample; a message of another run than the open bag's closes
        that bag first. Does nothing when ``data`` is None (not recording).
        """
        if data is not None:
            self._receive(self._sample_topics[topic], data, (run_index, run_samples))

    def _receive(self, topic, data, run=None):
        """Route the CDR bytes ``data`` of a message of ``topic`` to the open bag, or hold it."""
        receive_ns = self._clock_ns if self._sim_time else time.time_ns()
        with self._lock:
            if self._worker is None:
                return
            if self._last_receive_ns is not None and receive_ns < self._last_receive_ns:
                # Simulation time went back (a reset): this run is over, the next begins.
                self._close_bag()
                self._pending.clear()
            self._last_receive_ns = receive_ns
            self._sequence += 1
            entry = (self._sequence, topic, data, receive_ns)
            if topic.latched:
                self._latched[topic.name] = entry
            if run is not None:
                self._follow_run(*run)
            if self._open_run is None:
                self._pending.append(entry)
            else:
                self._write(entry)

    def _follow_run(self, run_index, run_samples):
        if self._open_run is not None and self._open_run != run_index:
            self._close_bag()
        if self._open_run is None and run_samples >= 2 and run_index not in self._closed_runs:
            self._open_bag(run_index)

    def _open_bag(self, run_index):
        self._closed_runs.add(run_index)
        try:
            folder = bag_folder(self._run_folder(run_index))
        except InputError as error:
            self._fail(run_index, str(error))
            return
        self._worker.start_bag(folder, run_index)
        self._open_run = run_index
        self._announced = set()
        first_pending = self._pending[0][0] if self._pending else self._sequence + 1
        start_ns = self._pending[0][3] if self._pending else self._last_receive_ns
        # The latched state from before what is held (a previous run's), at this bag's start.
        for sequence, topic, data, _ in sorted(self._latched.values(), key=lambda e: e[0]):
            if sequence < first_pending:
                self._write((sequence, topic, data, start_ns))
        while self._pending:
            self._write(self._pending.popleft())

    def _write(self, entry):
        _, topic, data, receive_ns = entry
        offered = None
        if (topic.name, topic.type_name) not in self._announced:
            # The publishers' QoS, as ros2 bag record keeps it for ros2 bag play.
            self._announced.add((topic.name, topic.type_name))
            offered = offered_qos(self._node.get_publishers_info_by_topic(topic.name))
        self._worker.write(topic.name, topic.type_name, offered, data, receive_ns)

    def _fail(self, run_index, detail):
        message = f'the bag of run {run_index} is not complete: {detail}'
        self._node.get_logger().error(message)
        self._failed_runs.setdefault(run_index, message)

    def _on_worker_error(self, detail):
        """Say at once that a bag failed (called in the thread that hears the bag writer)."""
        self._node.get_logger().error(f'a bag could not be written: {detail}')

    def _close_bag(self):
        if self._open_run is not None:
            self._worker.close()
            self._open_run = None

    def _run_result(self, run_index):
        """Return the bag folder of ``run_index`` or None; raise InputError if it failed."""
        failure = self._failed_runs.get(run_index) or (
            self._worker_failures.get(run_index) and
            f'the bag of run {run_index} is not complete: {self._worker_failures[run_index]}')
        if failure:
            raise InputError(failure)
        completed = self._worker_completed.get(run_index)
        return None if completed is None else completed[0]

    @property
    def completed(self):
        """Return ``{run_index: (bag folder, message counts per topic)}`` of the completed bags."""
        return dict(self._worker_completed)

    # ---- endings ------------------------------------------------------------------------

    def close_run(self, run_index):
        """
        Complete the bag of run ``run_index`` if it is open (the run was saved at its end).

        Waits until the bag is written. Returns the bag's folder if the run has a complete
        bag, else None; raises InputError if its bag failed (then or before).
        """
        with self._lock:
            if self._worker is None:
                return None
            self._closed_runs.add(run_index)
            if self._open_run == run_index:
                self._close_bag()
            self._worker.drain()
            return self._run_result(run_index)

    def close(self):
        """
        Complete the open bag, drop what is held and end the bag writer (shutdown).

        Raises InputError if the bag could not be completed.
        """
        with self._lock:
            if self._worker is None:
                return
            run_index = self._open_run
            self._pending.clear()
            self._worker.stop()
            self._worker = None
            if run_index is not None:
                self._run_result(run_index)
