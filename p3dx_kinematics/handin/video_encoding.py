"""
The encoding of a run's video: raw RGBA frames into an MP4 by ffmpeg, or a GIF by Pillow.

``Mp4Encoder`` pipes the frames into an ffmpeg process (libx264, yuv420p: every player
opens it); the ffmpeg is the one of the ``imageio-ffmpeg`` wheel (or
``IMAGEIO_FFMPEG_EXE``, or one on the PATH: ``find_ffmpeg``). ``GifEncoder`` is the
fallback when there is none (``handin.video`` then keeps to ``GIF_MAX_FPS`` frames per
second and ``GIF_MAX_WIDTH_PX``). Each ``write(frame)`` a frame, ``close()`` to finish the
file, ``kill()`` to drop it. No rclpy.
"""

from fractions import Fraction
import shutil
import subprocess
import tempfile

import numpy as np

GIF_MAX_FPS = 10.0
GIF_MAX_WIDTH_PX = 640
# libx264 settings: 'ultrafast' leaves the renderer most of two cores (about 7 s of CPU for
# a 53 s run, 'veryfast' 10 s); flat colours and thin lines stay sharp at crf 20, about
# 8 MB a minute of video.
X264_PRESET = 'ultrafast'
X264_CRF = 20


class VideoError(RuntimeError):
    """ffmpeg failed (not a user mistake): the message has its exit code and last lines."""


def find_ffmpeg():
    """
    Return the path of an ffmpeg executable, or None when there is none.

    imageio-ffmpeg's lookup: ``IMAGEIO_FFMPEG_EXE``, the binary inside the wheel, then an
    ffmpeg on the PATH; without the wheel, only the PATH.
    """
    try:
        import imageio_ffmpeg
    except ImportError:
        return shutil.which('ffmpeg')
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


class Mp4Encoder:
    """An ffmpeg process that encodes raw RGBA frames from its stdin to H.264 in an MP4."""

    def __init__(self, ffmpeg, path, size_px, fps):
        width, height = size_px
        rate = str(Fraction(fps).limit_denominator(1001))
        command = [
            ffmpeg, '-hide_banner', '-loglevel', 'error', '-y',
            '-f', 'rawvideo', '-pix_fmt', 'rgba', '-s', f'{width}x{height}',
            '-framerate', rate, '-i', 'pipe:0', '-an',
            '-c:v', 'libx264', '-preset', X264_PRESET, '-crf', str(X264_CRF),
            '-pix_fmt', 'yuv420p', '-movflags', '+faststart', '-f', 'mp4', str(path)]
        self._stderr = tempfile.TemporaryFile()
        try:
            # A session of its own: Ctrl-C reaches this process only, which ends ffmpeg.
            self._process = subprocess.Popen(command, stdin=subprocess.PIPE,
                                             stdout=subprocess.DEVNULL, stderr=self._stderr,
                                             start_new_session=True)
        except OSError as error:
            self._stderr.close()
            raise VideoError(f'cannot start ffmpeg {ffmpeg!r} ({error})') from error

    def write(self, frame):
        try:
            self._process.stdin.write(frame)
        except (BrokenPipeError, OSError):
            self._process.wait()
            raise VideoError(self._failure()) from None

    def close(self):
        """Finish the file; raise VideoError if ffmpeg failed."""
        try:
            self._process.stdin.close()
        except OSError:
            pass
        try:
            if self._process.wait() != 0:
                raise VideoError(self._failure())
        finally:
            self._stderr.close()

    def kill(self):
        """End ffmpeg at once (an error or an interruption while frames were written)."""
        if self._process.poll() is None:
            self._process.kill()
        self._process.wait()
        self._stderr.close()

    def _failure(self):
        self._stderr.seek(0)
        lines = self._stderr.read().decode('utf-8', 'replace').strip().splitlines()
        return (f'ffmpeg exited with code {self._process.returncode}'
                + (f': {" / ".join(lines[-3:])}' if lines else ''))


class GifEncoder:
    """Frames kept as palette images, saved as one animated GIF by Pillow at the end."""

    def __init__(self, path, fps):
        self._path = path
        self._duration_ms = int(round(1000.0 / fps))
        self._frames = []
        self._palette = None

    def write(self, frame):
        from PIL import Image

        image = Image.fromarray(np.ascontiguousarray(frame[:, :, :3]))
        if self._palette is None:
            # One palette, from the first frame (the plot's colours), for every frame.
            self._palette = image.quantize(colors=256)
        self._frames.append(image.quantize(palette=self._palette, dither=Image.Dither.NONE))

    def close(self):
        self._frames[0].save(self._path, format='GIF', save_all=True,
                             append_images=self._frames[1:], duration=self._duration_ms,
                             loop=0)
        self._frames = []

    def kill(self):
        self._frames = []
