"""
A long profile costs the same per simulated second as Table 1: no cost that grows per segment.

Runs ``p3dx_demo profile real_time_factor:=0`` (simulator, profile_follower and path_plotter
in one process, lockstep) twice: on the assignment's Table 1 (4 segments, 38 s) and on a
profile of SEGMENTS segments of DURATION_S each (default 10 000 of 0.02 s: 200 s, one
segment per odom sample, one event each). The figure compared is the wall time per
simulated second of the run itself, from the simulator's "running" line to profile_follower's
"simulation stopped" line (their log stamps); process start-up and the saving of the files
and figures are printed beside it. Target: the long profile within 2x of Table 1.
Before, every segment republished the whole list of events (2000 segments: 56 s).

    .venv/bin/python bench/bench_long_profile.py [--segments 10000] [--duration 0.02]
"""

import argparse
import os
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import time

BIN = Path(sys.executable).parent
LOG_STAMP = re.compile(r'^\[\w+\] \[(\d+\.\d+)\] \[([\w.]+)\]: (.*)$')


def write_profile(path, segments, duration_s):
    """Write a profile of ``segments`` lines that all differ from their neighbours."""
    lines = [str(segments)] + [f'{1 + i % 7} {1 + (3 * i) % 5} {duration_s:g}'
                               for i in range(segments)]
    path.write_text('\n'.join(lines) + '\n')


def run_profile(profile, results):
    """Run p3dx_demo on ``profile``; return (stepping wall s, sim s, total wall s, save s)."""
    started = time.monotonic()
    done = subprocess.run([str(BIN / 'p3dx_demo'), 'profile', f'profile:={profile}',
                           'real_time_factor:=0', 'show:=false', f'results_dir:={results}'],
                          capture_output=True, text=True)
    total_s = time.monotonic() - started
    if done.returncode != 0:
        raise SystemExit(f'p3dx_demo failed ({done.returncode}):\n{done.stderr}')
    stamps = {}
    for line in done.stderr.splitlines():
        match = LOG_STAMP.match(line)
        if not match:
            continue
        stamp, node, text = float(match.group(1)), match.group(2), match.group(3)
        if node == 'p3dx_sim' and text.endswith('): running'):
            stamps['running'] = stamp
        elif node == 'profile_follower' and text == 'simulation stopped':
            stamps['stopped'] = stamp
        elif node == 'path_plotter' and ' saved (' in text:
            stamps['saved'] = stamp
            sim_s = float(re.search(r'samples, ([\d.]+) s', text).group(1))
    stepping_s = stamps['stopped'] - stamps['running']
    return stepping_s, sim_s, total_s, stamps['saved'] - stamps['stopped']


def main():
    """Run both profiles and print the figures with the machine's load."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--segments', type=int, default=10000)
    parser.add_argument('--duration', type=float, default=0.02, help='of each segment [s]')
    options = parser.parse_args()
    print(f'load average before: {" ".join(f"{v:.2f}" for v in os.getloadavg())} '
          f'({os.cpu_count()} cores)')
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        long_profile = scratch / 'long.txt'
        write_profile(long_profile, options.segments, options.duration)
        rows = []
        for name, profile in (('Table 1 (4 segments)', 'taller2_profile.txt'),
                              (f'{options.segments} x {options.duration:g} s', long_profile)):
            stepping_s, sim_s, total_s, save_s = run_profile(profile, scratch / 'results')
            rows.append((name, sim_s, stepping_s, stepping_s / sim_s, save_s, total_s))
    print(f'{"profile":<22}{"sim [s]":>9}{"run [s]":>9}{"wall/sim":>10}{"save [s]":>10}'
          f'{"total [s]":>11}')
    for name, sim_s, stepping_s, per_second, save_s, total_s in rows:
        print(f'{name:<22}{sim_s:>9.1f}{stepping_s:>9.2f}{per_second:>10.4f}{save_s:>10.2f}'
              f'{total_s:>11.2f}')
    ratio = rows[1][3] / rows[0][3]
    print(f'wall time per simulated second, long profile / Table 1: {ratio:.2f} '
          f'(target <= 2)')
    print(f'load average after: {" ".join(f"{v:.2f}" for v in os.getloadavg())}')


if __name__ == '__main__':
    main()
