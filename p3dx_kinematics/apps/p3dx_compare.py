"""
``p3dx_compare RUN_DIR RUN_DIR... [--out DIR]``: several runs of one scenario side by side.

Writes ``compare_<scenario>.png`` (paths in frame I, the position error and, for
go_to_pose, the distance to the goal over simulation time) and ``compare_<scenario>.md``
(the metrics table and the figure) into ``--out`` (default ``./compare``), in the language
of ``--lang`` (default ``es``, as p3dx_report). Runs of different scenarios are refused.
A user mistake prints one line ``p3dx_compare: error: ...`` on stderr and exits with
code 2.
"""

import sys

from p3dx_kinematics.apps.cli_support import OneLineArgumentParser, run_on_runs
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin import compare
from p3dx_kinematics.handin.language import DEFAULT_LANGUAGE, LANGUAGES, use_language
from p3dx_kinematics.handin.report_blocks import to_markdown
from p3dx_kinematics.runs.writer import ResultsWriter


def build_argument_parser():
    """Return the command-line parser of p3dx_compare."""
    parser = OneLineArgumentParser(
        prog='p3dx_compare',
        description='Overlay the paths and error curves of several saved runs of one '
                    'scenario, with a table of their metrics (PNG and Markdown).',
        epilog='Example: p3dx_compare results/go_to_pose/*_fast results/go_to_pose/*_slow '
               '--out results/compare. p3dx_report includes the same comparison when '
               'given several runs of one scenario.')
    parser.add_argument('runs', nargs='+', metavar='RUN_DIR',
                        help='run folders of one scenario (at least two)')
    parser.add_argument('--out', default='compare', metavar='DIR',
                        help='folder of compare_<scenario>.png and .md (default: ./compare)')
    parser.add_argument('--lang', choices=LANGUAGES, default=DEFAULT_LANGUAGE,
                        help=f'language of the figure and the table (default '
                             f'{DEFAULT_LANGUAGE})')
    return parser


def write_comparison(runs, out_dir, lang=DEFAULT_LANGUAGE):
    """Write ``compare_<scenario>.png`` and ``.md`` into ``out_dir``; return both paths."""
    scenario = compare.check_same_scenario(runs)
    writer = ResultsWriter(out_dir)
    problem = writer.check_writable()
    if problem:
        raise InputError(problem)
    with use_language(lang):
        figure = compare.comparison_figure(runs)
        png = writer.write_figure(f'compare_{scenario}.png', figure, dpi=150)
        markdown = to_markdown(compare.comparison_blocks(runs, png), writer.results_dir)
    return png, writer.write_text(f'compare_{scenario}.md', markdown)


def main(argv=None):
    """Run p3dx_compare; return the exit code (0, or 2 for a user mistake)."""
    arguments = build_argument_parser().parse_args(sys.argv[1:] if argv is None else argv)
    code, done = run_on_runs('p3dx_compare', arguments.runs,
                             lambda runs: write_comparison(runs, arguments.out,
                                                           arguments.lang))
    if code:
        return code
    runs, (png, markdown) = done
    print(f'p3dx_compare: {len(runs)} runs -> {png} and {markdown}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
