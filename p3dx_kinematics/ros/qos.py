"""
The QoS profiles of the package: one named profile per use, its reason written here once.

Every publisher and subscription of the nodes and the simulator takes one of these. A
writer and a reader match when the reader asks no more than the writer offers: a best-effort
reader matches any writer, a transient-local reader only a transient-local writer.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, qos_profile_parameter_events, \
    QoSProfile, ReliabilityPolicy


def reliable_qos(depth, latched=False):
    """
    Return the reliable QoS that keeps the last ``depth`` messages.

    ``latched``: transient local, so that a reader that matches late still gets them.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                  else DurabilityPolicy.VOLATILE))


LATCHED_QOS = reliable_qos(1, latched=True)
"""
State that late joiners need, its last value only: ``p3dx_sim/state`` and ``p3dx_sim/config``,
``robot_description``, ``/tf_static``, ``goal_pose`` as go_to_pose publishes it, the goal
markers, the final record's acknowledgement, a lockstep client's membership.
"""

STREAM_QOS = reliable_qos(10)
"""
The simulator's streams (``/clock``, ``odom``, ``joint_states``, the V-REP topics) and the
commands (``cmd_vel``, ``wheel_cmd``, ``/motorsVel``), written and read: reliable and
volatile, 10 deep (what ``create_publisher(..., 10)`` gives), as a ROS 2 driver offers them.
"""

CONTROLLER_ODOM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                                 reliability=ReliabilityPolicy.BEST_EFFORT,
                                 durability=DurabilityPolicy.VOLATILE)
"""
``odom`` as a scenario node (go_to_pose, profile_follower) or ``p3dx_ctl odom`` reads it.

Best effort, so that it matches a reliable publisher (the simulator) and a sensor-style one
(a real robot's driver) alike; 50 deep, so that a node busy for a moment still answers every
sample in order (each one gets its ``ideal_odom`` and, in lockstep, its answer).
"""

RECORDER_ODOM_QOS = reliable_qos(5000)
"""
``odom`` and ``joint_states`` as path_plotter records them: reliable, with a deep queue that
keeps every sample while the executor is busy for a while (e.g. writing a run's files).
"""

IDEAL_ODOM_QOS = reliable_qos(500, latched=True)
"""``ideal_odom`` as a scenario node writes it: a recorder matched late still gets the start."""

RECORDER_IDEAL_ODOM_QOS = reliable_qos(5000, latched=True)
"""``ideal_odom`` as path_plotter reads it: transient local, as deep as RECORDER_ODOM_QOS."""

BAG_STREAM_QOS = reliable_qos(100)
"""The streams only the bag reads (``/clock``, ``/tf``, the commands): reliable, as published."""

TF_QOS = reliable_qos(100)
"""``/tf`` as the simulator writes it: what tf2_ros's TransformBroadcaster offers."""

BAG_TF_STATIC_QOS = reliable_qos(10, latched=True)
"""``/tf_static`` as the bag reads it: transient local, for the frames sent before it matched."""

GOAL_QOS = reliable_qos(5)
"""
``goal_pose`` as go_to_pose reads it: volatile, because rviz2's goal tool publishes volatile
and a transient-local reader would not match it.
"""

SCENARIO_INFO_QOS = reliable_qos(1000, latched=True)
"""
``scenario_info``, written and read: reliable and transient local, 1000 deep, so that a
recorder matched late or busy for a while loses none of the run's events.
"""

LOCKSTEP_MEMBERSHIP_READER_QOS = reliable_qos(100, latched=True)
"""
The simulator's reader of lockstep memberships: each client keeps its last word (LATCHED_QOS)
for a simulator that comes later; the reader keeps many, its history shared by all writers.
"""

LOCKSTEP_ANSWER_QOS = reliable_qos(100)
"""The simulator's reader of lockstep answers: volatile, it never sees old answers."""

LOCKSTEP_ANSWER_HISTORY_QOS = reliable_qos(5000, latched=True)
"""
A lockstep client's writer of answers, and path_plotter's reader of them: the writer keeps
its recent answers for a recorder that discovers it late (path_plotter reads the scenario
node's commands from them): at 50 Hz, 100 s of sim time, more than any discovery delay.
"""

PARAMETER_EVENTS_QOS = qos_profile_parameter_events
"""``/parameter_events`` as rclpy's nodes write it (speed_gui follows the target's speed)."""
