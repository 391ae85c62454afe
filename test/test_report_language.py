"""The report's languages: every message translated, a Spanish report without English."""

from pathlib import Path
import re

from babel.messages.extract import extract_from_dir
from babel.messages.pofile import read_po
from handin_runs import go_to_pose_run, profile_run, teleop_run
from optional_imports import pypdf
from p3dx_kinematics.apps import pose_calculator
from p3dx_kinematics.apps.p3dx_report import main
from p3dx_kinematics.handin import language
from p3dx_kinematics.handin.cover import ReportConfig
from p3dx_kinematics.handin.report import build_blocks
from p3dx_kinematics.handin.report_blocks import Heading
from p3dx_kinematics.handin.report_sections import ReportContext, USER_ENDINGS
from p3dx_kinematics.runs.recording import ENDED_BY_USER_REASONS
from p3dx_kinematics.runs.run_folder import load_run
import pytest

PACKAGE = Path(language.__file__).resolve().parent.parent
PLACEHOLDER = re.compile(r'(?<!\{)\{(\w+)\}(?!\})')


def code_messages():
    """Return the msgids the hand-in code marks (``_``, ``N_``), as Babel extracts them."""
    messages = set()
    for _file, _line, message, _comments, _context in extract_from_dir(
            str(PACKAGE), method_map=[('**.py', 'python')]):
        messages.update(message if isinstance(message, tuple) else (message,))
    return {message for message in messages if message}


def spanish_catalogue():
    with open(language.catalogue_path('es'), 'rb') as stream:
        return {message.id: message for message in read_po(stream) if message.id}


def test_every_message_of_the_code_has_a_spanish_translation():
    catalogue = spanish_catalogue()
    missing = sorted(m for m in code_messages()
                     if m not in catalogue or not catalogue[m].string
                     or catalogue[m].fuzzy)
    assert not missing, f'{len(missing)} messages without a Spanish translation: {missing[:5]}'


def test_the_catalogue_holds_no_message_the_code_lost():
    stale = sorted(set(spanish_catalogue()) - code_messages())
    assert not stale, f'messages no code uses any more: {stale[:5]}'


def test_each_translation_keeps_the_placeholders_of_its_message():
    for msgid, message in spanish_catalogue().items():
        assert set(PLACEHOLDER.findall(msgid)) == set(PLACEHOLDER.findall(message.string)), \
            msgid


def test_the_catalogue_is_package_data_of_both_installs():
    setup = (PACKAGE.parent / 'setup.py').read_text()
    assert "'handin/locale/*/LC_MESSAGES/*.po'" in setup
    assert language.catalogue_path('es').is_file()


def test_messages_follow_the_language_in_force_and_english_is_the_source():
    assert language._('Conclusions') == 'Conclusions'
    with language.use_language('es'):
        assert language._('Conclusions') == 'Conclusiones'
        assert language.current_language() == 'es'
        with language.use_language('en'):
            assert language._('Conclusions') == 'Conclusions'
        assert language.long_date(__import__('datetime').date(2019, 3, 12)) == \
            '12 de marzo de 2019'
    assert language.current_language() == 'en'


def test_an_unknown_language_is_refused():
    with pytest.raises(language.InputError, match="language 'fr': expected one of es, en"):
        language.translations('fr')


def test_the_reasons_a_user_ends_a_run_are_messages_of_the_report():
    assert set(USER_ENDINGS) == set(ENDED_BY_USER_REASONS)


@pytest.fixture
def every_section(tmp_path):
    """Run folders of the four points, two go_to_pose runs (default and own gains)."""
    results = tmp_path / 'results'
    assert pose_calculator.main(['--results-dir', str(results)]) == 0
    return [results / 'pose_calculator' / 'latest',
            teleop_run(results / 'teleop' / '20261215-090000_mine'),
            profile_run(results / 'profile' / '20261215-091000'),
            go_to_pose_run(results / 'go_to_pose' / '20261215-092000', k_rho=2.0,
                           k_alpha=20.0, k_beta=-3.0),
            go_to_pose_run(results / 'go_to_pose' / '20261215-093000_k3', k_rho=3.0,
                           k_alpha=20.0, k_beta=-3.0)]


def english_headings(folders, out_dir):
    runs = [load_run(folder) for folder in folders]
    with language.use_language('en'):
        blocks = build_blocks(runs, ReportContext(out_dir=out_dir), ReportConfig())
    return {block.text for block in blocks if isinstance(block, Heading)}


def pdf_lines(path):
    return [line.strip() for page in pypdf().PdfReader(path).pages
            for line in page.extract_text().splitlines()]


def test_a_spanish_report_has_no_english_heading(tmp_path, every_section):
    out = tmp_path / 'report'
    assert main([str(folder) for folder in every_section] + ['--out', str(out)]) == 0
    lines = pdf_lines(out / 'report.pdf')
    headings = english_headings(every_section, out)
    assert len(headings) > 20
    assert not headings & set(lines), sorted(headings & set(lines))
    text = '\n'.join(lines)
    for spanish in ('Introducción', 'Punto 2: Teleoperación con el teclado', 'Enunciado',
                    'La interfaz de conducción', 'Cómo se justifican las ganancias',
                    'Conclusiones'):
        assert spanish in text


def test_lang_en_gives_the_english_report(tmp_path, every_section):
    out = tmp_path / 'report'
    assert main([str(folder) for folder in every_section] + ['--out', str(out),
                                                             '--lang', 'en']) == 0
    lines = set(pdf_lines(out / 'report.pdf'))
    assert {'Introduction', 'Conclusions', 'The driving interface'} <= lines
    assert not {'Introducción', 'Conclusiones'} & lines
    markdown = (out / 'report.md').read_text()
    assert '## Point 4: Driving to a goal pose with a polar control law (go_to_pose)' \
        in markdown
