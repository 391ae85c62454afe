"""
Declared parameters: descriptions, ranges, whole numbers for decimals, misspellings warned.

A parameter a node reads once, at start, is declared ``read_only``: ``ros2 param describe``
shows it, and rclpy refuses every later set with "Trying to set a read-only parameter".
"""

import copy

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.kinematics.robot_geometry import DifferentialDriveGeometry, \
    P3DX_MAX_WHEEL_SPEED_RAD_S, P3DX_WHEEL_RADIUS_M, P3DX_WHEEL_SEPARATION_M
from p3dx_kinematics.ros.parameter_names import undeclared_message, undeclared_names
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.parameter import Parameter


def declare_parameter(node, name, default, description, *, value_range=None, read_only=False,
                      dynamic_typing=False):
    """
    Declare a parameter with a description and, for numbers, an inclusive range.

    Returns the parameter's value; a value of the wrong type or out of range raises
    InputError naming the parameter.

    ``value_range`` is ``(low, high)``; it is shown by ``ros2 param describe`` and enforced
    by rclpy on every later set. A float parameter given a whole number on the command
    line (``-p speed:=1``, which rcl reads as an integer) takes it as that float, and so
    does a later ``ros2 param set NODE speed 1``.
    """
    descriptor = ParameterDescriptor(description=description, read_only=read_only,
                                     dynamic_typing=dynamic_typing)
    if value_range is not None:
        low, high = value_range
        descriptor.floating_point_range = [
            FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
    if isinstance(default, float):
        _integer_override_as_float(node, name)
        _accept_whole_numbers_at_runtime(node)
    try:
        return node.declare_parameter(name, default, descriptor).value
    except InvalidParameterTypeException as error:
        raise InputError(f'parameter {name}: wrong type ({error}); expected a '
                         f'{type(default).__name__} such as {default!r}') from None
    except InvalidParameterValueException as error:
        raise InputError(f'parameter {name}: {error}') from None


def _integer_override_as_float(node, name):
    # rclpy keeps the command-line overrides in Node._parameter_overrides (Humble to
    # Rolling) and offers no public way to retype one before it is declared.
    overrides = getattr(node, '_parameter_overrides', None)
    override = overrides.get(name) if isinstance(overrides, dict) else None
    if override is not None and override.type_ == Parameter.Type.INTEGER:
        overrides[name] = Parameter(name, Parameter.Type.DOUBLE, float(override.value))


def _accept_whole_numbers_at_runtime(node):
    # rclpy checks a set against the declared type after the pre-set callbacks, which may
    # replace the parameters being set: an INTEGER for a DOUBLE parameter becomes a DOUBLE.
    if getattr(node, '_p3dx_whole_numbers_accepted', False):
        return
    node._p3dx_whole_numbers_accepted = True
    node.add_pre_set_parameters_callback(lambda parameters: [
        _integer_as_float(node, parameter) for parameter in parameters])


def _integer_as_float(node, parameter):
    if parameter.type_ == Parameter.Type.INTEGER and node.has_parameter(parameter.name) \
            and node.get_parameter(parameter.name).type_ == Parameter.Type.DOUBLE:
        return Parameter(parameter.name, Parameter.Type.DOUBLE, float(parameter.value))
    return parameter


def ros_argument_parameters(node):
    """
    Return ``{name: Parameter}`` given to ``node`` on the command line or in params files.

    That is ``-p name:=value`` and ``--params-file`` entries that match the node, without
    the overrides of the node's constructor (which rclpy merges into them).
    """
    with node.handle:
        return node.handle.get_parameters(Parameter)


def declared_parameter_names(node):
    """Return the names of every parameter ``node`` has declared."""
    return set(node.list_parameters([], 0).names)


def warn_undeclared_parameters(node):
    """
    Warn once per parameter given to ``node`` (``-p``, params file) that it does not declare.

    rclpy ignores such parameters silently, so a misspelt ``-p wheel_radiu:=0.1`` would run
    with the default value; the warning names the closest declared parameter. Returns the
    list of ``(name, closest)`` warned about.
    """
    unknown = undeclared_names(ros_argument_parameters(node), declared_parameter_names(node))
    for name, closest in unknown:
        node.get_logger().warning(
            undeclared_message(name, closest, node.get_fully_qualified_name()))
    return unknown


GEOMETRY_PARAMETERS = (
    ('wheel_radius', P3DX_WHEEL_RADIUS_M, 'wheel radius r [m]', (0.001, 1.0)),
    ('wheel_separation', P3DX_WHEEL_SEPARATION_M,
     'distance 2l between the wheel contact points [m]', (0.001, 5.0)),
    ('max_wheel_speed', P3DX_MAX_WHEEL_SPEED_RAD_S, 'limit of each wheel speed [rad/s]',
     (0.001, 1000.0)),
)
"""``(name, default, description, range)`` of the robot's geometry, the P3-DX by default."""


def declare_geometry_parameters(node):
    """
    Declare ``wheel_radius``, ``wheel_separation`` and ``max_wheel_speed``, read once.

    Every node that models the robot (the simulator, go_to_pose, profile_follower) declares
    them here, with one range each. Returns the DifferentialDriveGeometry they give.
    """
    values = [declare_parameter(node, name, default, description, value_range=value_range,
                                read_only=True)
              for name, default, description, value_range in GEOMETRY_PARAMETERS]
    return DifferentialDriveGeometry(*(float(value) for value in values))


def make_read_only(node, name):
    """
    Make the declared parameter ``name`` read-only from now on.

    For a parameter rclpy declares itself (``use_sim_time``) that a node reads once.
    """
    # describe_parameter returns the node's own descriptor: change a copy, not it.
    descriptor = copy.deepcopy(node.describe_parameter(name))
    descriptor.read_only = True
    node.set_descriptor(name, descriptor)
