"""
``p3dx_report RUN_DIR... [--out DIR] [--lang es|en] [cover and notes]``: the workshop report.

Writes ``report.md`` (figures linked by relative paths, a run's ``run.mp4`` linked when it
exists) and ``report.pdf`` (figures embedded) into ``--out`` (default ``./report``), plus
the figures the report draws itself (``compare_<scenario>.png`` for a scenario given with
several runs, ``speed_window.png`` for point 2, ``sweep_<run>.png`` for a go_to_pose run
with its own gains). ``--lang`` chooses the language (default ``es``, the course's). The
cover comes from ``--title --course --author --group --date`` or a ``report.yaml``
(``--config FILE``; else the one in the results folder of the runs, when there is one),
the student's texts from ``--notes DIR`` (``intro.md``, ``point1.md`` ... ``point4.md``,
``conclusions.md``). A user mistake prints one line ``p3dx_report: error: ...`` on stderr
and exits with code 2.
"""

from pathlib import Path
import sys

from p3dx_kinematics.apps.cli_support import EXIT_USAGE, OneLineArgumentParser, run_on_runs
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.cover import find_config, read_config, ReportConfig
from p3dx_kinematics.handin.language import check_language, DEFAULT_LANGUAGE, LANGUAGES
from p3dx_kinematics.handin.report import write_report


def build_argument_parser():
    """Return the command-line parser of p3dx_report."""
    parser = OneLineArgumentParser(
        prog='p3dx_report',
        description='Write the workshop report (Markdown and PDF) of saved run folders: a '
                    'cover, per scenario the task, parameters, equations, gain choice, '
                    'metrics and figures, the authors’ own texts; several runs of one '
                    'scenario are also compared.',
        epilog='Example: p3dx_report results/pose_calculator/latest results/profile/latest '
               'results/go_to_pose/latest --out results/report --author "Ana Pérez"')
    parser.add_argument('runs', nargs='+', metavar='RUN_DIR',
                        help='a run folder (results/<scenario>/<time>[_<name>] or latest)')
    parser.add_argument('--out', default='report', metavar='DIR',
                        help='folder of report.md, report.pdf and the report’s figures '
                             '(created when missing; default: ./report)')
    parser.add_argument('--lang', choices=LANGUAGES, default=None,
                        help=f'language of the report (default: lang of report.yaml, else '
                             f'{DEFAULT_LANGUAGE})')
    parser.add_argument('--config', metavar='FILE', default=None,
                        help='report.yaml with title, course, authors, group, date, notes, '
                             'lang (default: report.yaml in the results folder of the runs)')
    parser.add_argument('--title', default=None, help='title of the report (cover)')
    parser.add_argument('--course', default=None, help='course (cover)')
    parser.add_argument('--author', action='append', default=[], metavar='NAME',
                        help='an author (cover); repeat it for each')
    parser.add_argument('--group', default=None, help='group (cover)')
    parser.add_argument('--date', default=None,
                        help='date of the cover, as it should read or YYYY-MM-DD '
                             '(default: today)')
    parser.add_argument('--notes', metavar='DIR', default=None,
                        help='folder of the authors’ texts: intro.md, point1.md ... '
                             'point4.md, conclusions.md (Markdown)')
    return parser


def report_config(arguments, runs):
    """Return the ReportConfig of the command line over the report.yaml it names or finds."""
    path = arguments.config or find_config(runs)
    config = read_config(path) if path else ReportConfig()
    config = config.overridden_by(
        title=arguments.title, course=arguments.course, authors=tuple(arguments.author),
        group=arguments.group, date=arguments.date, lang=arguments.lang,
        notes=Path(arguments.notes).resolve() if arguments.notes else None)
    if config.notes is not None and not config.notes.is_dir():
        raise InputError(f'{config.notes}: no such notes folder (expected a folder with '
                         'intro.md, point1.md ... conclusions.md)')
    if config.lang:
        try:
            check_language(config.lang)
        except InputError as error:
            raise InputError(f'{config.source}: lang: {error}') from None
    return config


def main(argv=None):
    """Run p3dx_report; return the exit code (0, or 2 for a user mistake)."""
    arguments = build_argument_parser().parse_args(sys.argv[1:] if argv is None else argv)

    def work(runs):
        config = report_config(arguments, runs)
        return write_report(runs, arguments.out, lang=config.lang or DEFAULT_LANGUAGE,
                            config=config)

    try:
        code, done = run_on_runs('p3dx_report', arguments.runs, work)
    except ImportError as error:
        print(f'p3dx_report: error: the report needs fpdf2, uharfbuzz and Babel ({error}); '
              'install them with pip install -r requirements.txt', file=sys.stderr)
        return EXIT_USAGE
    if code:
        return code
    runs, written = done
    print(f'p3dx_report: {len(runs)} run(s) -> {written["pdf"]} and {written["markdown"]}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
