"""
``p3dx_replay RUN_DIR [--out FILE] [--fps N] [--speed X] [--size WxH]``: a run's video.

Renders a run folder (``results/<scenario>/latest`` or any folder path_plotter wrote) into
an MP4, ``RUN_DIR/run.mp4`` by default (see ``p3dx_kinematics.handin.video``). A user
mistake (no such run folder, a malformed CSV, an fps or speed out of range, a target that
cannot be written) prints one line ``p3dx_replay: error: ...`` and exits with code 2; an
ffmpeg failure exits 1; Ctrl-C exits 130. In every such case no video file is left behind
and an older one at the target stays as it was. No rclpy.
"""

import argparse
import re
import sys
import time

from p3dx_kinematics.apps.cli_support import end_on_signals, EXIT_USAGE, interrupted_exit_code, \
    OneLineArgumentParser
from p3dx_kinematics.errors import InputError, quote_input
from p3dx_kinematics.handin.video import DEFAULT_FPS, render_run_folder, VIDEO_SIZE_PX, \
    VideoAborted, VideoError

EXIT_OK = 0
EXIT_FAILURE = 1
SIZE_PATTERN = re.compile(r'(\d{2,5})x(\d{2,5})')


def _size(text):
    match = SIZE_PATTERN.fullmatch(text.strip())
    if not match:
        raise argparse.ArgumentTypeError(
            f'{quote_input(text)}: expected WIDTHxHEIGHT in pixels, e.g. 1280x720')
    return int(match.group(1)), int(match.group(2))


def build_argument_parser():
    """Return the command-line parser of p3dx_replay."""
    parser = OneLineArgumentParser(
        prog='p3dx_replay',
        description='Render a saved run folder into an MP4 video (H.264, yuv420p): the '
                    'robot driving its path, its exact model, the goal, sim time, v and omega.',
        epilog='Example: p3dx_replay results/go_to_pose/latest --speed 2')
    parser.add_argument('run_dir', metavar='RUN_DIR',
                        help='a run folder, e.g. results/go_to_pose/latest')
    parser.add_argument('--out', metavar='FILE', default=None,
                        help='the video to write (.mp4, or .gif); default RUN_DIR/run.mp4')
    parser.add_argument('--fps', type=float, default=DEFAULT_FPS,
                        help=f'frames per second of video (default {DEFAULT_FPS:g})')
    parser.add_argument('--speed', type=float, default=1.0,
                        help='seconds of simulation time per second of video (default 1: '
                             'real time; 2: twice as fast)')
    parser.add_argument('--size', type=_size, default=VIDEO_SIZE_PX, metavar='WxH',
                        help='frame size in pixels, even numbers (default '
                             f'{VIDEO_SIZE_PX[0]}x{VIDEO_SIZE_PX[1]})')
    return parser


def main(argv=None):
    """Run p3dx_replay; return the exit code."""
    arguments = build_argument_parser().parse_args(sys.argv[1:] if argv is None else argv)
    end_on_signals()  # SIGTERM, SIGHUP as Ctrl-C: ffmpeg stopped, the temporary file removed
    started = time.monotonic()
    try:
        result = render_run_folder(arguments.run_dir, arguments.out, fps=arguments.fps,
                                   speed=arguments.speed, size_px=arguments.size)
    except InputError as error:
        print(f'p3dx_replay: error: {error}', file=sys.stderr)
        return EXIT_USAGE
    except VideoError as error:
        print(f'p3dx_replay: error: {error}', file=sys.stderr)
        return EXIT_FAILURE
    except (KeyboardInterrupt, VideoAborted):
        print('p3dx_replay: interrupted; no video written', file=sys.stderr)
        return interrupted_exit_code()
    if result.warning:
        print(f'p3dx_replay: warning: {result.warning}', file=sys.stderr)
    width, height = result.size_px
    print(f'{result.path}: {result.frames} frames, {result.duration_s:.2f} s at '
          f'{result.fps:g} fps, {width}x{height}, {result.video_format.upper()} '
          f'(rendered in {time.monotonic() - started:.1f} s)')
    return EXIT_OK


if __name__ == '__main__':
    sys.exit(main())
