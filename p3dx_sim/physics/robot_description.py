"""
The URDF of the simulated P3-DX, generated from the simulator's own parameters (no rclpy).

One source of geometry: the link/joint tree below is built from the same
``DifferentialDriveGeometry`` (wheel radius r, track 2l) and ``P3dxPhysicalParameters``
(mass, chassis footprint, caster offset, wheel spin inertia) that ``P3dxPhysics`` steps, so
the robot that rviz2 draws is the robot that is simulated, even with ``wheel_radius:=0.1``
on the command line. The simulator publishes this text on ``robot_description`` and its
joints as TF; ``urdf/p3dx.urdf`` in the package is the text for the default parameters
(a test checks that it is; regenerate it with ``python -m p3dx_sim.physics.robot_description >
urdf/p3dx.urdf``).

Frames (REP-103: x forward, y left, z up; REP-105 names):

- ``base_link``: the root, at the point P midway between the wheel contact points, on the
  floor (z = 0), so that the planar pose [x, y, theta] of ``odom`` is its pose in ``odom``.
- ``chassis`` (fixed): the body; its collision box is the footprint L x W = 0.455 x
  0.381 m centred on P whose box inertia the physics uses, its visual the part of that box
  between the tyres; it carries the whole mass of the robot.
- ``left_wheel``, ``right_wheel`` (continuous joints ``left_wheel_joint``,
  ``right_wheel_joint`` about +y, the names of ``joint_states``): on the axle at
  (0, +-l, r); a positive angle rolls the robot forward.
- ``caster`` (fixed): the caster wheel, touching the floor ``caster_offset_m`` behind P.

Masses as the physics has them: the chassis carries ``mass_kg`` (the wheels' mass is part
of it, as in the physics' single rigid body) with the uniform-box inertia whose yaw
component is the physics' ``yaw_inertia_kg_m2``; each wheel's inertial has mass 0 and only
the spin inertia ``wheel_inertia_kg_m2`` about its axle (with the thin-disc ratio about the
other two axes, so the tensor stays physical). The heights (chassis box, caster radius,
tyre width) are drawing figures only: the planar physics has no height.
"""

from dataclasses import dataclass
import math
import sys
from xml.sax.saxutils import quoteattr

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry
from p3dx_kinematics.kinematics.wheel_model import WHEEL_JOINTS
from p3dx_sim.physics.pymunk_model import P3dxPhysicalParameters

ROBOT_NAME = 'p3dx'
DEFAULT_BASE_LINK = 'base_link'
CHASSIS_CLEARANCE_M = 0.06
"""Height [m] of the chassis box's underside above the floor (drawing only)."""
CHASSIS_HEIGHT_M = 0.18
"""Height [m] of the chassis box (drawing only)."""
TYRE_WIDTH_M = 0.047
"""Width [m] of the drive tyres (drawing only)."""
TYRE_GAP_M = 0.01
"""Gap [m] between a tyre and the drawn body (drawing only)."""
CASTER_RADIUS_M = 0.0375
"""Radius [m] of the caster wheel (drawing only)."""


@dataclass(frozen=True)
class RobotFrames:
    """
    The TF frame names of one simulated robot: the simulator's frame parameters.

    ``odom_frame`` and ``base_frame`` are the names before the prefix; ``frame_prefix`` is
    prepended as it is to every frame, as robot_state_publisher's parameter of that name
    does (``robot1/`` gives ``robot1/odom``, ``robot1/base_link``, ``robot1/left_wheel``);
    the URDF's link names carry no prefix.
    """

    odom_frame: str = 'odom'
    base_frame: str = DEFAULT_BASE_LINK
    frame_prefix: str = ''

    def __post_init__(self):
        """Refuse names that tf2 would reject (empty, a leading '/', white space)."""
        for name in ('odom_frame', 'base_frame', 'frame_prefix'):
            value = getattr(self, name)
            empty_allowed = name == 'frame_prefix'
            if not isinstance(value, str) or (not value and not empty_allowed) \
                    or value.startswith('/') or any(c.isspace() for c in value):
                raise InputError(
                    f'parameter {name} must be a frame name without a leading "/" or white '
                    f'space{"" if empty_allowed else ", not empty"}, got {value!r}')
        if self.odom_frame == self.base_frame:
            raise InputError(f'parameters odom_frame and base_frame must differ, both are '
                             f'{self.odom_frame!r}')

    def frame(self, link):
        """Return the TF frame id of URDF link (or frame name) ``link``: prefix + name."""
        return self.frame_prefix + link

    @property
    def odom(self):
        """Return the TF frame id of the odometry frame (``odom.header.frame_id``)."""
        return self.frame(self.odom_frame)

    @property
    def base(self):
        """Return the TF frame id of the robot's base frame, ``odom.child_frame_id``."""
        return self.frame(self.base_frame)


@dataclass(frozen=True)
class Joint:
    """
    One URDF joint: ``parent`` -> ``child`` at ``xyz`` [m] in the parent frame.

    ``kind`` is ``'fixed'`` or ``'continuous'``; ``axis`` is the rotation axis of a
    continuous joint in the child frame (a unit vector), None for a fixed joint. No joint
    of the P3-DX is rotated at zero angle, so there is no ``rpy``.
    """

    name: str
    kind: str
    parent: str
    child: str
    xyz: tuple
    axis: tuple = None


@dataclass(frozen=True)
class Inertial:
    """Mass [kg] at ``xyz`` [m] (link frame) with the principal moments [kg m^2]."""

    mass_kg: float
    xyz: tuple
    ixx: float
    iyy: float
    izz: float


@dataclass(frozen=True)
class P3dxModel:
    """The P3-DX's joints and the inertials of its links, from the simulator's parameters."""

    base_link: str
    joints: tuple
    inertials: dict
    geometry: DifferentialDriveGeometry
    parameters: P3dxPhysicalParameters


def p3dx_model(geometry=None, parameters=None, base_link=DEFAULT_BASE_LINK):
    """
    Return the ``P3dxModel`` of ``geometry`` and ``parameters`` (default: the P3-DX).

    ``base_link`` names the root link (the simulator's ``base_frame``, without prefix).
    """
    geometry = geometry or DifferentialDriveGeometry()
    parameters = parameters or P3dxPhysicalParameters()
    radius, half_track = geometry.wheel_radius_m, geometry.half_separation_m
    left_joint, right_joint = WHEEL_JOINTS
    joints = (
        Joint('chassis_joint', 'fixed', base_link, 'chassis', (0.0, 0.0, 0.0)),
        Joint(left_joint, 'continuous', base_link, 'left_wheel',
              (0.0, half_track, radius), (0.0, 1.0, 0.0)),
        Joint(right_joint, 'continuous', base_link, 'right_wheel',
              (0.0, -half_track, radius), (0.0, 1.0, 0.0)),
        Joint('caster_joint', 'fixed', base_link, 'caster',
              (-parameters.caster_offset_m, 0.0, CASTER_RADIUS_M)),
    )
    mass = parameters.mass_kg
    length, width, height = (parameters.chassis_length_m, parameters.chassis_width_m,
                             CHASSIS_HEIGHT_M)
    spin = parameters.wheel_inertia_kg_m2
    wheel = Inertial(0.0, (0.0, 0.0, 0.0), spin / 2.0, spin, spin / 2.0)
    inertials = {
        'chassis': Inertial(mass, (0.0, 0.0, CHASSIS_CLEARANCE_M + height / 2.0),
                            mass * (width ** 2 + height ** 2) / 12.0,
                            mass * (length ** 2 + height ** 2) / 12.0,
                            parameters.yaw_inertia_kg_m2),
        'left_wheel': wheel,
        'right_wheel': wheel,
    }
    return P3dxModel(base_link, joints, inertials, geometry, parameters)


def _numbers(values):
    return ' '.join(repr(float(value)) for value in values)


def _visual_and_collision(visual_xml, collision_xml=None, xyz=(0.0, 0.0, 0.0),
                          rpy=(0.0, 0.0, 0.0), material=None):
    origin = f'<origin xyz="{_numbers(xyz)}" rpy="{_numbers(rpy)}"/>'
    colour = f'\n      <material name="{material}"/>' if material else ''
    return (f'    <visual>\n      {origin}\n      <geometry>{visual_xml}</geometry>{colour}\n'
            f'    </visual>\n'
            f'    <collision>\n      {origin}\n      <geometry>{collision_xml or visual_xml}'
            f'</geometry>\n    </collision>\n')


def _inertial_xml(inertial):
    return (f'    <inertial>\n      <origin xyz="{_numbers(inertial.xyz)}" rpy="0.0 0.0 0.0"/>\n'
            f'      <mass value="{float(inertial.mass_kg)!r}"/>\n'
            f'      <inertia ixx="{float(inertial.ixx)!r}" ixy="0.0" ixz="0.0" '
            f'iyy="{float(inertial.iyy)!r}" iyz="0.0" izz="{float(inertial.izz)!r}"/>\n'
            f'    </inertial>\n')


def p3dx_urdf(geometry=None, parameters=None, base_link=DEFAULT_BASE_LINK):
    """Return the URDF text (a str) of the P3-DX with these parameters; see the module doc."""
    model = p3dx_model(geometry, parameters, base_link)
    geometry, parameters = model.geometry, model.parameters
    radius = geometry.wheel_radius_m
    length, width = parameters.chassis_length_m, parameters.chassis_width_m
    footprint = _numbers((length, width, CHASSIS_HEIGHT_M))
    # The drawn body is the part between the tyres, so that rviz2 shows the wheels; the
    # collision box is the whole footprint that the physics' inertia is computed for.
    body_width = max(TYRE_GAP_M, min(
        width, geometry.wheel_separation_m - TYRE_WIDTH_M - 2.0 * TYRE_GAP_M))
    body = _numbers((length, body_width, CHASSIS_HEIGHT_M))
    tyre = f'<cylinder radius="{float(radius)!r}" length="{TYRE_WIDTH_M!r}"/>'
    # A URDF cylinder's axis is its z: turned about x by pi/2 it lies along the axle (y).
    axle_rpy = (math.pi / 2.0, 0.0, 0.0)
    bodies = {
        'chassis': _visual_and_collision(
            f'<box size="{body}"/>', f'<box size="{footprint}"/>',
            (0.0, 0.0, CHASSIS_CLEARANCE_M + CHASSIS_HEIGHT_M / 2.0), material='red'),
        'left_wheel': _visual_and_collision(tyre, rpy=axle_rpy, material='black'),
        'right_wheel': _visual_and_collision(tyre, rpy=axle_rpy, material='black'),
        'caster': _visual_and_collision(f'<sphere radius="{CASTER_RADIUS_M!r}"/>',
                                        material='black'),
    }
    lines = ['<?xml version="1.0"?>',
             '<!-- Generated by p3dx_sim.physics.robot_description from the default parameters of '
             'the simulator: do not edit. -->',
             f'<robot name={quoteattr(ROBOT_NAME)}>',
             '  <material name="red"><color rgba="0.7 0.1 0.1 1.0"/></material>',
             '  <material name="black"><color rgba="0.1 0.1 0.1 1.0"/></material>',
             f'  <link name={quoteattr(model.base_link)}/>']
    for joint in model.joints:
        body = bodies[joint.child]
        inertial = model.inertials.get(joint.child)
        lines.append(f'  <link name={quoteattr(joint.child)}>\n{body}'
                     f'{_inertial_xml(inertial) if inertial else ""}  </link>')
        axis = f'\n    <axis xyz="{_numbers(joint.axis)}"/>' if joint.axis else ''
        lines.append(f'  <joint name={quoteattr(joint.name)} type="{joint.kind}">\n'
                     f'    <parent link={quoteattr(joint.parent)}/>\n'
                     f'    <child link={quoteattr(joint.child)}/>\n'
                     f'    <origin xyz="{_numbers(joint.xyz)}" rpy="0.0 0.0 0.0"/>{axis}\n'
                     f'  </joint>')
    lines.append('</robot>')
    return '\n'.join(lines) + '\n'


def main():
    """Print the URDF of the default P3-DX (the text of the package's urdf/p3dx.urdf)."""
    sys.stdout.write(p3dx_urdf())
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
