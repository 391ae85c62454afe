"""
The workshop report of saved runs: ``report.md`` (figures linked) and ``report.pdf``.

Page 1 is the cover (the student's title, course, authors, group, date: ``cover``) and the
list of the runs shown (folders relative to the report, run names, dates, outcomes). Then
the introduction, and the runs grouped by scenario in the workshop's order (point 1
pose_calculator, 2 teleop, 3 profile, 4 go_to_pose): each scenario gets its task, each run
its parameters, equations, metrics and figures (``report_point1`` ... ``report_point4``),
a scenario given with several runs a comparison (``compare``), and each point the
student's analysis; the conclusions close it. The student's texts are their notes, or
marked placeholders where they have not written them yet.

Everything is in the language chosen (``language``: the catalogues), the default the
course's, Spanish. Every file is written through the results writer (temporary file, then
``os.replace``): first the figures the report draws itself (comparisons, the speed window,
the sweeps), then the PDF and the Markdown, so a failure leaves no half-written report.
No rclpy.
"""

from collections import OrderedDict

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin import compare, report_point1, report_point2, report_point3, \
    report_point4
from p3dx_kinematics.handin.cover import cover_fields, note_blocks, ReportConfig
from p3dx_kinematics.handin.language import _, DEFAULT_LANGUAGE, use_language
from p3dx_kinematics.handin.report_blocks import Cover, Heading, Paragraph, Table, to_markdown
from p3dx_kinematics.handin.report_point4 import sweep_source_path
from p3dx_kinematics.handin.report_sections import (events_table, figure_blocks, metrics_table,
                                                    outcome_text, point_title, ReportContext,
                                                    run_date, run_header, run_label,
                                                    scenario_sort_key, task_blocks)
from p3dx_kinematics.handin.report_tasks import TASKS
from p3dx_kinematics.runs.writer import ResultsWriter

MARKDOWN_NAME = 'report.md'
PDF_NAME = 'report.pdf'
FIGURE_DPI = 150


def group_by_scenario(runs):
    """Return an OrderedDict scenario → runs, scenarios in the workshop's order."""
    groups = OrderedDict()
    for scenario in sorted({run.scenario for run in runs}, key=scenario_sort_key):
        groups[scenario] = [run for run in runs if run.scenario == scenario]
    return groups


def comparison_figure_name(scenario):
    """Return the file name of a scenario's comparison figure."""
    return f'compare_{scenario}.png'


def report_title(config):
    """Return the report's title: the student's, else the workshop's name."""
    return config.title or _('Workshop 2: kinematics of mobile robots (Pioneer P3-DX)')


def runs_table(groups, context):
    """Return the table of page 1: every run shown, its folder, name, date and outcome."""
    rows = tuple((str(TASKS[s].point) if s in TASKS else '–', s, run_label(run),
                  context.shown_path(run.folder), run_date(run),
                  outcome_text(run.metrics, detail=False))
                 for s, group in groups.items() for run in group)
    return Table((_('point'), _('scenario'), _('run name'),
                  _('run folder (relative to this report)'), _('saved'), _('outcome')), rows)


def how_the_runs_were_made():
    """Return the paragraph on the software that made the runs (neutral, factual)."""
    return Paragraph(_(
        'The runs were made with ROS 2 Jazzy nodes of the package p3dx_kinematics (simulator, '
        'profile_follower, go_to_pose, teleop_keyboard with speed_gui, path_plotter) driving a '
        'simulated Pioneer P3-DX, run together by p3dx_demo or ros2 launch (the same nodes, '
        'the same numbers). The simulator p3dx_sim is a physics model (pymunk: mass, motor '
        'limits, tyre friction) in the place of the course’s V-REP scene; its motor model '
        '“vrep” means motors that follow their commands at once, as V-REP’s do. Inputs come '
        'from resources/, each run is saved in results/<scenario>/<time>[_<name>]/. The '
        'original assignment’s scripts were written for ROS 1 and V-REP; what the nodes do '
        'differently is said where it matters.'))


def build_blocks(runs, context, config=None):
    """
    Return the report's blocks (in the language in force); fill ``context.figures``.

    ``context`` is a ReportContext (the report's folder, the sweep page); ``config`` the
    student's ReportConfig (cover and notes; default: none given).
    """
    config = config or ReportConfig()
    groups = group_by_scenario(runs)
    blocks = [
        Cover(report_title(config), cover_fields(config)),
        Heading(3, _('Runs shown in this report')),
        runs_table(groups, context),
        Paragraph(_('Every number below is read from these folders (their metrics JSON and '
                    'trajectory CSV) or computed again by the library that produced it; the '
                    'equations are those of the modules that ran.')),
    ]
    if 'teleop' not in groups:
        blocks.append(Paragraph(_(
            'Point 2 (driving with the keyboard) is driven by hand, so this report has no run '
            'of it yet: drive with p3dx_demo teleop gui:=true, then make report again (it '
            'takes the newest run of each scenario in results/).')))
    blocks += [Heading(2, _('Introduction')), *note_blocks(config, 'intro'),
               Heading(3, _('How the runs were made')), how_the_runs_were_made()]
    for scenario, group in groups.items():
        blocks.append(Heading(2, point_title(scenario)))
        blocks += task_blocks(scenario)
        for run in group:
            if len(group) > 1:
                blocks.append(Heading(3, _('Run {name}').format(name=run.name)))
            blocks += run_blocks(run, context)
        if len(group) > 1:
            name = comparison_figure_name(scenario)
            context.figures[name] = compare.comparison_figure(group)
            blocks += compare.comparison_blocks(group, context.out_dir / name)
        if scenario in TASKS:
            blocks += [Heading(3, _('Analysis')), *note_blocks(config, TASKS[scenario].point)]
    blocks += [Heading(2, _('Conclusions')), *note_blocks(config, 'conclusions')]
    return blocks


def footer_text(config):
    """Return the discreet footer of every page: the title and the authors."""
    parts = [report_title(config)]
    if config.authors:
        parts.append(', '.join(config.authors))
    return ' · '.join(parts)


def write_report(runs, out_dir, sweep_path=None, lang=DEFAULT_LANGUAGE, config=None):
    """
    Write the report's own figures, ``report.pdf`` and ``report.md`` into ``out_dir``.

    ``lang`` is the language ('es', 'en'), ``config`` the student's ReportConfig. Returns
    ``{'markdown': path, 'pdf': path, 'figures': [paths]}``. Raises InputError (from the
    results writer) when ``out_dir`` cannot be written, or naming the run whose metrics
    lack what its section needs; nothing of the report is written then.
    """
    from p3dx_kinematics.handin.report_pdf import to_pdf

    config = config or ReportConfig()
    writer = ResultsWriter(out_dir)
    out_dir = writer.results_dir
    if sweep_path is None:
        sweep_path = sweep_source_path()
    context = ReportContext(out_dir=out_dir, sweep_path=sweep_path)
    with use_language(lang):
        blocks = build_blocks(runs, context, config)
        markdown = to_markdown(blocks, out_dir)
        problem = writer.check_writable()
        if problem:
            raise InputError(problem)
        written = []
        for name, figure in context.figures.items():
            if isinstance(figure, bytes):
                written.append(writer.write_bytes(name, figure))
            else:
                written.append(writer.write_figure(name, figure, dpi=FIGURE_DPI))
        title = report_title(config)
        pdf = to_pdf(blocks, title, footer_text(config), out_dir)
    return {'pdf': writer.write_bytes(PDF_NAME, pdf),
            'markdown': writer.write_text(MARKDOWN_NAME, markdown),
            'figures': written}


def run_blocks(run, context):
    """Return the blocks of one run's section (without its heading)."""
    bodies = {'pose_calculator': report_point1.pose_calculator_blocks,
              'teleop': report_point2.teleop_blocks,
              'profile': report_point3.profile_blocks,
              'go_to_pose': report_point4.go_to_pose_blocks}
    blocks = [run_header(run, context)]
    if run.scenario in bodies:
        blocks += bodies[run.scenario](run, context)
    if run.scenario != 'pose_calculator':
        blocks += [Heading(3, _('Metrics')), metrics_table(run.metrics)]
        events = run.metrics.get('events') or []
        if events and run.scenario != 'teleop':  # teleop's keys have a section of their own
            blocks.append(events_table(events))
    figures = figure_blocks(run)
    if figures:
        blocks += [Heading(3, _('Figures')), *figures]
    return blocks
