"""
``make report``: the report of the student's own runs, making only the runs that are missing.

``python -m p3dx_kinematics.apps.workshop_report [--results DIR] [--out DIR] [--fresh]
[--runs "DIR DIR ..."] [--lang es|en]``, what ``make report`` calls:

1. the runs: the folders ``--runs`` names; else the newest saved run of each scenario in
   ``--results`` (``runs.folders.newest_run_folder``: a run the student named,
   ``run_name:=gains_b``, counts as any other);
2. point 1 (``pose_calculator --method both``) when it has no run, and the profile and
   go_to_pose scenarios that have none, by ``p3dx_demo ... real_time_factor:=0
   show:=false`` in a process of its own (ROS stays out of this one); with ``--fresh``
   all three again, the student's runs staying on disk; teleop is driven by hand, never
   run here;
3. a video (``run.mp4``) for every run shown that has none, by ``p3dx_replay``, as many
   at a time as there are cores (two at most), those of the runs already there while
   p3dx_demo runs: rendering is most of the time it takes;
4. the report, ``p3dx_report`` on those runs into ``--out`` (its cover and notes from
   ``report.yaml`` in the results folder when there is one).

Each step says what it does in one line. A user mistake (a folder that is not a run) is
one line ``make report: error: ...`` and exit code 2; a failed scenario run ends it with
that run's exit code. No rclpy.
"""

import os
from pathlib import Path
import subprocess
import sys

from p3dx_kinematics.apps.cli_support import EXIT_USAGE, load_runs, OneLineArgumentParser
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.language import LANGUAGES
from p3dx_kinematics.runs.folders import newest_run_folder
from p3dx_kinematics.runs.run_folder import VIDEO_NAME

PROG = 'make report'
SCENARIOS = ('pose_calculator', 'teleop', 'profile', 'go_to_pose')
SIMULATED = ('profile', 'go_to_pose')
DEMO_OPTIONS = ('real_time_factor:=0', 'show:=false')
VIDEO_JOBS = max(1, min(2, os.cpu_count() or 1))


def build_argument_parser():
    """Return the command-line parser of the make report driver."""
    parser = OneLineArgumentParser(
        prog=PROG, description='The workshop report of the newest run of each scenario; '
                               'the scenarios without a run are run first.')
    parser.add_argument('--results', default='results', metavar='DIR',
                        help='the results folder of the runs (default: results)')
    parser.add_argument('--out', default=None, metavar='DIR',
                        help='the report folder (default: RESULTS/report)')
    parser.add_argument('--fresh', action='store_true',
                        help='run point 1, the profile and go_to_pose again, with defaults')
    parser.add_argument('--runs', default='', metavar='"DIR ..."',
                        help='these run folders instead of the newest of each scenario')
    parser.add_argument('--lang', choices=LANGUAGES, default=None,
                        help='the report’s language (default: report.yaml, else es)')
    return parser


def say(text):
    """Print one line of what make report does."""
    print(f'{PROG}: {text}', flush=True)


def choose_runs(results, fresh):
    """Return ``(runs, missing)``: the newest run folder per scenario, the ones to make."""
    runs, missing = {}, []
    for scenario in SCENARIOS:
        folder = newest_run_folder(results, scenario)
        if scenario != 'teleop' and (fresh or folder is None):
            missing.append(scenario)
        elif folder is not None:
            runs[scenario] = folder
    return runs, missing


class VideoRenders:
    """
    ``p3dx_replay`` processes for the run folders without a video, ``jobs`` at a time.

    ``add`` starts what it can at once and queues the rest, so that videos of runs that
    exist render while p3dx_demo makes the missing ones; ``wait`` renders what is left.
    """

    def __init__(self, jobs=VIDEO_JOBS):
        """Render ``jobs`` videos at a time."""
        self.jobs = jobs
        self.waiting, self.running, self.queued = [], [], set()

    def add(self, folders):
        """Queue every folder of ``folders`` that has no video yet and start what can be."""
        for folder in folders:
            if str(folder) not in self.queued and not (Path(folder) / VIDEO_NAME).is_file():
                self.queued.add(str(folder))
                self.waiting.append(str(folder))
        self._start()

    def _start(self):
        while self.waiting and len(self.running) < self.jobs:
            folder = self.waiting.pop(0)
            self.running.append((folder, subprocess.Popen(
                [sys.executable, '-m', 'p3dx_kinematics.apps.p3dx_replay', folder])))

    def wait(self):
        """Render every queued video; say which could not be made."""
        while self.running:
            folder, process = self.running.pop(0)
            if process.wait():
                say(f'no video for {folder} (p3dx_replay exit code {process.returncode})')
            self._start()

    def stop(self):
        """End the renderings under way (p3dx_replay ends as on Ctrl-C: no half file)."""
        self.waiting = []
        for _folder, process in self.running:
            process.terminate()
            process.wait()
        self.running = []


def make_runs(results, missing, videos):
    """
    Make the missing runs: point 1 here, the simulated ones with p3dx_demo; return rc.

    The video of point 1 (``videos``, a VideoRenders) renders while p3dx_demo runs.
    """
    from p3dx_kinematics.apps import pose_calculator

    if 'pose_calculator' in missing:
        say('point 1: pose_calculator --method both')
        code = pose_calculator.main(['--method', 'both', '--results-dir', str(results)])
        if code:
            return code
        videos.add([newest_run_folder(results, 'pose_calculator')])
    simulated = [scenario for scenario in SIMULATED if scenario in missing]
    if simulated:
        arguments = [*simulated, *DEMO_OPTIONS, f'results_dir:={results}']
        say('p3dx_demo ' + ' '.join(arguments))
        code = subprocess.run([sys.executable, '-m', 'p3dx_kinematics.apps.p3dx_demo',
                               *arguments]).returncode
        if code:
            say(f'p3dx_demo ended with exit code {code}: no report')
            return code
    return 0


def main(argv=None):
    """Run make report's steps; return the exit code."""
    from p3dx_kinematics.apps import p3dx_report

    arguments = build_argument_parser().parse_args(sys.argv[1:] if argv is None else argv)
    results = Path(arguments.results)
    out = arguments.out or str(results / 'report')
    videos = VideoRenders()
    try:
        if arguments.runs.split():
            folders = arguments.runs.split()
            say('the runs given: ' + ' '.join(folders))
        else:
            runs, missing = choose_runs(results, arguments.fresh)
            load_runs(runs.values())  # the runs kept are runs, before anything is made
            videos.add(str(runs[s]) for s in SCENARIOS if s in runs and s not in missing)
            if missing:
                code = make_runs(results, missing, videos)
                if code:
                    videos.stop()
                    return code
            runs, _missing = choose_runs(results, fresh=False)
            folders = [str(runs[s]) for s in SCENARIOS if s in runs]
            say('the newest run of each scenario: ' + ', '.join(
                f'{Path(folder).parent.name}/{Path(folder).name}' for folder in folders))
        load_runs(folders)  # every folder a run, before any video is rendered
        videos.add(folders)
        videos.wait()
    except InputError as error:
        videos.stop()
        print(f'{PROG}: error: {error}', file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        videos.stop()
        print(f'{PROG}: interrupted', file=sys.stderr)
        return 130
    report_arguments = [*folders, '--out', out]
    if arguments.lang:
        report_arguments += ['--lang', arguments.lang]
    return p3dx_report.main(report_arguments)


if __name__ == '__main__':
    sys.exit(main())
