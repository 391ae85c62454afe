"""
Print how far the simulated P3-DX and the seed's Euler model stray from the exact model.

Run from the repository root: ``.venv/bin/python bench/bench_profile_error.py [--ros]``.

1. The physics core (``p3dx_sim.physics.pymunk_model.P3dxPhysics``, no ROS, the simulator's default
   motor model; ``bench_motors.py`` compares the models) driven by each shipped
   profile, against the closed-form pose of the kinematic model
   (``CommandHistory``): final and max position error, final heading error. The wheel
   set points switch at the nominal times, then 20 ms and 40 ms late (one and two odom
   periods at 50 Hz, the most a command can lag through the ROS callback loop).
2. The seed's "posicion exacta": an Euler step xi += R(theta)^-1 xi_dot_R dt at every
   callback, at 10, 20 and 50 Hz, with regular and jittered callback times, and with the
   seed's fixed ``pasoDeSimulacion`` in place of the measured dt; against the exact pose
   at the same instants. The closed form queried at the same instants is the reference.
3. With ``--ros``: the real thing in one process, simulator at real_time_factor 0 and
   profile_follower, recording ``odom`` against ``ideal_odom`` by stamp (a few seconds),
   at odom publish rates of 1, 10 and 50 Hz (the lockstep sample period: a command holds
   from the sample it answers to the next), for Table 1 and for Table 1 with durations
   that are not whole seconds (``OFF_GRID_PROFILE``), whose switches fall between samples.
"""

import math
import os
from pathlib import Path
import random
import sys
import tempfile

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
from p3dx_kinematics.control.profiles import load_profile  # noqa: E402
from p3dx_kinematics.kinematics.angles import wrap_angle  # noqa: E402
from p3dx_kinematics.kinematics.command_history import CommandHistory  # noqa: E402
from p3dx_kinematics.kinematics.se2 import inverse_rotation_matrix  # noqa: E402
from p3dx_kinematics.kinematics.wheel_model import DifferentialDriveKinematics  # noqa: E402

PROFILES = ('taller2_profile.txt', 'square_profile.txt', 'figure_eight_profile.txt',
            'reverse_manoeuvre_profile.txt')
SETTLE_S = 1.0
OFF_GRID_PROFILE = '4\n7 0 8.14\n2 1 10.26\n6 2 9.92\n-4 -2 10.18\n'
"""Table 1's speeds for 8.14, 10.26, 9.92 and 10.18 s: switches at 8.14, 18.40, 28.32 and
38.50 s, between the samples of a 1 Hz odom, two of them between those of a 10 Hz one."""
PUBLISH_RATES_HZ = (1.0, 10.0, 50.0)


def exact_history(profile, kinematics, start_pose=(0.0, 0.0, 0.0), start_time_s=0.0):
    """Return the CommandHistory of ``profile`` started at ``start_time_s``."""
    return profile.schedule_on(CommandHistory(start_pose, start_time_s, kinematics),
                               start_time_s)


def physics_errors(profile, delay_s=0.0):
    """Drive the physics core through ``profile``; return (final, max, heading) errors."""
    from p3dx_sim.physics.motor_models import DEFAULT_MOTOR_MODEL, physical_parameters
    from p3dx_sim.physics.pymunk_model import P3dxPhysics
    physics = P3dxPhysics(parameters=physical_parameters(DEFAULT_MOTOR_MODEL))
    history = exact_history(profile, DifferentialDriveKinematics(physics.geometry))
    switches = profile.switch_times(0.0)
    commands = [(s.left_rad_s, s.right_rad_s) for s in profile] + [(0.0, 0.0)]
    end_s = switches[-1] + SETTLE_S
    h = physics.step_size_s
    pending = 0
    max_error = 0.0
    for step in range(int(round(end_s / h))):
        now = step * h
        while pending < len(commands) and now + 1e-9 >= switches[pending] + delay_s:
            physics.set_wheel_targets(*commands[pending])
            pending += 1
        physics.step()
        error = np.hypot(*(physics.pose[:2] - history.pose_at(physics.time_s)[:2]))
        max_error = max(max_error, error)
    exact = history.pose_at(physics.time_s)
    final = float(np.hypot(*(physics.pose[:2] - exact[:2])))
    heading = abs(wrap_angle(physics.pose[2] - exact[2]))
    return final, max_error, heading


def callback_times(end_s, rate_hz, jitter, rng, drop_probability=0.0):
    """Return the instants [s] of callbacks at ``rate_hz``, jittered, some dropped."""
    period = 1.0 / rate_hz
    times = []
    for k in range(1, int(end_s * rate_hz) + 1):
        if drop_probability and rng.random() < drop_probability:
            continue
        times.append(min(end_s, max(0.0, k * period + rng.uniform(-jitter, jitter) * period)))
    return sorted(times)


def euler_errors(profile, kinematics, times, fixed_step_s=None):
    """
    Integrate the seed's way at ``times``; return (final, max) position error [m].

    At each callback the command in force is applied over the time since the previous
    callback (``fixed_step_s`` replaces that measured dt, as the seed's
    ``pasoDeSimulacion`` did), with the heading frozen at the previous pose.
    """
    history = exact_history(profile, kinematics)
    pose = np.zeros(3)
    previous = 0.0
    max_error = 0.0
    for now in times:
        dt = fixed_step_s if fixed_step_s is not None else now - previous
        wheels = profile.wheel_speeds_at(now)
        pose = pose + inverse_rotation_matrix(pose[2]) @ kinematics.body_velocity(wheels) * dt
        previous = now
        max_error = max(max_error, float(np.hypot(*(pose[:2] - history.pose_at(now)[:2]))))
    final = float(np.hypot(*(pose[:2] - history.pose_at(times[-1])[:2])))
    return final, max_error


def closed_form_errors(profile, kinematics, times):
    """Return the largest difference [m] of the closed form at ``times`` from a fresh one."""
    reference = exact_history(profile, kinematics)
    history = CommandHistory((0.0, 0.0, 0.0), 0.0, kinematics)
    worst = 0.0
    switches = profile.switch_times(0.0)
    fed = 0
    for now in times:
        # Feed each command, as a node would, once its switch time has passed.
        while fed < len(switches) and switches[fed] <= now:
            history.set_wheel_speeds(switches[fed], profile.wheel_speeds_at(switches[fed]))
            fed += 1
        worst = max(worst, float(np.hypot(*(history.pose_at(now)[:2]
                                            - reference.pose_at(now)[:2]))))
    return worst


def ros_errors(profile_name, publish_rate_hz):
    """Run simulator + profile_follower in one process; return the odom/ideal_odom errors."""
    from nav_msgs.msg import Odometry
    from p3dx_kinematics.ros.messages import pose_from_odometry, stamp_to_seconds
    from p3dx_kinematics.nodes.profile_follower import ProfileFollowerNode
    from p3dx_sim.ros.simulator_node import SimulatorNode
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    context = rclpy.Context()
    rclpy.init(context=context)
    sim_poses, ideal_poses = {}, {}
    try:
        sim = SimulatorNode(context=context, parameter_overrides=[
            Parameter('real_time_factor', value=0.0), Parameter('wait_for_clients', value=1),
            Parameter('publish_rate', value=float(publish_rate_hz))])
        follower = ProfileFollowerNode(context=context, parameter_overrides=[
            Parameter('use_sim_time', value=True), Parameter('profile', value=profile_name)])
        recorder = Node('bench_recorder', context=context)
        qos = QoSProfile(depth=500, reliability=ReliabilityPolicy.BEST_EFFORT)
        recorder.create_subscription(Odometry, 'odom', lambda m: sim_poses.__setitem__(
            stamp_to_seconds(m.header.stamp), pose_from_odometry(m)), qos)
        recorder.create_subscription(Odometry, 'ideal_odom', lambda m: ideal_poses.__setitem__(
            stamp_to_seconds(m.header.stamp), pose_from_odometry(m)), qos)
        executor = SingleThreadedExecutor(context=context)
        for node in (sim, follower, recorder):
            executor.add_node(node)
        while not follower.finished.done():
            executor.spin_once(timeout_sec=0.1)
        for _ in range(50):
            executor.spin_once(timeout_sec=0.01)
        delay = max(actual - nominal for _, nominal, actual in follower.segment_starts)
        executor.shutdown()
        for node in (sim, follower, recorder):
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    stamps = sorted(set(sim_poses) & set(ideal_poses))
    errors = [math.hypot(sim_poses[t][0] - ideal_poses[t][0], sim_poses[t][1] - ideal_poses[t][1])
              for t in stamps]
    heading = abs(wrap_angle(sim_poses[stamps[-1]][2] - ideal_poses[stamps[-1]][2]))
    return errors[-1], max(errors), heading, delay, len(stamps)


def main(argv):
    """Print the tables."""
    kinematics = DifferentialDriveKinematics()
    try:
        from p3dx_sim.physics.pymunk_model import DEFAULT_STEP_SIZE_S
        step = f'step {DEFAULT_STEP_SIZE_S * 1e3:g} ms'
    except ImportError:
        step = 'missing'
    print(f'1. Physics core (pymunk, {step}) against the exact model, settle {SETTLE_S:g} s')
    print(f'{"profile":32s} {"delay":>6s} {"final [m]":>10s} {"max [m]":>10s} '
          f'{"heading [rad]":>14s}')
    try:
        for name in PROFILES:
            profile = load_profile(name)
            for delay_s in ((0.0, 0.02, 0.04) if name == PROFILES[0] else (0.0,)):
                final, worst, heading = physics_errors(profile, delay_s)
                print(f'{name:32s} {delay_s * 1e3:4.0f}ms {final:10.4f} {worst:10.4f} '
                      f'{heading:14.4f}')
    except ImportError:
        print('p3dx_sim.physics.pymunk_model is not available: section 1 skipped')

    profile = load_profile(PROFILES[0])
    end_s = profile.total_duration_s
    rng = random.Random(2019)
    print('\n2. Table 1: integrating at callback times against the exact pose')
    print(f'{"method":50s} {"final [m]":>10s} {"max [m]":>10s}')
    for rate_hz in (10.0, 20.0, 50.0):
        regular = callback_times(end_s, rate_hz, 0.0, rng)
        jittered = callback_times(end_s, rate_hz, 0.4, rng)
        dropped = callback_times(end_s, rate_hz, 0.4, rng, drop_probability=0.05)
        rows = [
            (f'Euler, {rate_hz:g} Hz, measured dt', euler_errors(profile, kinematics, regular)),
            (f'Euler, {rate_hz:g} Hz +-40% jitter, measured dt',
             euler_errors(profile, kinematics, jittered)),
            (f'Euler, {rate_hz:g} Hz jitter, 5% dropped, fixed dt (seed)',
             euler_errors(profile, kinematics, dropped, fixed_step_s=1.0 / rate_hz)),
        ]
        for label, (final, worst) in rows:
            print(f'{label:50s} {final:10.4f} {worst:10.4f}')
        worst = closed_form_errors(profile, kinematics, dropped)
        print(f'{"closed form (CommandHistory), same jittered times":50s} {worst:10.1e} '
              f'{worst:10.1e}')

    if '--ros' in argv:
        print('\n3. In-process ROS: simulator (real_time_factor 0) + profile_follower')
        print(f'{"profile":10s} {"publish_rate":>12s} {"final [m]":>10s} {"max [m]":>10s} '
              f'{"heading [rad]":>14s} {"max switch delay [s]":>21s} {"samples":>8s}')
        with tempfile.TemporaryDirectory() as folder:
            off_grid = Path(folder) / 'off_grid_profile.txt'
            off_grid.write_text(OFF_GRID_PROFILE)
            for label, name in (('Table 1', PROFILES[0]), ('off-grid', str(off_grid))):
                for rate_hz in PUBLISH_RATES_HZ:
                    final, worst, heading, delay, samples = ros_errors(name, rate_hz)
                    print(f'{label:10s} {rate_hz:10g}Hz {final:10.4f} {worst:10.4f} '
                          f'{heading:14.4f} {delay:21.4f} {samples:8d}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
