"""
Live plot window cost: time of a blitted frame and of a full redraw, per sample count.

Usage: ``QT_QPA_PLATFORM=offscreen python bench/bench_live_window.py [SAMPLES ...]``
(default 1000 10000 30000 100000 samples per stream).

The path_plotter live window (``p3dx_kinematics.gui.live_window.LiveWindow``) must stay
smooth at about 10 Hz with tens of thousands of points while rclpy callbacks run in another thread.
This drives its redraw directly on a go_to_pose-like recording (both panes: trajectory
with sim and exact paths, error with three panels) that grows by 50 samples per frame, as
at 50 Hz odom and a 1 s redraw, and prints the median and 95th-percentile frame times.
Run it under ``xvfb-run`` instead of offscreen to include the X server's share.
"""

import math
import statistics
import sys
import time

from p3dx_kinematics.gui.live_window import LiveWindow
from p3dx_kinematics.runs.recording import RunRecording

DEFAULT_SAMPLE_COUNTS = (1000, 10000, 30000, 100000)
FRAMES = 40
SAMPLES_PER_FRAME = 50
ODOM_PERIOD_S = 0.02


def grow(recording, start_index, count):
    """Append ``count`` samples of a slow spiral (sim) and its offset copy (exact)."""
    for index in range(start_index, start_index + count):
        t = index * ODOM_PERIOD_S
        x, y, theta = 0.3 * t * math.cos(0.01 * t), 0.3 * t * math.sin(0.01 * t), 0.01 * t
        recording.add_sim_pose(t, [x, y, theta])
        recording.add_exact_pose(t, [x + 0.05, y - 0.05, theta + 0.01])
    return start_index + count


def measure(sample_count):
    """Return (median blit ms, p95 blit ms, median full-redraw ms) at ``sample_count``."""
    recording = RunRecording('go_to_pose', title='bench', goal=[50.0, 50.0, 0.0])
    next_index = grow(recording, 0, sample_count)
    window = LiveWindow(lambda: None, lambda: True, with_error=True, with_goal=True)
    window.window.show()
    window._redraw(recording.copy(), time.monotonic())  # the first, full draw
    blit_ms, full_ms = [], []
    for _ in range(FRAMES):
        next_index = grow(recording, next_index, SAMPLES_PER_FRAME)
        fulls_before = window.full_redraw_count
        start = time.monotonic()
        window._redraw(recording.copy(), start)
        elapsed_ms = 1000.0 * (time.monotonic() - start)
        (full_ms if window.full_redraw_count > fulls_before else blit_ms).append(elapsed_ms)
    window.window.close()
    p95 = sorted(blit_ms)[int(0.95 * (len(blit_ms) - 1))] if blit_ms else math.nan
    return (statistics.median(blit_ms) if blit_ms else math.nan, p95,
            statistics.median(full_ms) if full_ms else math.nan, len(blit_ms), len(full_ms))


def main(argv):
    """Print the frame times for each sample count; return the exit code."""
    counts = [int(value) for value in argv] or list(DEFAULT_SAMPLE_COUNTS)
    print(f'{"samples/stream":>14}  {"blit median ms":>14}  {"blit p95 ms":>11}  '
          f'{"full median ms":>14}  {"frames blit/full":>16}')
    for count in counts:
        blit, p95, full, blits, fulls = measure(count)
        print(f'{count:>14}  {blit:>14.1f}  {p95:>11.1f}  {full:>14.1f}  '
              f'{blits:>8}/{fulls:<7}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
