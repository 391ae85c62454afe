"""Small synthetic run folders for the report and compare tests (no simulator needed)."""

import json
import math

from PIL import Image

COLUMNS = ('t_s', 'sim_x_m', 'sim_y_m', 'sim_theta_rad', 'exact_x_m', 'exact_y_m',
           'exact_theta_rad', 'position_error_m', 'distance_to_goal_m')

SIMULATOR = {'motor_model': 'vrep', 'step_size_s': 0.02, 'publish_rate_hz': 50.0,
             'wheel_radius_m': 0.0975, 'wheel_separation_m': 0.33,
             'max_wheel_speed_rad_s': 12.3,
             'physical_parameters': {'mass_kg': 9.0, 'friction_coefficient': 0.8}}

LIMITS = {'max_linear_speed_m_s': 1.2, 'max_angular_speed_rad_s': 2.0,
          'max_wheel_speed_rad_s': 12.3, 'wheel_radius_m': 0.0975, 'wheel_separation_m': 0.33,
          'position_tolerance_m': 0.05, 'heading_tolerance_rad': 0.0349, 'turn_gain_1_s': 2.0,
          'allow_reverse': True, 'control_rate_hz': 50.0, 'timeout_s': 600.0}


def write_png(path, size=(320, 200)):
    """Write a plain PNG of ``size`` pixels (a stand-in for a run's figure)."""
    Image.new('RGB', size, (200, 220, 240)).save(path)


def write_run(folder, scenario, metrics, samples=11, goal=None, offset_m=0.0):
    """
    Write a run folder of ``samples`` samples along y = 0 from x = 0 to 1 m in 1 s.

    The simulated robot runs ``offset_m`` beside the exact one (so the position error is
    that constant), the distance to the goal is measured from the simulated robot.
    """
    folder.mkdir(parents=True, exist_ok=True)
    lines = [','.join(COLUMNS)]
    for index in range(samples):
        t = index / (samples - 1)
        x = t
        distance = math.nan if goal is None else math.hypot(goal[0] - x, goal[1] - offset_m)
        row = (t, x, offset_m, 0.0, x, 0.0, 0.0, offset_m, distance)
        lines.append(','.join(str(v) for v in row))
    (folder / f'{scenario}_trajectory.csv').write_text('\n'.join(lines) + '\n')
    document = {'scenario': scenario, 'simulator': SIMULATOR, 'sim_duration_s': 1.0,
                'outcome': 'completed', 'final_position_error_m': offset_m, **metrics}
    if goal is not None:
        document['goal'] = list(goal)
    (folder / f'{scenario}_metrics.json').write_text(json.dumps(document))
    write_png(folder / f'{scenario}_trajectory.png')
    write_png(folder / f'{scenario}_error.png', (300, 150))
    return folder


def go_to_pose_run(folder, k_rho=1.5, k_alpha=7.25, k_beta=-2.5, **extra):
    """Write a go_to_pose run folder with these gains and the default limits."""
    return write_run(folder, 'go_to_pose',
                     {'k_rho': k_rho, 'k_alpha': k_alpha, 'k_beta': k_beta, 'limits': LIMITS,
                      'goal_reached': True, 'time_to_goal_s': 1.0,
                      'final_distance_to_goal_m': 0.04, **extra},
                     goal=(1.0, 0.0, 0.0), offset_m=0.01)


def profile_run(folder, **extra):
    """Write a profile run folder driven by two profile lines."""
    segments = [{'line': 2, 'right_rad_s': 7.0, 'left_rad_s': 0.0, 'duration_s': 8.0},
                {'line': 3, 'right_rad_s': 2.0, 'left_rad_s': 2.0, 'duration_s': 10.0}]
    return write_run(folder, 'profile', {'profile_file': 'two_lines.txt', 'segments': 2,
                                         'profile_duration_s': 18.0,
                                         'profile_segments': segments, **extra},
                     offset_m=0.02)


TELEOP_EVENTS = [{'t_s': 0.1, 'label': 'key w: forward'},
                 {'t_s': 0.5, 'label': 'speed 0.60 m/s, turning 1.20 rad/s'},
                 {'t_s': 0.9, 'label': 'key released: stopped'}]


def teleop_run(folder, **extra):
    """Write a teleop run folder: driven at 0.5 m/s, set to 0.6 m/s, ended by its driver."""
    return write_run(folder, 'teleop', {'speed_m_s': 0.6, 'initial_speed_m_s': 0.5,
                                        'min_speed_m_s': 0.5, 'max_speed_m_s': 0.6,
                                        'turn_radius_m': 0.5, 'key_timeout_s': 0.6,
                                        'repeat_timeout_s': 0.2, 'events': TELEOP_EVENTS,
                                        'outcome': 'ended_by_user',
                                        'ended_by_user': 'the driver quit teleop_keyboard',
                                        **extra})
