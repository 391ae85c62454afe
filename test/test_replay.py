"""p3dx_replay: a run folder into an MP4 of the expected length, size and codec, or refused."""

import json
import math

import numpy as np
from optional_imports import imageio_ffmpeg
from p3dx_kinematics.apps import p3dx_replay
from p3dx_kinematics.handin import video
from p3dx_kinematics.runs.saved_run import load_run
from PIL import Image
import pytest

HEADER = ('t_s,sim_x_m,sim_y_m,sim_theta_rad,exact_x_m,exact_y_m,exact_theta_rad,'
          'sim_v_m_s,sim_omega_rad_s\n')
EXACT_HEADER = 't_s,exact_x_m,exact_y_m,exact_theta_rad\n'
SMALL = (640, 360)


def straight_run(folder, duration_s=3.0, exact_only=False):
    """
    Write a run of ``duration_s`` at 50 Hz: the robot drives along x_I at 1 m/s from (0, 0).

    The exact model keeps 5 cm ahead; the goal is at (3, 0) heading +y.
    """
    folder.mkdir(parents=True)
    rows = []
    for i in range(int(round(duration_s * 50)) + 1):
        t = i / 50.0
        rows.append(f'{t},{t},0,0\n' if exact_only
                    else f'{t},{t},0,0,{t + 0.05},0,0,1.0,0.0\n')
    scenario = 'pose_calculator' if exact_only else 'go_to_pose'
    (folder / f'{scenario}_trajectory.csv').write_text(
        (EXACT_HEADER if exact_only else HEADER) + ''.join(rows))
    metrics = {'scenario': scenario, 'title': 'a straight test run',
               'exact_model': 'ideal twin', 'goal': [3.0, 0.0, math.pi / 2],
               'events': [{'t_s': 0.0, 'label': 'approach'}]}
    if not exact_only:
        metrics['simulator'] = {'motor_model': 'vrep'}
    (folder / f'{scenario}_metrics.json').write_text(json.dumps(metrics))
    return folder


def decoded_frames(path):
    """Return the frames of ``path`` as (H, W, 3) uint8 arrays, and the stream's meta."""
    reader = imageio_ffmpeg().read_frames(str(path))
    meta = next(reader)
    width, height = meta['size']
    frames = [np.frombuffer(data, np.uint8).reshape(height, width, 3) for data in reader]
    return frames, meta


def mean_colour(frame, column, row, radius=2):
    c, r = int(round(column)), int(round(row))
    return frame[r - radius:r + radius + 1, c - radius:c + radius + 1].reshape(-1, 3).mean(0)


def test_the_video_lasts_the_run_at_its_fps_in_h264_yuv420p(tmp_path):
    folder = straight_run(tmp_path / 'run')
    result = video.render_run_folder(folder, size_px=SMALL)
    assert result.path == folder / 'run.mp4'
    frames, meta = decoded_frames(result.path)
    # 3 s at 20 fps: frames at 0, 0.05, ... 3.0 s of sim time: 61 frames, 3.05 s; then the
    # last one held for 2 s, 40 more.
    assert len(frames) == 61 + 40
    # the same picture (to H.264's losses)
    assert np.abs(frames[60].astype(int) - frames[-1]).mean() < 2.0
    assert meta['codec'] == 'h264'
    assert meta['pix_fmt'].startswith('yuv420p')
    assert meta['size'] == (640, 360)
    assert meta['fps'] == 20.0
    assert meta['duration'] == pytest.approx(3.05 + 2.0, abs=0.01)


def test_speed_and_fps_set_the_number_of_frames(tmp_path):
    folder = straight_run(tmp_path / 'run')
    result = video.render_run_folder(folder, tmp_path / 'fast.mp4', fps=10, speed=2.0,
                                     size_px=(320, 180))
    frames, meta = decoded_frames(result.path)
    # 3 s of sim at 2 s per second of video, 10 fps: 16 frames (0, 0.2, ... 3.0 s of sim),
    # and 20 of the held end.
    assert len(frames) == 16 + 20
    assert meta['duration'] == pytest.approx(1.6 + 2.0, abs=0.01)
    assert meta['size'] == (320, 180)


def test_a_middle_frame_shows_the_robot_where_the_csv_says(tmp_path):
    folder = straight_run(tmp_path / 'run')
    result = video.render_run_folder(folder, size_px=SMALL)
    frames, _ = decoded_frames(result.path)
    layout = video.ReplayFrames(load_run(folder), SMALL)
    middle = frames[30]  # 1.5 s of sim time: the robot at (1.5, 0), facing +x
    here = mean_colour(middle, *layout.pixel_of(1.5, 0.0))
    blue, red = here[2], here[0]
    assert blue - red > 60, f'no robot (blue) at (1.5, 0) in the middle frame: {here}'
    # Where it will be at the end (3, 0), the middle frame shows no robot yet.
    later = mean_colour(middle, *layout.pixel_of(2.8, 0.0))
    assert later[2] - later[0] < 30, f'something blue at (2.8, 0) at 1.5 s: {later}'
    # And the last frame has it there.
    end = mean_colour(frames[-1], *layout.pixel_of(3.0, 0.0))
    assert end[2] - end[0] > 60


def test_a_run_of_the_exact_model_alone_draws_the_exact_robot(tmp_path):
    folder = straight_run(tmp_path / 'motions', exact_only=True)
    result = video.render_run_folder(folder, size_px=SMALL)
    frames, _ = decoded_frames(result.path)
    layout = video.ReplayFrames(load_run(folder), SMALL)
    here = mean_colour(frames[30], *layout.pixel_of(1.5, 0.0))
    # tab:orange (255, 127, 14): red well above blue.
    assert here[0] - here[2] > 60, f'no exact robot (orange) at (1.5, 0): {here}'
    assert 'exact model, no simulator' in video.video_title(load_run(folder))


def test_the_title_names_the_scenario_the_run_and_the_motor_model(tmp_path):
    run = load_run(straight_run(tmp_path / 'run'))
    assert video.video_title(run) == ('Go to pose (polar control law): replay of run run\n'
                                      'a straight test run, simulator motor model vrep')


def test_frame_times_end_on_the_last_sample():
    times = video.frame_times_s(10.0, 1.0, fps=4.0, speed=1.0)
    assert times.tolist() == [10.0, 10.25, 10.5, 10.75, 11.0]
    assert video.frame_times_s(0.0, 1.1, fps=2.0, speed=1.0).tolist() == [0.0, 0.5, 1.0, 1.1]


def test_without_ffmpeg_an_animated_gif_is_written_with_one_warning(
        tmp_path, monkeypatch, capsys):
    folder = straight_run(tmp_path / 'run')
    monkeypatch.setattr(video, 'find_ffmpeg', lambda: None)
    code = p3dx_replay.main([str(folder), '--size', '320x180'])
    err = capsys.readouterr().err
    assert code == 0
    assert err.count('\n') == 1 and err.startswith('p3dx_replay: warning: no ffmpeg found')
    assert not (folder / 'run.mp4').exists()
    with Image.open(folder / 'run.gif') as gif:
        # At most 10 fps: 3 s of sim gives frames at 0, 0.1, ... 3.0 s: 31 of 100 ms each.
        assert gif.n_frames == 31
        assert gif.info['duration'] == 100
        assert gif.size == (320, 180)


def test_the_cli_writes_run_mp4_into_the_run_folder_and_says_so(tmp_path, capsys):
    folder = straight_run(tmp_path / 'run', duration_s=1.0)
    assert p3dx_replay.main([str(folder), '--size', '320x180', '--speed', '2']) == 0
    out = capsys.readouterr().out
    # 1 s of sim at 2x: 11 frames, then 40 of the held end
    assert out.startswith(f'{folder / "run.mp4"}: 51 frames, 2.55 s at 20 fps, 320x180, MP4')


@pytest.mark.parametrize('arguments, message', [
    (['--fps', '0'], '--fps 0: expected frames per second from 1 to 60'),
    (['--speed', 'nan'], '--speed nan: expected seconds of simulation'),
    (['--size', '641x360'], '--size 641x360: expected an even width'),
    (['--out', 'nowhere/x.mp4'], 'no folder'),
    (['--out', 'x.avi'], 'expected a file name ending in .mp4'),
])
def test_bad_options_are_one_error_line_exit_2_and_leave_no_file(
        tmp_path, monkeypatch, capsys, arguments, message):
    folder = straight_run(tmp_path / 'run', duration_s=0.2)
    monkeypatch.chdir(tmp_path)
    assert p3dx_replay.main([str(folder), *arguments]) == 2
    err = capsys.readouterr().err
    assert err.startswith('p3dx_replay: error: ') and err.count('\n') == 1
    assert message in err
    assert sorted(p.name for p in folder.iterdir()) == [
        'go_to_pose_metrics.json', 'go_to_pose_trajectory.csv']


def test_a_folder_that_is_no_run_is_refused_in_one_line(tmp_path, capsys):
    assert p3dx_replay.main([str(tmp_path / 'missing')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'no such run folder' in err


def test_a_failing_ffmpeg_keeps_the_old_video_and_leaves_no_temporary_file(tmp_path):
    folder = straight_run(tmp_path / 'run', duration_s=0.2)
    (folder / 'run.mp4').write_bytes(b'the previous video')
    with pytest.raises(video.VideoError, match='ffmpeg exited with code 1'):
        video.render_video(load_run(folder), folder / 'run.mp4', size_px=(320, 180),
                           ffmpeg_finder=lambda: '/bin/false')
    assert (folder / 'run.mp4').read_bytes() == b'the previous video'
    assert not list(folder.glob('.*.tmp'))


def test_an_abort_between_frames_writes_nothing(tmp_path):
    folder = straight_run(tmp_path / 'run', duration_s=1.0)
    asked = []

    def abort_at_the_fifth_frame():
        asked.append(1)
        return len(asked) == 5

    with pytest.raises(video.VideoAborted):
        video.render_video(load_run(folder), folder / 'run.mp4', size_px=(320, 180),
                           should_abort=abort_at_the_fifth_frame)
    assert sorted(p.name for p in folder.iterdir()) == [
        'go_to_pose_metrics.json', 'go_to_pose_trajectory.csv']
