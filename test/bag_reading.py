"""
Reading a bag in the tests with an independent reader: the mcap + mcap-ros2-support packages.

They decode each message from the schema text stored in the file, so the tests share no
code with the writer (rosbags) or with rclpy's message classes. A test module of bags marks
itself ``requires_bag_tools``: it skips, naming what is missing, where those pip packages
are (never with a module-level ``pytest.importorskip``: launch_testing's pytest plugin
imports every test module to look for a launch test, and a skip raised there ends the
whole collection).
"""

import importlib
import math

import pytest
import yaml


def _missing(*modules):
    missing = []
    for module in modules:
        try:
            importlib.import_module(module)
        except ImportError:
            missing.append(module)
    return missing


MISSING_BAG_TOOLS = _missing('rosbags', 'mcap', 'mcap_ros2')
requires_bag_tools = pytest.mark.skipif(
    bool(MISSING_BAG_TOOLS),
    reason=f'no {", ".join(MISSING_BAG_TOOLS)}: the bag writer and its test reader are pip '
           'packages (pip install rosbags mcap mcap-ros2-support, see requirements.txt)')


def readers():
    """Return ``(mcap.reader, mcap_ros2.decoder)``, or skip the test saying what is missing."""
    reader = pytest.importorskip(
        'mcap.reader', reason='the test reader of bags: pip install mcap (requirements.txt)')
    decoder = pytest.importorskip(
        'mcap_ros2.decoder',
        reason='the test decoder of bags: pip install mcap-ros2-support (requirements.txt)')
    return reader, decoder


class BagMessage:
    """One message read back: topic, type, log time [ns], the decoded message."""

    def __init__(self, channel, schema, message, decoded):
        self.topic = channel.topic
        self.type_name = schema.name
        self.log_time_ns = message.log_time
        self.publish_time_ns = message.publish_time
        self.ros = decoded

    def __repr__(self):
        return f'BagMessage({self.topic}, {self.log_time_ns} ns)'


def read_bag(folder):
    """Return ``(header, summary, [BagMessage in file order])`` of the bag folder ``folder``."""
    reader_module, decoder_module = readers()
    mcap_files = sorted(folder.glob('*.mcap'))
    assert len(mcap_files) == 1, mcap_files
    with open(mcap_files[0], 'rb') as stream:
        reader = reader_module.make_reader(
            stream, decoder_factories=[decoder_module.DecoderFactory()])
        messages = [BagMessage(channel, schema, message, decoded)
                    for schema, channel, message, decoded in reader.iter_decoded_messages(
                        log_time_order=False)]
        return reader.get_header(), reader.get_summary(), messages


def bag_metadata(folder):
    """Return the ``rosbag2_bagfile_information`` of the bag's ``metadata.yaml``."""
    return yaml.safe_load((folder / 'metadata.yaml').read_text())['rosbag2_bagfile_information']


def metadata_counts(folder):
    """Return ``{topic: message count}`` as the bag's ``metadata.yaml`` lists them."""
    return {entry['topic_metadata']['name']: entry['message_count']
            for entry in bag_metadata(folder)['topics_with_message_count']}


def counts(messages):
    """Return ``{topic: number of messages}`` of messages read back."""
    found = {}
    for message in messages:
        found[message.topic] = found.get(message.topic, 0) + 1
    return found


def stamp_s(stamp):
    """Return a decoded builtin_interfaces/Time as float seconds, as path_plotter does."""
    return stamp.sec + stamp.nanosec * 1e-9


def odom_pose(odometry):
    """Return ``(t [s], x [m], y [m], theta [rad])`` of a decoded nav_msgs/Odometry."""
    q = odometry.pose.pose.orientation
    theta = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    position = odometry.pose.pose.position
    return stamp_s(odometry.header.stamp), position.x, position.y, theta


def distinct_odom_poses(messages, topic='/odom'):
    """
    Return the poses of ``topic`` in the bag, one per stamp, in time order.

    A lockstep simulator sends a sample again while it waits for an answer: a repeat must be
    the same message (asserted), and it is one sample of the run.
    """
    by_stamp = {}
    for message in messages:
        if message.topic == topic:
            pose = odom_pose(message.ros)
            assert by_stamp.setdefault(pose[0], pose) == pose, f'two {topic} at {pose[0]} s'
    return [by_stamp[t] for t in sorted(by_stamp)]
