"""
A recorder's bags written by a process of its own: the recorder hands over CDR bytes.

Encoding MCAP records is pure Python (``rosbags``): in the recorder's process it would take
the interpreter lock from the nodes there (a lockstep demo runs all of its nodes in one
process), so that a bag cost a fifth of a fast run's time. ``BagWriterProcess`` starts
``python -m p3dx_kinematics.runs.bag_writer_process`` at once (its imports take a third of a
second, done before the run begins); the recorder only appends each message to a buffer,
which goes down a pipe (of 1 MiB where Linux allows) 64 KiB at a time, and the child writes
the bags (``runs.bag_writer.BagWriter``) on another core, one at a time, in the order of the
calls. A full pipe makes the recorder wait: memory stays bounded.

The child is in a session of its own, so a Ctrl-C in the terminal does not reach it; it
ends when told (``stop``) or when the pipe closes (the recorder's process died): it then
completes the open bag with what it got. It says on its stdout, one JSON line each, when a
bag is completed (its folder and message counts per topic), when one failed (the error
line; the rest of that bag's messages are dropped) and when it has done everything up to a
``drain``. The frames on its stdin: a kind (1 byte), the payload's length (4 bytes, little
endian) and the payload: OPEN ``[folder, key]`` (JSON), ANNOUNCE ``[connection, topic,
type name, offered QoS]`` (JSON), WRITE (connection: 2 bytes, receive time [ns]: 8 bytes,
then the CDR bytes), CLOSE, DRAIN (a token: 4 bytes), STOP. No rclpy here.
"""

import contextlib
from dataclasses import asdict
import fcntl
import json
from pathlib import Path
import struct
import subprocess
import sys
import threading

OPEN, ANNOUNCE, WRITE, CLOSE, DRAIN, STOP = range(6)
_HEADER = struct.Struct('<BI')
_WRITE = struct.Struct('<BIHq')
_TOKEN = struct.Struct('<I')
FLUSH_BYTES = 1 << 16
"""The recorder's buffer goes down the pipe when it holds this many bytes [B]."""
PIPE_BYTES = 1 << 20
"""The pipe's capacity asked for [B]: the child may lag a second of a fast run behind."""


class BagWriterProcess:
    """
    Bags written by a child process, one at a time, in the order of the calls.

    ``start_bag``, ``write`` and ``close`` only buffer their work and return; ``drain``
    waits until the child has done everything asked so far. Each bag has a key
    (path_plotter: the run index): ``completed[key]`` is the folder and the message counts
    per topic of a completed bag, ``failures[key]`` the error line of a bag that could not
    be written (``on_error(line)`` is called with it, in a thread of this object). Not for
    use from two threads at once (path_plotter's BagRecorder calls it under its lock).
    """

    def __init__(self, on_error):
        """Start the child (see ``stop``)."""
        self._on_error = on_error
        self.completed = {}
        self.failures = {}
        self._child = None
        self._reader = None
        self._buffer = bytearray()
        self._connections = {}
        self._asked = 0
        self._answered = 0
        self._answers = threading.Condition()
        self._stopped = False
        self._start_child()

    def start_bag(self, folder, key):
        """Create the bag ``folder`` (closing the open one first)."""
        if self._stopped:
            return
        self._connections = {}
        self._frame(OPEN, json.dumps([str(folder), key]).encode())

    def write(self, topic, type_name, offered_qos, data, receive_time_ns):
        """
        Append the CDR bytes ``data`` of a message of ``topic`` to the open bag.

        ``offered_qos`` (a list of OfferedQos) announces the topic with its first message in
        the bag; None when the caller knows the bag has it.
        """
        connection = self._connections.get((topic, type_name))
        if connection is None:
            connection = self._connections[(topic, type_name)] = len(self._connections)
            self._frame(ANNOUNCE, json.dumps(
                [connection, topic, type_name, [asdict(qos) for qos in offered_qos or ()]]
            ).encode())
        self._buffer += _WRITE.pack(WRITE, len(data) + 10, connection, receive_time_ns)
        self._buffer += data
        if len(self._buffer) >= FLUSH_BYTES:
            self._flush()

    def close(self):
        """Complete the open bag (summary, ``metadata.yaml``)."""
        self._frame(CLOSE)

    def drain(self):
        """Wait until the child has done everything asked so far."""
        if self._stopped:
            return
        self._asked += 1
        self._frame(DRAIN, _TOKEN.pack(self._asked))
        self._flush()
        with self._answers:
            self._answers.wait_for(lambda: self._answered >= self._asked)

    def stop(self):
        """Complete the open bag, wait for it and end the child (idempotent)."""
        if self._stopped:
            return
        self._stopped = True
        self._frame(STOP)
        self._flush()
        try:
            self._child.stdin.close()
        except OSError:
            pass  # the child is gone: its reader has said so
        self._child.wait()
        self._reader.join()

    # ---- the pipe -----------------------------------------------------------------------

    def _start_child(self):
        self._child = subprocess.Popen(
            [sys.executable, '-m', __name__], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            start_new_session=True, bufsize=0)
        with contextlib.suppress(OSError, AttributeError):  # Linux only, up to pipe-max-size
            fcntl.fcntl(self._child.stdin, fcntl.F_SETPIPE_SZ, PIPE_BYTES)
        self._reader = threading.Thread(target=self._read_answers, name='bag_answers',
                                        daemon=True)
        self._reader.start()

    def _frame(self, kind, payload=b''):
        self._buffer += _HEADER.pack(kind, len(payload))
        self._buffer += payload

    def _flush(self):
        if not self._buffer:
            return
        view, self._buffer = memoryview(self._buffer), bytearray()
        try:
            while view:  # a write that a signal interrupts may have written a part only
                view = view[self._child.stdin.write(view):]
        except (ValueError, OSError):
            pass  # the child is gone: its reader says so, and drain does not wait for it

    def _read_answers(self):
        for line in self._child.stdout:
            answer = json.loads(line)
            if 'completed' in answer:
                key, folder, counts = answer['completed']
                self.completed[key] = (Path(folder), counts)
            elif 'failed' in answer:
                key, detail = answer['failed']
                if key not in self.failures:
                    self.failures[key] = detail
                    self._on_error(detail)
            with self._answers:
                self._answered = max(self._answered, answer.get('drained', 0))
                self._answers.notify_all()
        with self._answers:
            if not self._stopped:
                self._on_error(f'the bag writer process ended (exit code {self._child.wait()})')
            self._answered = float('inf')
            self._answers.notify_all()


def _serve(commands, answers):
    """Write the bags that ``commands`` (a binary stream) ask for; say so on ``answers``."""
    from p3dx_kinematics.errors import InputError
    from p3dx_kinematics.runs.bag_writer import BagWriter, OfferedQos, \
        preload_message_definitions

    preload_message_definitions()
    state = {'bag': None, 'key': None, 'topics': {}}

    def say(**answer):
        answers.write(json.dumps(answer) + '\n')
        answers.flush()

    def fail(detail):
        if state['bag'] is not None:
            state['bag'].abandon()
            state['bag'] = None
        say(failed=[state['key'], detail])

    def close():
        bag, state['bag'] = state['bag'], None
        if bag is None:
            return
        try:
            bag.close()
        except InputError as error:
            fail(str(error))
            return
        say(completed=[state['key'], str(bag.folder), dict(bag.message_counts)])

    while True:
        header = commands.read(_HEADER.size)
        if len(header) < _HEADER.size:
            break  # the recorder is gone: complete what it handed over
        kind, length = _HEADER.unpack(header)
        payload = commands.read(length)
        try:
            if kind == WRITE:
                bag = state['bag']
                if bag is not None:
                    connection, receive_ns = struct.unpack_from('<Hq', payload)
                    topic, type_name = state['topics'][connection]
                    bag.write(topic, type_name, payload[10:], receive_ns)
            elif kind == OPEN:
                close()
                folder, state['key'] = json.loads(payload)
                state['topics'] = {}
                state['bag'] = BagWriter(folder)
            elif kind == ANNOUNCE:
                connection, topic, type_name, offered = json.loads(payload)
                state['topics'][connection] = (topic, type_name)
                if state['bag'] is not None:
                    state['bag'].add_topic(topic, type_name,
                                           [OfferedQos(**qos) for qos in offered])
            elif kind == CLOSE:
                close()
            elif kind == DRAIN:
                say(drained=_TOKEN.unpack(payload)[0])
            elif kind == STOP:
                break
        except (InputError, KeyError) as error:
            fail(str(error))
        except Exception as error:  # noqa: B902 - a failed bag must not end the others
            fail(f'{error!r}')
    close()


if __name__ == '__main__':
    _serve(sys.stdin.buffer, sys.stdout)
