"""
``p3dx_report RUN_DIR... [--out DIR]``: the workshop report of saved run folders.

Writes ``report.md`` (figures linked by relative paths, a run's ``run.mp4`` linked when it
exists) and ``report.pdf`` (figures embedded) into ``--out`` (default ``./report``), plus
``compare_<scenario>.png`` for every scenario given with several runs. A user mistake
prints one line ``p3dx_report: error: ...`` on stderr and exits with code 2.
"""

import sys

from p3dx_kinematics.apps.cli_support import EXIT_USAGE, OneLineArgumentParser, run_on_runs
from p3dx_kinematics.handin.report import write_report


def build_argument_parser():
    """Return the command-line parser of p3dx_report."""
    parser = OneLineArgumentParser(
        prog='p3dx_report',
        description='Write the workshop report (Markdown and PDF) of saved run folders: per '
                    'scenario the task, parameters, equations, gain choice, metrics and '
                    'figures; several runs of one scenario are also compared.',
        epilog='Example: p3dx_report results/pose_calculator/latest results/profile/latest '
               'results/go_to_pose/latest --out results/report')
    parser.add_argument('runs', nargs='+', metavar='RUN_DIR',
                        help='a run folder (results/<scenario>/<time>[_<name>] or latest)')
    parser.add_argument('--out', default='report', metavar='DIR',
                        help='folder of report.md, report.pdf and the comparison figures '
                             '(created when missing; default: ./report)')
    return parser


def main(argv=None):
    """Run p3dx_report; return the exit code (0, or 2 for a user mistake)."""
    arguments = build_argument_parser().parse_args(sys.argv[1:] if argv is None else argv)
    try:
        code, done = run_on_runs('p3dx_report', arguments.runs,
                                 lambda runs: write_report(runs, arguments.out))
    except ImportError as error:
        print(f'p3dx_report: error: the PDF needs fpdf2 and uharfbuzz ({error}); install them '
              'with pip install fpdf2==2.8.9 uharfbuzz==0.57.0', file=sys.stderr)
        return EXIT_USAGE
    if code:
        return code
    runs, written = done
    print(f'p3dx_report: {len(runs)} run(s) -> {written["pdf"]} and {written["markdown"]}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
