"""
Specification of the simulator's /tf, /tf_static and robot_description, run in-process.

The /tf tests need ``tf2_msgs``, which has no wheel on PyPI: they skip without it (``make
test`` builds it into the venv with ros2-cli-kit/install-interfaces.sh when the kit is
there). The description and the TF-off behaviour are tested either way.
"""

import math
import sys
import xml.etree.ElementTree as ElementTree

from nav_msgs.msg import Odometry
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.nodes.profile_follower import ProfileFollowerNode
from p3dx_kinematics.ros.lockstep import LockstepClient
from p3dx_kinematics.ros.qos import LATCHED_QOS, TF_QOS
from p3dx_sim.physics.robot_description import p3dx_urdf
from p3dx_sim.ros.simulator_node import SimulatorNode
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from ros_harness import make_executor, sim_time_override, spin_until
from sensor_msgs.msg import JointState
from std_msgs.msg import String

TF_HINT = ('tf2_msgs is not installed in this venv (no wheel on PyPI): run '
           '../shared/ros2-cli-kit/install-interfaces.sh .venv (make test does it when the '
           'kit is there), or use a ROS 2 Jazzy install')
# A profile with a turn, a pivot and a reverse: [right, left] rad/s for a duration [s].
PROFILE = '3\n7 0 1.0\n-2 2 0.6\n-4 -2 1.0\n'


def tf_message_type():
    """Return tf2_msgs' TFMessage, or skip the test with the way to get it."""
    try:
        from tf2_msgs.msg import TFMessage
    except ImportError:
        pytest.skip(TF_HINT)
    return TFMessage


def stamp_ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Probe(Node):
    """Records odom, joint_states and the TF topics; optionally a lockstep client."""

    def __init__(self, context, namespace='/', lockstep=False, tf=True):
        super().__init__('tf_probe', context=context, namespace=namespace)
        self.odoms, self.joints, self.tf, self.tf_static = {}, {}, [], []
        self.lockstep = LockstepClient(self, enabled=lockstep)
        self.create_subscription(Odometry, 'odom', self._on_odom, 100)
        self.create_subscription(JointState, 'joint_states',
                                 lambda msg: self.joints.setdefault(stamp_ns(msg.header.stamp),
                                                                    msg), 100)
        if tf:
            message_type = tf_message_type()
            self.create_subscription(message_type, '/tf', self.tf.append, TF_QOS)
            self.create_subscription(message_type, '/tf_static', self.tf_static.append,
                                     LATCHED_QOS)

    def _on_odom(self, msg):
        self.odoms.setdefault(stamp_ns(msg.header.stamp), msg)
        self.lockstep.answer(msg.header.stamp)

    def transforms(self, parent, child):
        """Return {stamp ns: TransformStamped} of parent -> child on /tf."""
        return {stamp_ns(t.header.stamp): t for message in self.tf for t in message.transforms
                if t.header.frame_id == parent and t.child_frame_id == child}


def make_sim(context, namespace='/', **parameters):
    values = {'real_time_factor': 0.0, 'autostart': False}
    values.update(parameters)
    return SimulatorNode(context=context, namespace=namespace, parameter_overrides=[
        Parameter(name, value=value) for name, value in values.items()])


def test_tf_odom_to_base_link_is_the_odom_pose_at_every_stamp_of_a_profile_run(
        ros_context, tmp_path):
    tf_message_type()
    profile = tmp_path / 'turns.txt'
    profile.write_text(PROFILE)
    namespace = '/tf_profile'
    sim = make_sim(ros_context, namespace, autostart=True, wait_for_clients=2)
    probe = Probe(ros_context, namespace, lockstep=True)
    follower = ProfileFollowerNode(context=ros_context, namespace=namespace,
                                   parameter_overrides=[sim_time_override(),
                                                        Parameter('profile', value=str(profile))])
    executor = make_executor(ros_context, sim, probe, follower)
    assert spin_until(executor, follower.finished.done, timeout_s=60.0)
    assert spin_until(executor, lambda: sim.state == 'stopped', timeout_s=10.0)
    probe.lockstep.leave()
    last_ns = max(probe.odoms)
    assert spin_until(executor, lambda: last_ns in probe.transforms('odom', 'base_link'),
                      timeout_s=10.0)

    base = probe.transforms('odom', 'base_link')
    # The whole run at 50 Hz: 2.6 s of profile and 1 s of settling, every sample on odom
    # and /tf. The /tf of t = 0 went out when the simulator was built, before the probe
    # existed (volatile, like tf2's /tf); odom's came again when lockstep started the run.
    assert sorted(probe.odoms) == [0] + sorted(base)
    assert sorted(base)[:2] == [20_000_000, 40_000_000] and last_ns == 3_600_000_000
    assert len(base) == 180
    for stamp, transform in base.items():
        odom = probe.odoms[stamp]
        assert (odom.header.frame_id, odom.child_frame_id) == ('odom', 'base_link')
        transform = transform.transform
        pose = odom.pose.pose
        assert (transform.translation.x, transform.translation.y, transform.translation.z) \
            == (pose.position.x, pose.position.y, pose.position.z)
        assert (transform.rotation.x, transform.rotation.y, transform.rotation.z,
                transform.rotation.w) == (pose.orientation.x, pose.orientation.y,
                                          pose.orientation.z, pose.orientation.w)
    # The robot drove: the first arc (radius 0.165 m, 2.07 rad) takes it 0.28 m away.
    assert max(math.hypot(o.pose.pose.position.x, o.pose.pose.position.y)
               for o in probe.odoms.values()) > 0.25

    # The wheels turn about +y by the joint_states angle of the same stamp.
    for child, index, y in (('left_wheel', 0, 0.165), ('right_wheel', 1, -0.165)):
        wheel = probe.transforms('base_link', child)
        assert sorted(wheel) == sorted(base)
        for stamp, transform in wheel.items():
            angle = probe.joints[stamp].position[index]
            t = transform.transform
            assert (t.translation.x, t.translation.y, t.translation.z) == (0.0, y, 0.0975)
            assert (t.rotation.x, t.rotation.z) == (0.0, 0.0)
            assert t.rotation.y == pytest.approx(math.sin(angle / 2.0), abs=1e-12)
            assert t.rotation.w == pytest.approx(math.cos(angle / 2.0), abs=1e-12)
    assert probe.joints[last_ns].position[0] != 0.0


def test_tf_static_holds_the_fixed_joints_for_a_late_subscriber(ros_context):
    tf_message_type()
    sim = make_sim(ros_context, '/tf_static_late')
    executor = make_executor(ros_context, sim)
    executor.spin_once(timeout_sec=0.1)
    probe = Probe(ros_context, '/tf_static_late')
    executor.add_node(probe)
    assert spin_until(executor, lambda: probe.tf_static, timeout_s=5.0)
    fixed = {(t.header.frame_id, t.child_frame_id): t for t in probe.tf_static[0].transforms}
    assert set(fixed) == {('base_link', 'chassis'), ('base_link', 'caster')}
    caster = fixed[('base_link', 'caster')].transform.translation
    assert (caster.x, caster.y) == (-0.20, 0.0)
    assert stamp_ns(fixed[('base_link', 'caster')].header.stamp) == 0


def test_a_namespaced_robot_carries_its_prefix_on_every_frame(ros_context):
    tf_message_type()
    namespace = '/robot1'
    sim = make_sim(ros_context, namespace, autostart=True, frame_prefix='robot1/')
    probe = Probe(ros_context, namespace)
    executor = make_executor(ros_context, sim, probe)
    assert spin_until(executor, lambda: len(probe.odoms) >= 3 and probe.tf_static
                      and probe.transforms('robot1/odom', 'robot1/base_link'), timeout_s=10.0)
    odom = next(iter(probe.odoms.values()))
    assert (odom.header.frame_id, odom.child_frame_id) == ('robot1/odom', 'robot1/base_link')
    frames = {(t.header.frame_id, t.child_frame_id) for m in probe.tf for t in m.transforms}
    assert frames == {('robot1/odom', 'robot1/base_link'),
                      ('robot1/base_link', 'robot1/left_wheel'),
                      ('robot1/base_link', 'robot1/right_wheel')}
    static = {(t.header.frame_id, t.child_frame_id) for t in probe.tf_static[0].transforms}
    assert static == {('robot1/base_link', 'robot1/chassis'),
                      ('robot1/base_link', 'robot1/caster')}


def test_odom_and_base_frame_parameters_drive_odom_tf_and_the_urdf_root(ros_context):
    sim = make_sim(ros_context, '/frames', autostart=True, odom_frame='world_odom',
                   base_frame='base_footprint')
    probe = Probe(ros_context, '/frames', tf=False)
    descriptions = []
    probe.create_subscription(String, 'robot_description', descriptions.append, LATCHED_QOS)
    executor = make_executor(ros_context, sim, probe)
    assert spin_until(executor, lambda: probe.odoms and descriptions, timeout_s=10.0)
    odom = next(iter(probe.odoms.values()))
    assert (odom.header.frame_id, odom.child_frame_id) == ('world_odom', 'base_footprint')
    root = ElementTree.fromstring(descriptions[0].data).find('link')
    assert root.get('name') == 'base_footprint'


def test_robot_description_is_latched_for_a_late_subscriber(ros_context):
    sim = make_sim(ros_context, '/description', wheel_radius=0.1)
    executor = make_executor(ros_context, sim)
    executor.spin_once(timeout_sec=0.1)
    late = Node('late_viewer', context=ros_context, namespace='/description')
    received = []
    late.create_subscription(String, 'robot_description', received.append, LATCHED_QOS)
    executor.add_node(late)
    assert spin_until(executor, lambda: received, timeout_s=5.0)
    # The simulated robot's own radius, not the default 0.0975 m of the installed file.
    assert received[0].data == p3dx_urdf(sim.geometry, sim.physical_parameters)
    cylinder = ElementTree.fromstring(received[0].data).find(
        'link[@name="left_wheel"]/visual/geometry/cylinder')
    assert float(cylinder.get('radius')) == 0.1


def test_without_tf2_msgs_tf_is_off_silently_until_someone_asks_for_it(
        ros_context, monkeypatch, capfd):
    # None in sys.modules makes the import fail as it does in a venv without the package.
    monkeypatch.setitem(sys.modules, 'tf2_msgs', None)
    monkeypatch.setitem(sys.modules, 'tf2_msgs.msg', None)
    sim = make_sim(ros_context, '/no_tf', autostart=True)
    probe = Probe(ros_context, '/no_tf', tf=False)
    descriptions = []
    probe.create_subscription(String, 'robot_description', descriptions.append, LATCHED_QOS)
    executor = make_executor(ros_context, sim, probe)
    assert spin_until(executor, lambda: len(probe.odoms) >= 5 and descriptions,
                      timeout_s=10.0)
    assert sim._samples.robot_state.enabled is False
    assert probe.count_publishers('/tf') == 0 and probe.count_publishers('/tf_static') == 0
    # The normal venv run: not a word (a debug line only).
    said = capfd.readouterr().err
    assert 'no /tf' not in said and 'tf2_msgs' not in said
    # rviz2 comes and subscribes to /tf (any type: the graph counts by name): one warning.
    probe.create_subscription(String, '/tf', lambda _msg: None, 10)
    said = []

    def warned():
        said.append(capfd.readouterr().err)
        return 'no /tf here' in ''.join(said)
    assert spin_until(executor, warned, timeout_s=10.0)
    assert sim._samples.robot_state._watch.is_canceled()  # said once: it looks no more
    lines = [line for line in ''.join(said).splitlines() if 'no /tf' in line]
    assert len(lines) == 1 and 'WARN' in lines[0]
    assert 'tf2_msgs is not installed' in lines[0] and 'docs/simulator.md' in lines[0]


@pytest.mark.parametrize('name, value', [('frame_prefix', '/robot1/'), ('odom_frame', ''),
                                         ('base_frame', 'odom')])
def test_bad_frame_parameters_raise_input_error(ros_context, name, value):
    with pytest.raises(InputError, match=name if name != 'base_frame' else 'differ'):
        make_sim(ros_context, '/bad_frames', **{name: value})
