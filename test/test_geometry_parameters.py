"""The robot's geometry is declared once, with one range per parameter, read once."""

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.nodes.go_to_pose import GoToPoseNode
from p3dx_kinematics.nodes.profile_follower import ProfileFollowerNode
from p3dx_sim.ros.simulator_node import SimulatorNode
import pytest
from rclpy.parameter import Parameter
from ros_harness import sim_time_override

GEOMETRY = ('wheel_radius', 'wheel_separation', 'max_wheel_speed')
# The ranges written out here, independently of ros/parameters.py (docs/reference.md's).
RANGES = {'wheel_radius': (0.001, 1.0), 'wheel_separation': (0.001, 5.0),
          'max_wheel_speed': (0.001, 1000.0)}
NODES = {'go_to_pose': GoToPoseNode, 'profile_follower': ProfileFollowerNode,
         'simulator': SimulatorNode}


@pytest.fixture
def make_node(ros_context):
    made = []

    def make(name, *overrides):
        node = NODES[name](context=ros_context,
                           parameter_overrides=[sim_time_override(), *overrides])
        made.append(node)
        return node
    yield make
    for node in made:
        node.destroy_node()


@pytest.mark.parametrize('name', NODES)
def test_every_node_declares_the_same_geometry_read_only_with_one_range(make_node, name):
    node = make_node(name)
    for descriptor in node.describe_parameters(list(GEOMETRY)):
        (declared,) = descriptor.floating_point_range
        assert (declared.from_value, declared.to_value) == RANGES[descriptor.name]
        assert descriptor.read_only


@pytest.mark.parametrize('name', NODES)
def test_the_geometry_parameters_give_the_node_its_model(make_node, name):
    node = make_node(name, Parameter('wheel_radius', value=0.11),
                     Parameter('wheel_separation', value=0.4),
                     Parameter('max_wheel_speed', value=8.0))
    geometry = node.geometry
    assert (geometry.wheel_radius_m, geometry.wheel_separation_m,
            geometry.max_wheel_speed_rad_s) == (0.11, 0.4, 8.0)


@pytest.mark.parametrize('name', NODES)
def test_a_wheel_radius_beyond_its_range_is_refused_by_every_node(make_node, name):
    # go_to_pose and profile_follower took up to 10 m before the ranges were one.
    with pytest.raises(InputError, match='wheel_radius'):
        make_node(name, Parameter('wheel_radius', value=2.0))


@pytest.mark.parametrize('name', NODES)
def test_a_set_after_start_is_refused_with_one_text(make_node, name):
    node = make_node(name)
    result = node.set_parameters([Parameter('wheel_separation', value=0.5)])[0]
    assert not result.successful
    assert result.reason == 'Trying to set a read-only parameter: wheel_separation.'
    assert node.get_parameter('wheel_separation').value == 0.33
