"""
``scenario_info``: what a scenario node says about its run, for path_plotter to record.

One ``std_msgs/String`` holding a JSON object:

- ``scenario``, ``title`` (strings) and ``metrics`` (an object): the node's figures so far;
  a later message's replace an earlier one's. ``final`` (true/false, or absent for a node
  that never ends the run itself, as teleop): true on the node's last word about the run.
  ``exact_label`` (optional): what the node's ``ideal_odom`` is.
- ``t_s`` (a number, or null before the node has handled any sample): the sim time [s] the
  message speaks at, the stamp of the last odom sample the node had handled (or its clock).
  A message may reach the recorder after a sim reset that it knows nothing of.
- ``clock_resets`` (an integer): how many times the node has seen sim time go back (a sim
  reset: a new run). The messages of one run share it, so the recorder gives a message held
  up on the way (a loaded machine, a simulation many times faster than real time) to the
  run it is about, whatever its ``t_s`` (``runs.scenario_words``).
- ``record`` (a string) names the node's record; ``end_s`` (a number, final messages
  only): the sim time [s] of the last ``ideal_odom`` sample the node published. The
  recorder acknowledges a final record once it holds every sample up to ``end_s``
  (``ros.final_record``).
- ``events`` (``[{t_s, label}]``): the events since the node's previous message only;
  ``events_from`` (an integer): how many events the node had sent before them, and
  ``events_of`` (a string): who counts them (one token per publisher, so that a restarted
  node counts from 0 again). Each event travels once, so a message costs the same at the
  first segment of a profile and at the 100 000th. A message without ``events_from``
  carries the whole list (the form of hand-written publishers and older nodes).

The format lives here, both ways (``encode``, ``decode``), with the publisher the scenario
nodes share (``ScenarioInfoPublisher``). The recorder puts the events together again into
the run folder's ``events: [{t_s, label}]``.
"""

from dataclasses import dataclass, field
import json
import math
import uuid

from p3dx_kinematics.ros.qos import SCENARIO_INFO_QOS
from std_msgs.msg import String

TOPIC = 'scenario_info'


@dataclass
class ScenarioInfo:
    """One ``scenario_info`` message, decoded; ``events`` are ``(t [s], label)`` pairs."""

    scenario: str = None
    title: str = None
    metrics: dict = field(default_factory=dict)
    final: bool = None
    exact_label: str = None
    t_s: float = None
    events: list = field(default_factory=list)
    events_from: int = None
    events_of: str = None
    clock_resets: int = None
    record: str = None
    end_s: float = None


def encode(info):
    """Return the JSON text of ``info`` (a ScenarioInfo); keys that are None are left out."""
    data = {'scenario': info.scenario, 'title': info.title, 'metrics': info.metrics,
            'final': info.final, 'exact_label': info.exact_label, 't_s': info.t_s,
            'events': [{'t_s': time_s, 'label': label} for time_s, label in info.events],
            'events_from': info.events_from, 'events_of': info.events_of,
            'clock_resets': info.clock_resets, 'record': info.record, 'end_s': info.end_s}
    return json.dumps({key: value for key, value in data.items()
                       if value is not None or key == 't_s'})


def decode(text):
    """Return the ScenarioInfo in ``text``; raise ValueError saying what is wrong with it."""
    try:
        data = json.loads(text)
        if not isinstance(data, dict):
            raise ValueError('not a JSON object')
        metrics = data.get('metrics', {})
        if not isinstance(metrics, dict):
            raise ValueError('"metrics" is not a JSON object')
        events = [(_finite(event['t_s'], 'an event t_s'), str(event['label']))
                  for event in data.get('events') or []]
        t_s = data.get('t_s')
        events_from = _count(data.get('events_from'), '"events_from"')
        clock_resets = _count(data.get('clock_resets'), '"clock_resets"')
        final = data.get('final')
        end_s = data.get('end_s')
        return ScenarioInfo(
            scenario=data.get('scenario'), title=data.get('title'), metrics=metrics,
            final=None if final is None else bool(final), exact_label=data.get('exact_label'),
            t_s=None if t_s is None else _finite(t_s, '"t_s"'), events=events,
            events_from=events_from, clock_resets=clock_resets,
            events_of=None if data.get('events_of') is None else str(data['events_of']),
            record=None if data.get('record') is None else str(data['record']),
            end_s=None if end_s is None else _finite(end_s, '"end_s"'))
    except (TypeError, KeyError) as error:
        raise ValueError(f'malformed ({error!r})') from None


def _count(value, what):
    if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                              or value < 0):
        raise ValueError(f'{what} must be a count >= 0, got {value!r}')
    return value


def _finite(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        raise ValueError(f'{what} must be a finite number, got {value!r}')
    return float(value)


class ScenarioInfoPublisher:
    """
    A scenario node's ``scenario_info``: the title, metrics and final word, each event once.

    ``publish()`` sends the node's current word (with ``end_s`` in the final one);
    ``add_event(t_s, label)`` sends one event (with the last title and metrics), the way a
    node marks a moment of its run: a segment starts, the controller turns in place, a key
    is pressed; ``note_clock_reset()`` when the node sees sim time go back and goes on with
    the next run (teleop). ``publisher`` is the rclpy Publisher (e.g. to wait until the
    final word is acknowledged before the node ends).
    """

    def __init__(self, node, scenario, exact_label=None, record=None):
        """Create the publisher on ``node`` (topic ``scenario_info``, relative)."""
        self.publisher = node.create_publisher(String, TOPIC, SCENARIO_INFO_QOS)
        self._info = ScenarioInfo(scenario=scenario, title='', exact_label=exact_label,
                                  events_from=0, events_of=uuid.uuid4().hex[:12],
                                  clock_resets=0, record=record)

    def publish(self, title=None, metrics=None, final=None, t_s=None, end_s=None):
        """
        Send the node's word: ``title`` and ``metrics`` (None: the last ones), ``final``.

        ``final`` None keeps the last value (left out while it was never given); ``t_s``
        is the sim time [s] the message speaks at (None: not known yet); ``end_s`` [s]
        that of the node's last ``ideal_odom`` sample, in its final word.
        """
        info = self._info
        if title is not None:
            info.title = str(title)
        if metrics is not None:
            info.metrics = dict(metrics)
        if final is not None:
            info.final = bool(final)
        info.end_s = None if end_s is None else float(end_s)
        self._send(t_s, [])

    def note_clock_reset(self):
        """Say from the next message on that sim time went back: the words of a new run."""
        self._info.clock_resets += 1

    def add_event(self, t_s, label, title=None, metrics=None):
        """Send one event at sim time ``t_s`` [s] with ``title``, ``metrics`` (None: the last)."""
        if title is not None:
            self._info.title = str(title)
        if metrics is not None:
            self._info.metrics = dict(metrics)
        self._send(t_s, [(float(t_s), str(label))])

    def _send(self, t_s, events):
        info = self._info
        info.t_s = None if t_s is None else float(t_s)
        info.events = events
        self.publisher.publish(String(data=encode(info)))
        info.events_from += len(events)
        info.events = []
