"""p3dx_replay: a run folder into an MP4 of the expected length, size and codec, or refused."""

import json
import math

import numpy as np
from optional_imports import imageio_ffmpeg
from p3dx_kinematics.apps import p3dx_replay
from p3dx_kinematics.handin import video, video_frames, video_readout
from p3dx_kinematics.runs.run_folder import load_run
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
    layout = video_frames.ReplayFrames(load_run(folder), SMALL)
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
    layout = video_frames.ReplayFrames(load_run(folder), SMALL)
    here = mean_colour(frames[30], *layout.pixel_of(1.5, 0.0))
    # tab:orange (255, 127, 14): red well above blue.
    assert here[0] - here[2] > 60, f'no exact robot (orange) at (1.5, 0): {here}'
    assert 'exact model, no simulator' in video_readout.video_title(load_run(folder))


def test_the_title_names_the_scenario_the_run_and_the_motor_model(tmp_path):
    run = load_run(straight_run(tmp_path / 'run'))
    assert video_readout.video_title(run) == (
        'Go to pose (polar control law): replay of run run\n'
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


# -- what a grader reads on the frames ----------------------------------------------------

def teleop_run(folder):
    """
    Write a teleop run at 50 Hz: forward 2 s at 0.5 m/s, 5 s at rest, then forward 1 s.

    Its events: the key that drove, the release, a new speed setting during the rest.
    """
    folder.mkdir(parents=True)
    rows, x = [], 0.0
    for i in range(8 * 50 + 1):
        t = i / 50.0
        moving = t < 2.0 or t > 7.0
        if i and moving:
            x += 0.5 / 50.0
        rows.append(f'{t},{x},0,0,nan,nan,nan,{0.5 if moving else 0.0},0.0\n')
    (folder / 'teleop_trajectory.csv').write_text(HEADER + ''.join(rows))
    events = [{'t_s': 0.0, 'label': 'key w: forward'},
              {'t_s': 2.0, 'label': 'key released: stopped'},
              {'t_s': 4.0, 'label': 'speed 0.80 m/s, turning 1.60 rad/s'},
              {'t_s': 7.0, 'label': 'key Up: forward'}]
    (folder / 'teleop_metrics.json').write_text(json.dumps({
        'scenario': 'teleop', 'initial_speed_m_s': 0.5, 'speed_m_s': 0.8, 'events': events,
        'simulator': {'motor_model': 'vrep'}}))
    return folder


def test_a_teleop_video_shows_the_key_in_force_and_the_speed_setting(tmp_path):
    frames = video_frames.ReplayFrames(load_run(teleop_run(tmp_path / 'teleop')), SMALL)
    assert frames.current_event(1.0) == 'key w: forward'
    assert frames.current_event(3.0) == 'key released: stopped'
    assert frames.current_event(7.5) == 'key Up: forward'  # a speed setting is no key
    assert frames.readout.speed_setting(3.9) == 0.5 and frames.readout.speed_setting(4.0) == 0.8
    frames.frame_rgba(5.0)
    assert frames.values_text.get_text().splitlines()[-1] == '0.80'


def test_a_rest_longer_than_2_s_is_compressed_and_said_so(tmp_path):
    run = load_run(teleop_run(tmp_path / 'teleop'))
    frames = video_frames.ReplayFrames(run, SMALL)
    # the robot last moves at the sample of 1.98 s, again from 7.0 s on
    assert frames.rests == [pytest.approx((1.98, 7.0))]
    times = video.frame_times_s(0.0, 8.0, fps=10.0, speed=1.0, rests=frames.rests)
    # 81 frames at 10 fps without the compression; of the rest, 1 s is shown (to 2.98 s):
    # the 40 frames of 3.0 ... 6.9 s are left out
    assert len(times) == 81 - 40
    assert not ((times > 2.98 + 1e-9) & (times < 7.0 - 1e-9)).any()
    assert frames.rest_at(2.5) == pytest.approx((1.98, 7.0)) and frames.rest_at(7.5) is None
    frames.frame_rgba(2.5)
    assert frames.rest_text.get_text() == 'robot at rest for 5.0 s: 1 s of it shown'
    result = video.render_video(run, tmp_path / 'teleop.mp4', fps=10.0, size_px=SMALL)
    assert result.frames == len(times) + 20  # and the last frame held 2 s


def test_a_short_stop_is_not_compressed():
    times = np.arange(0.0, 3.01, 0.02)
    poses = np.zeros((len(times), 3))
    poses[:, 0] = np.where(times < 1.0, times, 1.0) + np.where(times > 2.5, times - 2.5, 0.0)
    assert video_frames.rest_stretches(times, poses) == []  # 1.5 s at rest


def extents(frames):
    """Return the pixel boxes of the info panel's texts and of the legend."""
    renderer = frames.canvas.get_renderer()
    texts = [text for text in frames.figure.texts if text.get_text()]
    boxes = [text.get_window_extent(renderer) for text in texts]
    boxes += [legend.get_window_extent(renderer) for legend in frames.figure.legends]
    return boxes


def test_no_text_of_a_go_to_pose_frame_overlaps_another_even_at_the_end(tmp_path):
    folder = straight_run(tmp_path / 'run')
    metrics = json.loads((folder / 'go_to_pose_metrics.json').read_text())
    metrics['events'] = [{'t_s': 0.0, 'label': 'approach'}, {'t_s': 2.5, 'label': (
        'at the goal position: turn in place to the goal heading, a long event label '
        'that a narrow panel cannot hold on one line')}]
    (folder / 'go_to_pose_metrics.json').write_text(json.dumps(metrics))
    frames = video_frames.ReplayFrames(load_run(folder), video.VIDEO_SIZE_PX)
    frames.frame_rgba(3.0)  # the final frame, the one held for 2 s
    event = frames.current_event(3.0)
    assert '\n' not in event and event.endswith('…')
    boxes = extents(frames)
    for i, first in enumerate(boxes):
        for second in boxes[i + 1:]:
            assert not first.overlaps(second), (first, second)
    # the readout: one line per label, none wrapped, all inside the frame
    labels, values = (frames.labels_text.get_text().splitlines(),
                      frames.values_text.get_text().splitlines())
    assert len(labels) == len(values) == 6  # t, x y, theta, v, omega, to goal
    width, height = video.VIDEO_SIZE_PX
    assert all(box.x1 <= width and box.y0 >= 0 for box in boxes)
