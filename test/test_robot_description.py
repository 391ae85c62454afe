"""Specification of the P3-DX URDF: generated from the simulator parameters, installed as is."""

from pathlib import Path
import xml.etree.ElementTree as ElementTree

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_sim.physics.pymunk_model import P3dxPhysicalParameters
from p3dx_sim.physics.robot_description import p3dx_urdf, RobotFrames
import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent


def parse(text):
    """Return (links by name, joints by name) of a URDF text."""
    robot = ElementTree.fromstring(text)
    assert robot.tag == 'robot'
    links = {link.get('name'): link for link in robot.findall('link')}
    joints = {joint.get('name'): joint for joint in robot.findall('joint')}
    return links, joints


def numbers(element, attribute):
    return [float(value) for value in element.get(attribute).split()]


def test_the_installed_urdf_is_the_one_generated_from_the_default_parameters():
    assert (REPO_ROOT / 'urdf' / 'p3dx.urdf').read_text() == p3dx_urdf()


def test_the_link_and_joint_tree_is_the_p3dx_of_the_simulator():
    links, joints = parse(p3dx_urdf())
    assert set(links) == {'base_link', 'chassis', 'left_wheel', 'right_wheel', 'caster'}
    tree = {name: (joint.get('type'), joint.find('parent').get('link'),
                   joint.find('child').get('link')) for name, joint in joints.items()}
    assert tree == {
        'chassis_joint': ('fixed', 'base_link', 'chassis'),
        'left_wheel_joint': ('continuous', 'base_link', 'left_wheel'),
        'right_wheel_joint': ('continuous', 'base_link', 'right_wheel'),
        'caster_joint': ('fixed', 'base_link', 'caster'),
    }
    # Wheels on the 0.33 m track at axle height r = 0.0975 m, spinning about +y (REP-103).
    assert numbers(joints['left_wheel_joint'].find('origin'), 'xyz') == [0.0, 0.165, 0.0975]
    assert numbers(joints['right_wheel_joint'].find('origin'), 'xyz') == [0.0, -0.165, 0.0975]
    for name in ('left_wheel_joint', 'right_wheel_joint'):
        assert numbers(joints[name].find('axis'), 'xyz') == [0.0, 1.0, 0.0]
    for name in ('left_wheel', 'right_wheel'):
        for part in ('visual', 'collision'):
            cylinder = links[name].find(f'{part}/geometry/cylinder')
            assert float(cylinder.get('radius')) == 0.0975
    # The caster touches the floor 0.20 m behind P.
    caster_origin = numbers(joints['caster_joint'].find('origin'), 'xyz')
    radius = float(links['caster'].find('collision/geometry/sphere').get('radius'))
    assert caster_origin[:2] == [-0.20, 0.0] and caster_origin[2] == radius


def test_the_chassis_is_the_455_by_381_mm_footprint_with_the_whole_9_kg():
    links, _ = parse(p3dx_urdf())
    box = numbers(links['chassis'].find('collision/geometry/box'), 'size')
    assert box[:2] == [0.455, 0.381]
    masses = {name: float(link.find('inertial/mass').get('value'))
              for name, link in links.items() if link.find('inertial') is not None}
    assert masses == {'chassis': 9.0, 'left_wheel': 0.0, 'right_wheel': 0.0}
    inertia = links['chassis'].find('inertial/inertia')
    # Yaw inertia of the physics' uniform box: 9 (0.455^2 + 0.381^2) / 12 kg m^2.
    assert float(inertia.get('izz')) == pytest.approx(0.2641395, rel=1e-12)
    for name in ('left_wheel', 'right_wheel'):
        spin = links[name].find('inertial/inertia')
        assert float(spin.get('iyy')) == 0.005
        # Thin-disc ratio: the tensor satisfies the triangle inequality.
        assert float(spin.get('ixx')) + float(spin.get('izz')) >= float(spin.get('iyy'))


def test_other_parameters_give_the_matching_robot():
    text = p3dx_urdf(DifferentialDriveGeometry(wheel_radius_m=0.1, wheel_separation_m=0.4),
                     P3dxPhysicalParameters(mass_kg=12.0, caster_offset_m=0.15),
                     base_link='base_footprint')
    links, joints = parse(text)
    assert 'base_footprint' in links and 'base_link' not in links
    assert numbers(joints['left_wheel_joint'].find('origin'), 'xyz') == [0.0, 0.2, 0.1]
    assert numbers(joints['right_wheel_joint'].find('origin'), 'xyz') == [0.0, -0.2, 0.1]
    assert float(links['left_wheel'].find('visual/geometry/cylinder').get('radius')) == 0.1
    assert numbers(joints['caster_joint'].find('origin'), 'xyz')[0] == -0.15
    assert float(links['chassis'].find('inertial/mass').get('value')) == 12.0
    assert joints['chassis_joint'].find('parent').get('link') == 'base_footprint'


def test_frame_prefix_is_prepended_to_every_frame():
    frames = RobotFrames(frame_prefix='robot1/')
    assert (frames.odom, frames.base, frames.frame('left_wheel')) == (
        'robot1/odom', 'robot1/base_link', 'robot1/left_wheel')
    assert RobotFrames().odom == 'odom'


@pytest.mark.parametrize('fields', [
    {'frame_prefix': '/robot1/'}, {'odom_frame': ''}, {'base_frame': 'base link'},
    {'odom_frame': 'base_link'}])
def test_frame_names_that_tf2_would_reject_raise_input_error(fields):
    with pytest.raises(InputError, match='parameter'):
        RobotFrames(**fields)
