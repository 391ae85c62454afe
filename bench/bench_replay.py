"""
Benchmark p3dx_replay on the default go_to_pose run (issue 14: <= 20 s wall on two cores).

Run from the repository root::

    .venv/bin/python bench/bench_replay.py [--repeat 2] [--run RUN_DIR]

Without ``--run`` it first records the default go_to_pose run with p3dx_demo
(``real_time_factor:=0 show:=false``, 53 s of sim time) into a temporary results folder.
Then it renders that folder into an MP4 at 20 fps, 1280 x 720, ``--repeat`` times, and
prints for each the wall-clock time, the CPU time of this process (the drawing) and of
ffmpeg (the encoding), the frames and the file size; and the load average before, since
other processes on the two cores slow it down.
"""

import argparse
import os
from pathlib import Path
import resource
import sys
import tempfile
import time

from p3dx_kinematics.handin.video import render_run_folder

TARGET_S = 20.0


def record_default_run(results_dir):
    """Run p3dx_demo go_to_pose with its defaults; return the run folder."""
    from p3dx_kinematics.apps import p3dx_demo as demo
    from p3dx_kinematics.runs.folders import latest_run_folder

    code = demo.main(['p3dx_demo', 'go_to_pose', 'real_time_factor:=0', 'show:=false',
                      f'results_dir:={results_dir}'])
    if code != 0:
        sys.exit(f'bench_replay: p3dx_demo go_to_pose exited with {code}')
    return latest_run_folder(results_dir, 'go_to_pose')


def _cpu_s(who):
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeat', type=int, default=2)
    parser.add_argument('--run', default=None, help='an existing run folder to render')
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix='bench_replay.') as scratch:
        folder = Path(arguments.run) if arguments.run else record_default_run(scratch)
        out = Path(scratch) / 'bench.mp4'
        print(f'p3dx_replay benchmark: {folder}, 20 fps, 1280x720 (target <= {TARGET_S:g} s)')
        walls = []
        for attempt in range(1, arguments.repeat + 1):
            load = os.getloadavg()[0]
            cpu_self, cpu_children = _cpu_s(resource.RUSAGE_SELF), \
                _cpu_s(resource.RUSAGE_CHILDREN)
            started = time.monotonic()
            result = render_run_folder(folder, out, fps=20.0, speed=1.0, size_px=(1280, 720))
            wall = time.monotonic() - started
            walls.append(wall)
            drawing = _cpu_s(resource.RUSAGE_SELF) - cpu_self
            encoding = _cpu_s(resource.RUSAGE_CHILDREN) - cpu_children
            print(f'  run {attempt}: {wall:5.1f} s wall, drawing {drawing:5.1f} s CPU, '
                  f'ffmpeg {encoding:5.1f} s CPU, '
                  f'{result.frames} frames ({result.duration_s:.2f} s of video), '
                  f'{out.stat().st_size / 1e6:.1f} MB, load average before {load:.2f}')
        best = min(walls)
        print(f'best {best:.1f} s: target {"met" if best <= TARGET_S else "NOT met"}')


if __name__ == '__main__':
    main()
