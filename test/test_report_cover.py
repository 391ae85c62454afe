"""The student's part of the report: the cover from report.yaml or options, their notes."""

from handin_runs import profile_run, teleop_run, write_png
from optional_imports import pypdf
from p3dx_kinematics.apps.p3dx_report import main
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.cover import markdown_blocks, read_config
from p3dx_kinematics.handin.report_blocks import (BulletList, Equation, Figure, Heading,
                                                  Paragraph, Preformatted)
import pytest

REPORT_YAML = """\
title: Cinemática del P3-DX
course: Robótica (IELE 3338)
authors: [Ana Pérez, Luis Gómez]
group: 7
date: 2019-03-12
notes: notes
"""


def pdf_text(path):
    return '\n'.join(page.extract_text() for page in pypdf().PdfReader(path).pages)


@pytest.fixture
def results(tmp_path):
    """Return a results folder with a profile run, the student's report.yaml and a note."""
    folder = tmp_path / 'results'
    profile_run(folder / 'profile' / '20261215-100000')
    (folder / 'report.yaml').write_text(REPORT_YAML)
    (folder / 'notes').mkdir()
    (folder / 'notes' / 'intro.md').write_text(
        '# Objetivo\n\nMedimos el **error** de posición.\n\n- primero el perfil\n'
        '- luego la meta\n')
    return folder


def test_the_cover_comes_from_the_report_yaml_beside_the_runs(results):
    out = results / 'report'
    assert main([str(results / 'profile' / '20261215-100000'), '--out', str(out)]) == 0
    first = pypdf().PdfReader(out / 'report.pdf').pages[0].extract_text()
    for field in ('Cinemática del P3-DX', 'Curso: Robótica (IELE 3338)',
                  'Autores: Ana Pérez, Luis Gómez', 'Grupo: 7', 'Fecha: 12 de marzo de 2019'):
        assert field in first
    # page 1 lists the run, by a path relative to the report, with its date
    assert '../profile/20261215-100000' in first and '2026-12-15 10:00:00' in first
    text = pdf_text(out / 'report.pdf')
    assert str(results) not in text and '/tmp' not in text
    assert 'Medimos el error de posición.' in text  # the note, its ** marks taken away
    markdown = (out / 'report.md').read_text()
    assert 'Medimos el **error** de posición.' in markdown and '- luego la meta' in markdown


def test_options_win_over_the_report_yaml(results):
    out = results / 'report'
    assert main([str(results / 'profile' / '20261215-100000'), '--out', str(out),
                 '--author', 'Eva Ruiz', '--author', 'Juan Díaz', '--group', '3']) == 0
    first = pypdf().PdfReader(out / 'report.pdf').pages[0].extract_text()
    assert 'Autores: Eva Ruiz, Juan Díaz' in first and 'Grupo: 3' in first
    assert 'Curso: Robótica (IELE 3338)' in first  # not given: from the file


def test_missing_fields_and_notes_are_marked_placeholders_never_invented(tmp_path):
    run = teleop_run(tmp_path / 'teleop' / 'a')
    out = tmp_path / 'report'
    assert main([str(run), '--out', str(out)]) == 0
    text = pdf_text(out / 'report.pdf')
    assert '[por completar: --course o «course:» en report.yaml]' in text
    for what in ('la introducción', 'el análisis del punto 2', 'las conclusiones'):
        assert f'[Por escribir por los autores] {what}: escríbala en' in text
    markdown = (out / 'report.md').read_text()
    assert markdown.count('> **[Por escribir por los autores]') == 3


def test_a_note_folder_gives_each_point_its_analysis(tmp_path):
    run = teleop_run(tmp_path / 'teleop' / 'a')
    notes = tmp_path / 'mis_notas'
    notes.mkdir()
    (notes / 'point2.md').write_text('Las flechas resultaron las más naturales.\n')
    out = tmp_path / 'report'
    assert main([str(run), '--out', str(out), '--notes', str(notes), '--lang', 'en']) == 0
    markdown = (out / 'report.md').read_text()
    analysis = markdown.split('### Analysis', 1)[1]
    assert analysis.lstrip().startswith('Las flechas resultaron las más naturales.')
    assert '[To be written by the authors] the introduction: write it in mis_notas/intro.md' \
        in markdown


def test_the_notes_markdown_becomes_report_blocks(tmp_path):
    write_png(tmp_path / 'foto.png')
    blocks = markdown_blocks(
        '## Montaje\n\nUn *párrafo*\nen dos líneas.\n\n1. uno\n2. dos\n\n```\nx = 1\n```\n\n'
        '$$ v = k_\\rho \\rho $$\n\n![El robot](foto.png)\n', tmp_path / 'intro.md')
    assert blocks == [Heading(3, 'Montaje'), Paragraph('Un *párrafo* en dos líneas.', True),
                      BulletList(('uno', 'dos')), Preformatted('x = 1'),
                      Equation('v = k_\\rho \\rho'), Figure(tmp_path / 'foto.png', 'El robot')]


def test_a_picture_the_note_names_must_exist(tmp_path):
    with pytest.raises(InputError, match=r'intro.md: line 3: no picture "falta.png"'):
        markdown_blocks('Texto.\n\n![x](falta.png)\n', tmp_path / 'intro.md')


def test_a_malformed_report_yaml_is_one_line_with_the_file_and_line(tmp_path, capsys):
    run = profile_run(tmp_path / 'results' / 'profile' / 'a')
    config = tmp_path / 'results' / 'report.yaml'
    config.write_text('title: ok\nauthors: [Ana\n')
    assert main([str(run), '--out', str(tmp_path / 'report')]) == 2
    error = capsys.readouterr().err
    assert error.startswith(f'p3dx_report: error: {config}: line ') and 'not valid YAML' in error
    assert error.count('\n') == 1
    assert not (tmp_path / 'report').exists()


def test_an_unknown_key_names_the_keys_expected(tmp_path):
    config = tmp_path / 'report.yaml'
    config.write_text('titel: typo\n')
    with pytest.raises(InputError, match='unknown key "titel" .expected title, course'):
        read_config(config)


def test_a_config_named_on_the_command_line_is_used(tmp_path):
    run = profile_run(tmp_path / 'runs' / 'profile' / 'a')
    config = tmp_path / 'elsewhere.yaml'
    config.write_text('title: Otro título\nlang: en\n')
    out = tmp_path / 'report'
    assert main([str(run), '--out', str(out), '--config', str(config)]) == 0
    first = pypdf().PdfReader(out / 'report.pdf').pages[0].extract_text()
    assert 'Otro título' in first and 'Course:' in first  # lang: en from the file
