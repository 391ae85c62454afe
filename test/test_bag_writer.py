"""
The bag writer (runs.bag_writer), read back by an independent reader: mcap + mcap-ros2-support.

The messages are serialised by rclpy (the bytes a subscription receives) and decoded by
mcap-ros2-support from the schema text in the file, so writer and reader share no code.
"""

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.ros.messages import make_odometry
from p3dx_kinematics.runs.bag_writer import BagWriter, INFINITE_NS, \
    is_bag_folder, OfferedQos
from p3dx_kinematics.runs.bag_writer_process import BagWriterProcess
import pytest
from rclpy.serialization import serialize_message
from std_msgs.msg import String
import yaml

from bag_reading import bag_metadata as metadata, read_bag, requires_bag_tools  # noqa: I100

pytestmark = requires_bag_tools

ODOM = 'nav_msgs/msg/Odometry'
LATCHED = OfferedQos(history='unknown', depth=0, durability='transient_local')


def odometry(t_s):
    """Return an Odometry at sim time t_s on a unit circle, heading along it."""
    stamp_ns = int(round(t_s * 1e9))
    msg = make_odometry(Time(), (math.cos(t_s), math.sin(t_s), t_s + math.pi / 2), 1.0, 1.0)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return msg


@pytest.fixture
def written(tmp_path):
    """Return a bag of 50 odom samples (20 ms apart), a latched string and a command."""
    folder = tmp_path / 'bag'
    bag = BagWriter(folder)
    bag.add_topic('/robot_description', 'std_msgs/msg/String', [LATCHED])
    bag.write('/robot_description', 'std_msgs/msg/String',
              serialize_message(String(data='<robot name="p3dx"/>')), 0)
    bag.add_topic('/odom', ODOM, [OfferedQos(history='unknown')])
    bag.add_topic('/cmd_vel', 'geometry_msgs/msg/Twist')
    for index in range(50):
        t_ns = 20_000_000 * index
        bag.write('/odom', ODOM, serialize_message(odometry(t_ns * 1e-9)), t_ns)
        if index == 10:
            command = Twist()
            command.linear.x, command.angular.z = 0.5, -0.25
            bag.write('/cmd_vel', 'geometry_msgs/msg/Twist', serialize_message(command), t_ns)
    bag.close()
    return folder


def test_every_message_reads_back_with_its_stamp_and_values(written):
    header, summary, messages = read_bag(written)
    odom = [(m.log_time_ns, m.publish_time_ns, m.ros) for m in messages if m.topic == '/odom']
    assert [log for log, _, _ in odom] == [20_000_000 * i for i in range(50)]
    assert all(log == publish for log, publish, _ in odom)
    for log, _, decoded in odom:
        expected = odometry(log * 1e-9)
        assert decoded.header.stamp.sec * 10**9 + decoded.header.stamp.nanosec == log
        assert decoded.pose.pose.position.x == expected.pose.pose.position.x
        assert decoded.pose.pose.position.y == expected.pose.pose.position.y
        assert decoded.pose.pose.orientation.z == expected.pose.pose.orientation.z
        assert decoded.pose.pose.orientation.w == expected.pose.pose.orientation.w
        assert decoded.child_frame_id == 'base_link'
    command = [m.ros for m in messages if m.topic == '/cmd_vel']
    assert [(c.linear.x, c.angular.z) for c in command] == [(0.5, -0.25)]
    description = [m.ros for m in messages if m.topic == '/robot_description']
    assert [d.data for d in description] == ['<robot name="p3dx"/>']
    assert summary.statistics.message_count == 52


def test_the_file_is_a_ros2_mcap_with_ros2msg_schemas_and_cdr_messages(written):
    header, summary, _ = read_bag(written)
    assert header.profile == 'ros2'
    assert {schema.encoding for schema in summary.schemas.values()} == {'ros2msg'}
    assert {channel.message_encoding for channel in summary.channels.values()} == {'cdr'}
    schemas = {schema.name: schema.data.decode() for schema in summary.schemas.values()}
    # rosbag2's layout: the type's own fields, then each nested type after a MSG: line.
    assert set(schemas) == {'nav_msgs/msg/Odometry', 'geometry_msgs/msg/Twist',
                            'std_msgs/msg/String'}
    assert 'MSG: geometry_msgs/PoseWithCovariance' in schemas['nav_msgs/msg/Odometry']
    assert 'MSG: builtin_interfaces/Time' in schemas['nav_msgs/msg/Odometry']
    qos = {channel.topic: yaml.safe_load(channel.metadata['offered_qos_profiles'])
           for channel in summary.channels.values()}
    assert qos['/robot_description'][0]['durability'] == 'transient_local'
    assert qos['/cmd_vel'] == []


def test_metadata_yaml_is_rosbag2_version_9_and_agrees_with_the_file(written):
    info = metadata(written)
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == ['bag.mcap']
    assert info['message_count'] == 52
    assert info['starting_time']['nanoseconds_since_epoch'] == 0
    assert info['duration']['nanoseconds'] == 49 * 20_000_000
    counts = {entry['topic_metadata']['name']: entry['message_count']
              for entry in info['topics_with_message_count']}
    assert counts == {'/odom': 50, '/cmd_vel': 1, '/robot_description': 1}
    _, summary, _ = read_bag(written)
    channels = {channel.id: channel.topic for channel in summary.channels.values()}
    assert {channels[cid]: n for cid, n in summary.statistics.channel_message_counts.items()} \
        == counts
    odom = next(entry['topic_metadata'] for entry in info['topics_with_message_count']
                if entry['topic_metadata']['name'] == '/odom')
    assert odom['type'] == ODOM
    assert odom['serialization_format'] == 'cdr'
    assert odom['type_description_hash'].startswith('RIHS01_')
    qos = odom['offered_qos_profiles'][0]
    assert qos['history'] == 'unknown' and qos['reliability'] == 'reliable'
    assert qos['deadline'] == {'sec': INFINITE_NS // 10**9, 'nsec': INFINITE_NS % 10**9}
    assert is_bag_folder(written)


def test_messages_are_on_disk_before_the_bag_is_closed(tmp_path):
    # A long run's bag is written chunk by chunk as it goes, never held in memory whole.
    bag = BagWriter(tmp_path / 'bag')
    bag.add_topic('/odom', ODOM)
    data = serialize_message(odometry(0.0))
    for index in range(5 * 2**20 // len(data)):
        bag.write('/odom', ODOM, data, index)
    assert (tmp_path / 'bag' / 'bag.mcap').stat().st_size > 4 * 2**20
    assert not is_bag_folder(tmp_path / 'bag'), 'metadata.yaml before the bag is complete'
    bag.close()
    bag.close()  # a second close changes nothing
    assert metadata(tmp_path / 'bag')['message_count'] == 5 * 2**20 // len(data)


def test_an_existing_folder_is_refused_with_an_error_naming_it(tmp_path):
    (tmp_path / 'bag').mkdir()
    with pytest.raises(InputError, match=r"cannot create the bag '.*/bag'.*exists"):
        BagWriter(tmp_path / 'bag')


def test_a_type_that_jazzy_does_not_have_is_refused(tmp_path):
    bag = BagWriter(tmp_path / 'bag')
    with pytest.raises(KeyError, match='not a message type of ROS 2 Jazzy'):
        bag.add_topic('/x', 'my_msgs/msg/Thing')
    bag.close()


def test_an_odometry_bag_decodes_to_the_same_values_as_rclpy_sent(tmp_path):
    # The decoded message equals the sent one field by field, covariance included.
    sent = odometry(1.25)
    sent.pose.covariance[0], sent.twist.covariance[35] = 0.01, 0.02
    bag = BagWriter(tmp_path / 'bag')
    bag.add_topic('/odom', ODOM)
    bag.write('/odom', ODOM, serialize_message(sent), 1_250_000_000)
    bag.close()
    message, = read_bag(tmp_path / 'bag')[2]
    decoded = message.ros
    assert isinstance(sent, Odometry)
    assert list(decoded.pose.covariance) == list(sent.pose.covariance)
    assert list(decoded.twist.covariance) == list(sent.twist.covariance)
    assert decoded.twist.twist.linear.x == sent.twist.twist.linear.x


def test_the_bag_process_writes_in_order_and_drain_waits_for_it(tmp_path):
    errors = []
    writer = BagWriterProcess(errors.append)
    data = serialize_message(odometry(0.5))
    writer.start_bag(tmp_path / 'first', 0)
    for index in range(1200):  # more than a buffer's worth: some go down the pipe at once
        writer.write('/odom', ODOM, [OfferedQos()] if index == 0 else None, data, index)
    writer.close()
    writer.start_bag(tmp_path / 'second', 1)
    writer.write('/odom', ODOM, [], data, 7)
    writer.drain()
    assert writer.completed[0] == (tmp_path / 'first', {'/odom': 1200})
    assert 1 not in writer.completed  # still open
    writer.stop()
    assert writer.completed[1] == (tmp_path / 'second', {'/odom': 1})
    assert metadata(tmp_path / 'first')['message_count'] == 1200
    assert [m.log_time_ns for m in read_bag(tmp_path / 'first')[2]] == list(range(1200))
    assert errors == []


def test_a_bag_the_process_cannot_write_is_reported_once_and_the_next_one_works(tmp_path):
    errors = []
    writer = BagWriterProcess(errors.append)
    (tmp_path / 'taken').mkdir()
    writer.start_bag(tmp_path / 'taken', 0)
    writer.write('/odom', ODOM, [], serialize_message(odometry(0.0)), 0)
    writer.start_bag(tmp_path / 'free', 1)
    writer.write('/odom', ODOM, [], serialize_message(odometry(0.0)), 0)
    writer.stop()
    assert list(writer.failures) == [0] and 'exists' in writer.failures[0]
    assert len(errors) == 1 and errors[0] == writer.failures[0]
    assert writer.completed == {1: (tmp_path / 'free', {'/odom': 1})}


def test_a_recorder_that_dies_leaves_the_bag_complete_with_what_it_handed_over(tmp_path):
    writer = BagWriterProcess(lambda line: None)
    writer.start_bag(tmp_path / 'bag', 0)
    for index in range(10):
        writer.write('/odom', ODOM, [], serialize_message(odometry(0.1 * index)), index)
    writer.drain()
    # The recorder's end without stop (a SIGKILL): the pipe closes, nothing more comes.
    writer._child.stdin.close()
    assert writer._child.wait(timeout=60) == 0
    assert metadata(tmp_path / 'bag')['message_count'] == 10
