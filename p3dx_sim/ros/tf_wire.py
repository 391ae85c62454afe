"""
The ``/tf`` message of each odom sample as the CDR bytes rclpy would send, patched in place.

A TFMessage of three transforms built field by field costs about 60 us per sample in Python
(each field a checked property, then the conversion to C); its CDR bytes differ from sample
to sample only in the three stamps and the three transforms. ``TfWire`` serialises the
message once with rclpy, finds where those fields are in the bytes (by writing a distinct
value into each and looking for it, so the layout comes from rclpy itself, never from a
hand-written CDR description) and then writes each sample's values there with ``struct``:
a few microseconds. ``Publisher.publish`` sends such bytes as they are (``publish_raw``).
A subscriber gets exactly the message the field-by-field build would give (a test compares
them).
"""

import struct

from rclpy.serialization import serialize_message

_SENTINEL_SEC = 0x5A5A0000
"""The stamp sec of transform i is _SENTINEL_SEC + i while the layout is looked for."""
_SENTINEL_DOUBLE = 1.0e300
"""Field j of transform i's translation and rotation is (this + 1e290 (8 i + j)) then."""


def _layout_of(message, transforms):
    """Return the byte offsets ``(stamp, transform)`` of each of ``transforms`` in ``message``."""
    for index, transform in enumerate(transforms):
        transform.header.stamp.sec = _SENTINEL_SEC + index
        transform.header.stamp.nanosec = _SENTINEL_SEC + index
        for field, value in zip(_fields(transform), _sentinels(index)):
            setattr(*field, value)
    data = serialize_message(message)
    order = '<' if data[1] else '>'
    offsets = []
    for index in range(len(transforms)):
        stamp = data.find(struct.pack(f'{order}iI', _SENTINEL_SEC + index,
                                      _SENTINEL_SEC + index))
        values = data.find(struct.pack(f'{order}7d', *_sentinels(index)))
        if stamp < 0 or values < 0:
            raise ValueError('the /tf message has a layout that TfWire cannot patch')
        offsets.append((stamp, values))
    return order, offsets


def _fields(transform):
    """Return the (object, attribute) of a transform's 7 doubles, in CDR order."""
    translation, rotation = transform.transform.translation, transform.transform.rotation
    return [(translation, 'x'), (translation, 'y'), (translation, 'z'),
            (rotation, 'x'), (rotation, 'y'), (rotation, 'z'), (rotation, 'w')]


def _sentinels(index):
    return [_SENTINEL_DOUBLE + 1.0e290 * (8 * index + j) for j in range(7)]


class TfWire:
    """
    The CDR bytes of one TFMessage whose stamps and transforms change from sample to sample.

    ``message`` is a tf2_msgs/TFMessage with its frame ids set (they stay as given);
    ``encode`` returns the bytes with new stamps and transforms.
    """

    def __init__(self, message):
        """Learn the layout of ``message`` (its transforms' values are left as sentinels)."""
        transforms = list(message.transforms)
        order, self._offsets = _layout_of(message, transforms)
        self._bytes = bytearray(serialize_message(message))
        self._stamp = struct.Struct(f'{order}iI')
        self._transform = struct.Struct(f'{order}7d')

    def encode(self, sec, nanosec, transforms):
        """
        Return the CDR bytes of the message with every stamp ``sec``, ``nanosec``.

        ``transforms`` gives, per transform of the message and in its order, the translation
        [m] and rotation (a unit quaternion) ``(x, y, z, qx, qy, qz, qw)``.
        """
        data = self._bytes
        for (stamp_at, values_at), values in zip(self._offsets, transforms):
            self._stamp.pack_into(data, stamp_at, sec, nanosec)
            self._transform.pack_into(data, values_at, *values)
        return bytes(data)
