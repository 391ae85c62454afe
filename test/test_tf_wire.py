"""The /tf bytes patched in place are the message a field-by-field build serialises to."""

import math
import random

from geometry_msgs.msg import TransformStamped
from p3dx_sim.ros.robot_state import axis_angle_quaternion
from p3dx_sim.ros.tf_wire import TfWire
from rclpy.serialization import deserialize_message, serialize_message
from test_robot_state import tf_message_type

FRAMES = [('odom', 'base_link'), ('base_link', 'left_wheel'), ('base_link', 'right_wheel')]


def built(tf_message, sec, nanosec, values):
    """Return the TFMessage built field by field, as the simulator did before TfWire."""
    transforms = []
    for (parent, child), (x, y, z, qx, qy, qz, qw) in zip(FRAMES, values):
        transform = TransformStamped()
        transform.header.frame_id, transform.child_frame_id = parent, child
        transform.header.stamp.sec, transform.header.stamp.nanosec = sec, nanosec
        translation, rotation = transform.transform.translation, transform.transform.rotation
        translation.x, translation.y, translation.z = x, y, z
        rotation.x, rotation.y, rotation.z, rotation.w = qx, qy, qz, qw
        transforms.append(transform)
    return tf_message(transforms=transforms)


def test_each_sample_s_bytes_are_the_bytes_of_the_message_built_field_by_field():
    tf_message = tf_message_type()
    wire = TfWire(built(tf_message, 0, 0, [(0.0,) * 6 + (1.0,)] * 3))
    generator = random.Random(7)
    for sample in range(200):
        sec, nanosec = sample // 50, (sample % 50) * 20_000_000
        values = [tuple(generator.uniform(-50.0, 50.0) for _ in range(3))
                  + axis_angle_quaternion((0.0, 1.0, 0.0), generator.uniform(-1e3, 1e3))
                  for _ in FRAMES]
        data = wire.encode(sec, nanosec, values)
        assert data == serialize_message(built(tf_message, sec, nanosec, values))
        received = deserialize_message(data, tf_message)
        assert [t.child_frame_id for t in received.transforms] == [c for _, c in FRAMES]
        assert received.transforms[2].transform.rotation.w == values[2][6]


def test_a_wheel_quaternion_is_a_unit_turn_about_its_axis():
    x, y, z, w = axis_angle_quaternion((0.0, 1.0, 0.0), math.pi / 2.0)
    assert (x, z) == (0.0, 0.0) and math.isclose(y, math.sqrt(0.5)) \
        and math.isclose(w, math.sqrt(0.5))
