"""
Time ``make report`` with nothing in its results folder, as on a fresh clone.

Run from the repository root (after ``make venv``)::

    .venv/bin/python bench/bench_make_report.py [--repeat 1] [--budget 90]

Each repeat runs ``make report REPORT_RESULTS=<an empty temporary folder>`` (this checkout's
code, so the same as a clone whose results/ is empty): point 1, the profile and go_to_pose
are run (real_time_factor:=0), their three videos rendered, the Spanish report written.
It prints the wall-clock time of each and the machine's load (1-minute load average and
cores) before and after, since other work on the machine slows it down; the budget of the
issue is 90 s on a 2-core machine.
"""

import argparse
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

REPOSITORY = Path(__file__).resolve().parent.parent


def main():
    """Run the benchmark; return 0, or 1 when a make report failed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--repeat', type=int, default=1, help='how many times')
    parser.add_argument('--budget', type=float, default=90.0, help='the target [s]')
    options = parser.parse_args()
    print(f'{os.cpu_count()} cores; make report on an empty results folder, '
          f'budget {options.budget:g} s')
    print('| run | wall time [s] | load before | load after | pages | within budget |')
    print('|---|---|---|---|---|---|')
    for repeat in range(1, options.repeat + 1):
        with tempfile.TemporaryDirectory(prefix='bench_make_report_') as results:
            before = os.getloadavg()[0]
            started = time.monotonic()
            done = subprocess.run(['make', '-s', 'report', f'REPORT_RESULTS={results}'],
                                  cwd=REPOSITORY, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.PIPE, text=True)
            elapsed = time.monotonic() - started
            after = os.getloadavg()[0]
            if done.returncode:
                print(f'make report failed ({done.returncode}): {done.stderr[-500:]}',
                      file=sys.stderr)
                return 1
            from pypdf import PdfReader
            pages = len(PdfReader(Path(results) / 'report' / 'report.pdf').pages)
        print(f'| {repeat} | {elapsed:.1f} | {before:.2f} | {after:.2f} | {pages} '
              f'| {"yes" if elapsed <= options.budget else "no"} |')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
