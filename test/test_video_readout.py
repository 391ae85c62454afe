"""
The video's numbers, for a run that does not start at t = 0 (a run after a reset).

The readout under the legend shows the time since the run's start and the sample of that
time, changing five times a second of sim time; the last frame shows the end of the run.
Every expected line is written out from the run's own formula, not read from the code.
"""

import json
import math

from optional_imports import imageio_ffmpeg
from p3dx_kinematics.handin import video, video_frames
from p3dx_kinematics.runs.run_folder import load_run
import pytest

START_S = 5.0
DURATION_S = 2.98  # off the readout's 0.2 s grid: the end is its own number
HEADER = ('t_s,sim_x_m,sim_y_m,sim_theta_rad,exact_x_m,exact_y_m,exact_theta_rad,'
          'sim_v_m_s,sim_omega_rad_s,position_error_m\n')
SMALL = (640, 360)


def robot(t):
    """Return the pose [x, y, theta] and twist (v, omega) of the robot at sim time ``t``."""
    s = t - START_S
    return (s, 0.5 * s, 0.1 * s), (1.25 * s, 0.1)


def late_run(folder):
    """Write a go_to_pose run from 5.00 s to 7.98 s at 50 Hz; the exact model 3 cm behind."""
    folder.mkdir()
    rows = []
    for k in range(int(round(DURATION_S * 50)) + 1):
        t = START_S + k / 50.0
        (x, y, theta), (v, omega) = robot(t)
        rows.append(f'{t},{x},{y},{theta},{x - 0.03},{y},{theta},{v},{omega},0.03\n')
    (folder / 'go_to_pose_trajectory.csv').write_text(HEADER + ''.join(rows))
    (folder / 'go_to_pose_metrics.json').write_text(json.dumps({
        'scenario': 'go_to_pose', 'simulator': {'motor_model': 'vrep'},
        'goal': [4.0, 2.0, 0.0], 'events': [{'t_s': START_S, 'label': 'approach'}]}))
    return folder


def readout(t):
    """Return the readout's lines for the sample at ``t``, shown as ``t - START_S`` s."""
    (x, y, theta), (v, omega) = robot(t)
    return '\n'.join([f'{t - START_S:.2f}', f'{x:+.2f}, {y:+.2f}',
                      f'{math.degrees(theta):+.1f}', f'{v:+.3f}', f'{omega:+.3f}',
                      f'{math.hypot(4.0 - x, 2.0 - y):.3f}', '0.030'])


@pytest.fixture
def frames(tmp_path):
    return video_frames.ReplayFrames(load_run(late_run(tmp_path / 'run')), SMALL)


@pytest.mark.parametrize('time_s, shown_s', [
    (5.00, 5.00),   # the run's first frame shows time 0.00
    (5.35, 5.20),   # between two changes: the numbers of the last 0.2 s mark of the run
    (6.399, 6.20),
    (6.40, 6.40),
    (7.95, 7.80),
])
def test_the_readout_counts_from_the_run_start_in_steps_of_a_fifth_of_a_second(
        frames, time_s, shown_s):
    frames.frame_rgba(time_s)
    assert frames.values_text.get_text() == readout(shown_s)


def test_the_last_frame_reads_the_end_of_the_run_off_the_grid(frames):
    frames.frame_rgba(START_S + DURATION_S)
    assert frames.values_text.get_text() == readout(START_S + DURATION_S)
    assert frames.values_text.get_text().splitlines()[0] == '2.98'


def test_the_time_label_gives_the_run_duration_not_its_end_time(frames):
    # The units column beside the numbers: its first line is the time's.
    columns = [text.get_text() for text in frames.figure.texts]
    assert any(column.startswith('s of 2.98 s sim time') for column in columns), columns


def test_a_late_run_gives_the_frames_of_its_own_duration(tmp_path):
    """Frames at 5.00, 5.05, ... 7.95 s and the end 7.98 s, then the 2 s hold: 61 + 40."""
    result = video.render_run_folder(late_run(tmp_path / 'run'), size_px=SMALL)
    frames = list(imageio_ffmpeg().read_frames(str(result.path)))
    meta = frames[0]
    assert len(frames) - 1 == 61 + 40
    assert meta['duration'] == pytest.approx((61 + 40) / 20.0, abs=0.01)
