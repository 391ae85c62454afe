"""
The ``p3dx_sim`` node's start-up parameters: declared, checked, turned into the physics' figures.

``declare_simulator_parameters(node)`` declares them all on the simulator node (ranges and
descriptions: docs/reference.md) and sets what they say as the node's attributes: its
``identity`` (``sim_id``, start), ``geometry``, ``initial_pose``, ``step_size_s``,
``publish_rate_hz`` and ``steps_per_publish``, ``real_time_factor``, ``cmd_timeout_s``,
``autostart``, ``wait_for_clients``, ``lockstep_timeout_s``, ``cmd_vel_stamped``,
``vrep_compat``, ``motor_model`` and ``physical_parameters``. A value no simulator can run
with raises InputError naming the parameter. ``LIVE_PARAMETERS`` may change while it runs.
"""

import math

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.ros.lockstep import DEFAULT_TIMEOUT_S as DEFAULT_LOCKSTEP_TIMEOUT_S
from p3dx_kinematics.ros.parameters import declare_geometry_parameters, declare_parameter
from p3dx_sim.physics.motor_models import DEFAULT_MOTOR_MODEL, MOTOR_MODELS, physical_parameters
from p3dx_sim.physics.pymunk_model import DEFAULT_STEP_SIZE_S, RAMP_FIELDS
from p3dx_sim.ros.clock_guard import simulator_identity

LIVE_PARAMETERS = ('real_time_factor', 'cmd_timeout')


# The physical parameters a user may set: ROS name, P3dxPhysicalParameters field,
# description, range. Their defaults come from the motor_model preset; a ramp of 0 is none.
MOTOR_PARAMETERS = (
    ('mass', 'mass_kg', 'Robot mass [kg]', (0.1, 1000.0)),
    ('max_acceleration', 'max_acceleration_m_s2',
     'Acceleration at the motor torque limit [m/s^2] (sizes the torque limit)', (0.01, 100.0)),
    ('friction_coefficient', 'friction_coefficient', 'Tyre-floor friction coefficient mu',
     (0.01, 5.0)),
    ('rolling_resistance', 'rolling_resistance', 'Rolling resistance coefficient of the tyres',
     (0.0, 1.0)),
    ('trans_accel', 'trans_accel_m_s2',
     'Firmware ramp of the translation set point while it grows [m/s^2]; 0 = no ramp',
     (0.0, 100.0)),
    ('trans_decel', 'trans_decel_m_s2',
     'Firmware ramp of the translation set point while it shrinks [m/s^2]; 0 = no ramp',
     (0.0, 100.0)),
    ('rot_accel', 'rot_accel_rad_s2',
     'Firmware ramp of the rotation set point while it grows [rad/s^2]; 0 = no ramp',
     (0.0, 1000.0)),
    ('rot_decel', 'rot_decel_rad_s2',
     'Firmware ramp of the rotation set point while it shrinks [rad/s^2]; 0 = no ramp',
     (0.0, 1000.0)),
)


def ramp_parameter(value):
    """Return a physical figure as a ROS parameter value: no ramp (inf) is 0.0."""
    return 0.0 if math.isinf(value) else float(value)


def declare_simulator_parameters(node):
    """Declare the simulator's parameters on ``node`` and set its attributes (see above)."""
    sim_id = declare_parameter(
        node, 'sim_id', '',
        'Identity of this simulator, said on p3dx_sim/config; the clients of a launch '
        'given the same sim_id work with this simulator only. Empty: a random one',
        read_only=True).strip()
    node.identity = simulator_identity(sim_id)
    node.geometry = declare_geometry_parameters(node)
    pose = declare_parameter(node, 'initial_pose', [0.0, 0.0, 0.0],
                             'Pose [x m, y m, theta rad] in odom at start and after reset',
                             read_only=True)
    node.step_size_s = declare_parameter(node, 'step_size', DEFAULT_STEP_SIZE_S,
                                         'Physics step [s of sim time]',
                                         value_range=(1e-4, 0.05), read_only=True)
    node.publish_rate_hz = declare_parameter(node, 'publish_rate', 50.0,
                                             'odom/joint_states rate [Hz of sim time]',
                                             value_range=(0.1, 1000.0), read_only=True)
    node.real_time_factor = declare_parameter(
        node, 'real_time_factor', 1.0, 'Sim seconds per wall second; 0 = as fast as possible',
        value_range=(0.0, 1000.0))
    node.cmd_timeout_s = declare_parameter(
        node, 'cmd_timeout', 0.5, 'Zero the wheels after this long without a command '
        '[s of sim time] from an unsynchronised source (cmd_vel, wheel_cmd); a lockstep '
        "client's command holds until its next answer; 0 disables",
        value_range=(0.0, 3600.0))
    node.autostart = declare_parameter(node, 'autostart', True,
                                       'Start running at once (else wait paused for start)',
                                       read_only=True)
    node.wait_for_clients = declare_parameter(
        node, 'wait_for_clients', 0,
        'With autostart: stay paused at time 0 until this many lockstep clients have '
        'joined (e.g. 2 for path_plotter and a scenario node); 0 runs at once', read_only=True)
    if node.wait_for_clients < 0:
        raise InputError(f'parameter wait_for_clients must be >= 0, got '
                         f'{node.wait_for_clients}')
    node.lockstep_timeout_s = declare_parameter(
        node, 'lockstep_timeout', DEFAULT_LOCKSTEP_TIMEOUT_S,
        'Wall-clock wait [s] for the answer of a lockstep client before it is dropped',
        value_range=(0.01, 3600.0), read_only=True)
    node.cmd_vel_stamped = declare_parameter(
        node, 'cmd_vel_stamped', False,
        'Take cmd_vel as geometry_msgs/TwistStamped (as diff_drive_controller in Jazzy; '
        'teleop_keyboard and teleop_twist_keyboard: stamped:=true) instead of Twist',
        read_only=True)
    node.vrep_compat = declare_parameter(
        node, 'vrep_compat', False,
        'Also /pioneerPosition, /simulationTime and /motorsVel (the V-REP scene)',
        read_only=True)
    node.motor_model = declare_parameter(
        node, 'motor_model', DEFAULT_MOTOR_MODEL,
        f'Motor preset, one of {", ".join(MOTOR_MODELS)}: the default of the motor and '
        'ramp parameters below (see docs/simulator.md)', read_only=True)
    preset = physical_parameters(node.motor_model)
    figures = {}
    for name, field, description, value_range in MOTOR_PARAMETERS:
        value = declare_parameter(node, name, ramp_parameter(getattr(preset, field)),
                                  description, value_range=value_range, read_only=True)
        figures[field] = float(value) if field not in RAMP_FIELDS or value > 0.0 \
            else math.inf
    if len(pose) != 3 or not all(math.isfinite(value) for value in pose):
        raise InputError(f'parameter initial_pose must be three finite numbers '
                         f'[x, y, theta], got {list(pose)!r}')
    node.initial_pose = [float(value) for value in pose]
    steps = round(1.0 / (node.publish_rate_hz * node.step_size_s))
    if steps < 1 or abs(steps * node.step_size_s * node.publish_rate_hz - 1.0) > 1e-6:
        raise InputError(
            f'parameter publish_rate: 1/publish_rate must be a whole number of steps of '
            f'step_size {node.step_size_s} s, got publish_rate {node.publish_rate_hz} Hz')
    node.steps_per_publish = int(steps)
    node.physical_parameters = physical_parameters(node.motor_model, **figures)
