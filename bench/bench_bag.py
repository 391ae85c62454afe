"""
Benchmark the bag: what recording ``bag/`` costs a fast demo run, in wall-clock time.

Run from the repository root::

    .venv/bin/python bench/bench_bag.py [--pairs 5]

Runs ``p3dx_demo profile go_to_pose real_time_factor:=0 show:=false`` with the bag (the
default) and with ``bag:=false``, in pairs, alternating which goes first, each in a fresh
process in its own network namespace (so no other DDS traffic meets it) and results folder,
after one run that is not counted: the first run after a while reads the libraries from
disk (after an edit, it also writes Python's bytecode caches), a cost that would otherwise
fall on the first pair's first run, always one with the bag.
Prints each pair's wall times and CPU times (user + system, of the demo's processes), the
median of the pairs' wall-time overheads ``(with - without) / without`` (target <= 15 %)
and of their CPU-time overheads (the steadier figure on a loaded machine), the machine's
load average before and after, and the bag's size and message count. Needs ``unshare``
(root), as the test suite does.
"""

import argparse
import os
from pathlib import Path
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import yaml

REPOSITORY = Path(__file__).resolve().parent.parent
DEMO = ('profile', 'go_to_pose', 'real_time_factor:=0', 'show:=false')
TARGET_OVERHEAD = 0.15


def run_demo(bag, results_dir):
    """Run the demo once; return its wall time and CPU time (user + system) [s]."""
    demo = Path(sys.executable).parent / 'p3dx_demo'
    command = ' '.join([str(demo), *DEMO, f'results_dir:={results_dir}', f'bag:={bag}'])
    environment = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                       ROS_DOMAIN_ID='7', MPLBACKEND='Agg', QT_QPA_PLATFORM='offscreen')
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(['unshare', '-n', 'bash', '-c', f'ip link set lo up; exec {command}'],
                   check=True, env=environment, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, cwd=REPOSITORY)
    wall_s = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall_s, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def bag_figures(results_dir):
    """Return ``(size [MB], messages)`` of the bags of the go_to_pose run in ``results_dir``."""
    bag = Path(results_dir) / 'go_to_pose' / 'latest' / 'bag'
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())
    size = sum(path.stat().st_size for path in bag.iterdir()) / 1e6
    return size, metadata['rosbag2_bagfile_information']['message_count']


def main():
    """Print the paired wall times and the median overhead."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--pairs', type=int, default=5, help='pairs of runs')
    options = parser.parse_args()
    load_before = os.getloadavg()
    overheads, cpu_overheads = [], []
    print('| pair | with bag: wall, CPU [s] | bag:=false: wall, CPU [s] | wall overhead '
          '| CPU overhead |')
    print('|---|---|---|---|---|')
    with tempfile.TemporaryDirectory() as scratch:
        run_demo('true', Path(scratch) / 'warm-up')
        for pair in range(options.pairs):
            times = {}
            for bag in (('true', 'false') if pair % 2 == 0 else ('false', 'true')):
                times[bag] = run_demo(bag, Path(scratch) / f'{pair}-{bag}')
            (wall, cpu), (plain_wall, plain_cpu) = times['true'], times['false']
            overheads.append((wall - plain_wall) / plain_wall)
            cpu_overheads.append((cpu - plain_cpu) / plain_cpu)
            print(f'| {pair + 1} | {wall:.2f}, {cpu:.2f} | {plain_wall:.2f}, {plain_cpu:.2f} '
                  f'| {100 * overheads[-1]:+.1f} % | {100 * cpu_overheads[-1]:+.1f} % |')
        size_mb, messages = bag_figures(Path(scratch) / '0-true')
    median = statistics.median(overheads)
    load_after = os.getloadavg()
    print(f'\nmedian overhead: wall {100 * median:+.1f} % (target <= '
          f'{100 * TARGET_OVERHEAD:.0f} %), CPU {100 * statistics.median(cpu_overheads):+.1f} %; '
          f'go_to_pose bag: {size_mb:.1f} MB, {messages} messages')
    print(f'load average (1, 5, 15 min) before {load_before[0]:.2f} {load_before[1]:.2f} '
          f'{load_before[2]:.2f}, after {load_after[0]:.2f} {load_after[1]:.2f} '
          f'{load_after[2]:.2f} on {os.cpu_count()} cores')
    return 0 if median <= TARGET_OVERHEAD else 1


if __name__ == '__main__':
    raise SystemExit(main())
