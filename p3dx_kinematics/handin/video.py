"""
The video of a saved run: the robot driving its path, frame by frame, into an MP4.

``render_video(run, out_path)`` draws a SavedRun (``run_folder.load_run``) at ``fps`` frames
per second of video, ``speed`` seconds of simulation time per second of video, and pipes
the raw RGBA frames into ffmpeg (libx264, yuv420p: every player opens it). The ffmpeg is
the one of the ``imageio-ffmpeg`` wheel (or ``IMAGEIO_FFMPEG_EXE``, or one on the PATH);
when none can be found an animated GIF is written with Pillow instead, at most
``GIF_MAX_FPS`` frames per second and ``GIF_MAX_WIDTH_PX`` wide, and the result says so
in its ``warning``.

Three jobs, three modules: a frame is drawn by ``handin.video_frames.ReplayFrames`` (what
it shows is said there), its text is ``handin.video_readout``, the encoding
``handin.video_encoding``; this module chooses the frames' times and writes the file.

Stretches of more than ``REST_MIN_S`` with the robot at rest (neither moving nor turning)
are compressed: the video shows ``REST_SHOWN_S`` of each, with a banner that says how long
the robot stood still, then goes on where it moves again (the sim time shown jumps).

Fast enough for a 53 s run at 20 fps and 1280 x 720 in well under 20 s on two cores
(``bench/bench_replay.py``): everything that does not move (axes, ticks, grid, labels,
legend, start, goal) is drawn once into a background, and a frame draws only the moving
artists over it; the canvas buffer goes to ffmpeg as it is. The file appears whole or not
at all: it is written to a temporary file in the target's folder and renamed
(``os.replace``) once ffmpeg has finished. No rclpy.
"""

from dataclasses import dataclass
import math
import os
from pathlib import Path
import tempfile

import numpy as np
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.video_encoding import find_ffmpeg, GIF_MAX_FPS, GIF_MAX_WIDTH_PX, \
    GifEncoder, Mp4Encoder, VideoError
from p3dx_kinematics.handin.video_frames import ReplayFrames, REST_SHOWN_S, VIDEO_SIZE_PX
from p3dx_kinematics.plots.figure_style import RENDER_LOCK
from p3dx_kinematics.runs.run_folder import load_run, VIDEO_NAME

# The public names of the video (VideoError and VIDEO_SIZE_PX are those of the encoding
# and of the frames, re-exported for the callers).
__all__ = ('check_options', 'default_output', 'DEFAULT_FPS', 'frame_times_s',
           'render_run_folder', 'render_video', 'VIDEO_SIZE_PX', 'VideoAborted', 'VideoError',
           'VideoResult')

DEFAULT_FPS = 20.0
END_HOLD_S = 2.0
"""How long [s of video] the last frame stays, so that the end of the run can be read."""
FPS_RANGE = (1.0, 60.0)
SPEED_RANGE = (0.05, 100.0)
WIDTH_RANGE_PX = (320, 3840)
HEIGHT_RANGE_PX = (180, 2160)


class VideoAborted(Exception):
    """The caller's ``should_abort()`` said stop (a third Ctrl-C): no video was written."""


@dataclass
class VideoResult:
    """What ``render_video`` wrote: path, 'mp4' or 'gif', frames, fps, size, a warning."""

    path: Path
    video_format: str
    frames: int
    fps: float
    size_px: tuple
    warning: str = None

    @property
    def duration_s(self):
        """Return the length of the video [s] (frames / fps)."""
        return self.frames / self.fps


def check_options(fps, speed, size_px):
    """Raise InputError naming the option when fps, speed or size cannot make a video."""
    fps, speed = float(fps), float(speed)
    if not (math.isfinite(fps) and FPS_RANGE[0] <= fps <= FPS_RANGE[1]):
        raise InputError(f'--fps {fps:g}: expected frames per second from {FPS_RANGE[0]:g} '
                         f'to {FPS_RANGE[1]:g}, e.g. --fps 20')
    if not (math.isfinite(speed) and SPEED_RANGE[0] <= speed <= SPEED_RANGE[1]):
        raise InputError(f'--speed {speed:g}: expected seconds of simulation per second of '
                         f'video from {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g}, e.g. --speed 2')
    width, height = size_px
    if not (WIDTH_RANGE_PX[0] <= width <= WIDTH_RANGE_PX[1]
            and HEIGHT_RANGE_PX[0] <= height <= HEIGHT_RANGE_PX[1]
            and width % 2 == 0 and height % 2 == 0):
        raise InputError(f'--size {width}x{height}: expected an even width from '
                         f'{WIDTH_RANGE_PX[0]} to {WIDTH_RANGE_PX[1]} and an even height '
                         f'from {HEIGHT_RANGE_PX[0]} to {HEIGHT_RANGE_PX[1]} pixels '
                         '(yuv420p), e.g. --size 1280x720')


def frame_times_s(start_s, duration_s, fps, speed, rests=()):
    """
    Return the simulation time [s] of every frame.

    Frame k shows ``start_s + k * speed / fps``; the last frame shows the end of the run,
    so a run of D seconds gives ceil(D * fps / speed) + 1 frames. Of each ``rests``
    stretch ``(begin, end)`` [s] only the first REST_SHOWN_S are shown: the frames after
    it and before ``end`` are left out.
    """
    step_s = speed / fps
    count = int(math.ceil(duration_s / step_s - 1e-9)) + 1 if duration_s > 0.0 else 1
    times = np.minimum(start_s + step_s * np.arange(count), start_s + duration_s)
    keep = np.ones(len(times), dtype=bool)
    for begin, end in rests:
        keep &= ~((times > begin + REST_SHOWN_S + 1e-9) & (times < end - 1e-9))
    return times[keep]


def default_output(run_folder):
    """Return the default video path of a run folder: ``<run folder>/run.mp4``."""
    return Path(run_folder) / VIDEO_NAME


def render_video(run, out_path, fps=DEFAULT_FPS, speed=1.0, size_px=VIDEO_SIZE_PX,
                 should_abort=None, ffmpeg_finder=None):
    """
    Render ``run`` (a SavedRun) into ``out_path`` (.mp4, or .gif); return a VideoResult.

    ``fps`` frames per second of video, ``speed`` seconds of simulation per second of
    video, ``size_px`` (width, height); the last frame is held for END_HOLD_S more.
    ``should_abort()``, if given, is asked before each frame; True raises VideoAborted.
    Without an ffmpeg (``ffmpeg_finder()`` returns None; default ``find_ffmpeg``) an .mp4
    target becomes a GIF beside it (``run.gif``), with a warning in the result.
    Raises InputError for bad options or an unwritable target, VideoError when ffmpeg
    fails; in every failure the target is left as it was and no temporary file remains.
    """
    check_options(fps, speed, size_px)
    fps, speed, size_px = float(fps), float(speed), tuple(int(v) for v in size_px)
    out_path = Path(out_path).expanduser()
    suffix = out_path.suffix.lower()
    if suffix not in ('.mp4', '.gif'):
        raise InputError(f'--out {str(out_path)!r}: expected a file name ending in .mp4 '
                         '(or .gif)')
    warning = None
    ffmpeg = (ffmpeg_finder or find_ffmpeg)() if suffix == '.mp4' else None
    if suffix == '.mp4' and ffmpeg is None:
        out_path = out_path.with_suffix('.gif')
        suffix = '.gif'
        warning = 'no ffmpeg found (pip install imageio-ffmpeg): wrote an animated GIF'
    if suffix == '.gif':
        fps = min(fps, GIF_MAX_FPS)
        if size_px[0] > GIF_MAX_WIDTH_PX:
            scale = GIF_MAX_WIDTH_PX / size_px[0]
            size_px = (GIF_MAX_WIDTH_PX, 2 * int(round(size_px[1] * scale / 2.0)))
        if warning:
            warning += f' at {size_px[0]}x{size_px[1]}, {fps:g} fps instead: {out_path}'
    temp_path = _temporary_file(out_path)
    encoder = None
    try:
        # Frame by frame under the lock that matplotlib's shared fonts need, so that a live
        # window in another thread goes on drawing between two frames.
        with RENDER_LOCK:
            frames = ReplayFrames(run, size_px)
        times = frame_times_s(frames.start_s, float(run.times_s[-1]) - frames.start_s,
                              fps, speed, frames.rests)
        encoder = (Mp4Encoder(ffmpeg, temp_path, size_px, fps) if suffix == '.mp4'
                   else GifEncoder(temp_path, fps))
        for time_s in times:
            if should_abort is not None and should_abort():
                raise VideoAborted(f'{out_path}: video aborted, not written')
            with RENDER_LOCK:
                frame = frames.frame_rgba(time_s)
            encoder.write(frame)
        hold_frames = int(round(END_HOLD_S * fps))
        for _ in range(hold_frames):
            encoder.write(frame)
        finished, encoder = encoder, None
        finished.close()
        with open(temp_path, 'rb') as stream:
            os.fsync(stream.fileno())
        os.chmod(temp_path, 0o644)
        try:
            os.replace(temp_path, out_path)
        except OSError as error:
            raise InputError(f'cannot write {str(out_path)!r} ({error.strerror or error})') \
                from None
        temp_path = None
    finally:
        if encoder is not None:
            encoder.kill()
        if temp_path is not None:
            try:
                os.unlink(temp_path)
            except OSError:
                pass
    return VideoResult(path=out_path, video_format=suffix[1:], frames=len(times) + hold_frames,
                       fps=fps, size_px=size_px, warning=warning)


def _temporary_file(out_path):
    """Create the temporary file beside ``out_path``; raise InputError if it cannot be."""
    folder = out_path.parent
    if not folder.is_dir():
        raise InputError(f'{str(out_path)!r}: no folder {str(folder)!r} to write the video '
                         'into')
    try:
        descriptor, temp_path = tempfile.mkstemp(dir=folder, prefix=f'.{out_path.name}.',
                                                 suffix='.tmp')
    except OSError as error:
        raise InputError(f'cannot write {str(out_path)!r} ({error.strerror or error}); '
                         'expected a writable folder') from error
    os.close(descriptor)
    return temp_path


def render_run_folder(folder, out_path=None, **options):
    """Load the run folder ``folder`` and render it (default ``<folder>/run.mp4``)."""
    run = load_run(folder)
    return render_video(run, out_path or default_output(run.folder), **options)
