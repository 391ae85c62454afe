"""
The student's part of the report: the cover's fields and their own words (notes).

The cover (title, course, authors, group, date) comes from the command line
(``--title --course --author --group --date``) or from a ``report.yaml`` (``--config
FILE``, or ``report.yaml`` in the results folder that holds the runs); a field given on
the command line wins over the file. The notes are Markdown files the student writes in a
folder (``--notes DIR``, or ``notes:`` in report.yaml, relative to it): ``intro.md``,
``point1.md`` ... ``point4.md``, ``conclusions.md``. The report shows each where it
belongs, and a clearly marked placeholder where one is missing: it never writes an
introduction, an analysis or conclusions in the student's name.

The notes' Markdown: paragraphs, ``#`` headings, ``-``/``*`` and ``1.`` lists, fenced
code, ``$$...$$`` equations (matplotlib mathtext) and ``![caption](picture.png)`` (a path
relative to the notes folder). A mistake (a malformed report.yaml, an unknown key, a
picture that is not there) is an InputError naming the file, the line and what was
expected. No rclpy.
"""

from dataclasses import dataclass, replace
import datetime
from pathlib import Path
import re

from p3dx_kinematics.errors import InputError, quote_input
from p3dx_kinematics.handin.language import _, long_date, N_, today
from p3dx_kinematics.handin.report_blocks import (BulletList, Equation, Figure, Heading,
                                                  Paragraph, Placeholder, Preformatted)
import yaml

CONFIG_NAME = 'report.yaml'
TEXT_KEYS = ('title', 'course', 'group', 'date', 'lang')
CONFIG_KEYS = TEXT_KEYS + ('authors', 'notes')
NOTE_FILES = {'intro': 'intro.md', 1: 'point1.md', 2: 'point2.md', 3: 'point3.md',
              4: 'point4.md', 'conclusions': 'conclusions.md'}
NOTE_WHAT = {'intro': N_('the introduction'), 'conclusions': N_('the conclusions')}
IMAGE = re.compile(r'!\[([^\]]*)\]\(([^)\s]+)\)$')
LIST_ITEM = re.compile(r'(?:[-*+]|\d+[.)])\s+(.*)$')
HEADING = re.compile(r'(#{1,6})\s+(.*?)\s*#*$')


@dataclass(frozen=True)
class ReportConfig:
    """
    The student's fields: cover (texts, None when not given), notes folder, language.

    ``source`` is the report.yaml they came from (None: the command line only).
    """

    title: str = None
    course: str = None
    authors: tuple = ()
    group: str = None
    date: str = None
    notes: Path = None
    lang: str = None
    source: Path = None

    def overridden_by(self, **given):
        """Return this config with the fields ``given`` that are not None or empty."""
        return replace(self, **{name: value for name, value in given.items()
                                if value not in (None, (), [])})


def _yaml_line(error):
    mark = getattr(error, 'problem_mark', None) or getattr(error, 'context_mark', None)
    return f'line {mark.line + 1}: ' if mark is not None else ''


def read_config(path):
    """
    Read a report.yaml; return its ReportConfig.

    Keys: title, course, authors (a list of names, or one name), group, date, notes (a
    folder, relative to the file), lang. Raises InputError naming the file (and the line)
    for a file that cannot be read, is not a mapping, has an unknown key or a value of the
    wrong kind.
    """
    path = Path(path).expanduser()
    try:
        text = path.read_text(encoding='utf-8')
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f'{path}: cannot read the report configuration '
                         f'({getattr(error, "strerror", None) or error})') from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        problem = getattr(error, 'problem', None) or str(error)
        raise InputError(f'{path}: {_yaml_line(error)}not valid YAML ({problem})') from None
    if document is None:
        return ReportConfig(source=path)
    if not isinstance(document, dict):
        raise InputError(f'{path}: expected keys such as "title: ..." and "authors: [...]", '
                         f'found a {type(document).__name__}')
    unknown = sorted(str(key) for key in document if key not in CONFIG_KEYS)
    if unknown:
        raise InputError(f'{path}: unknown key {quote_input(unknown[0])} (expected '
                         f'{", ".join(CONFIG_KEYS)})')
    fields = {}
    for key in TEXT_KEYS:
        value = document.get(key)
        if value is None:
            continue
        if isinstance(value, datetime.date):
            value = value.isoformat()
        if isinstance(value, (dict, list, bool)):
            raise InputError(f'{path}: {key}: expected a text, got {quote_input(value)}')
        fields[key] = str(value).strip()
    authors = document.get('authors')
    if authors is not None:
        if isinstance(authors, str):
            authors = [authors]
        if not isinstance(authors, list) or not all(isinstance(a, (str, int)) for a in authors):
            raise InputError(f'{path}: authors: expected a list of names, e.g. '
                             'authors: [Ana Pérez, Luis Gómez]')
        fields['authors'] = tuple(str(a).strip() for a in authors if str(a).strip())
    notes = document.get('notes')
    if notes is not None:
        if not isinstance(notes, str):
            raise InputError(f'{path}: notes: expected a folder name, got {quote_input(notes)}')
        fields['notes'] = (path.parent / notes).resolve()
    return ReportConfig(source=path, **fields)


def find_config(runs):
    """Return the report.yaml of the results folder that holds all ``runs``, or None."""
    roots = {run.folder.parent.parent for run in runs}
    if len(roots) != 1:
        return None
    candidate = roots.pop() / CONFIG_NAME
    return candidate if candidate.is_file() else None


def cover_date(text):
    """Return the cover's date: today (long form) when None, an ISO date in long form."""
    if not text:
        return long_date(today())
    try:
        return long_date(datetime.date.fromisoformat(text))
    except ValueError:
        return text


def cover_fields(config):
    """Return the cover's ``(label, value)`` pairs; a field not given is a Placeholder."""
    def field(label, value, option, key):
        if value:
            return (label, value)
        return (label, Placeholder(_('to fill in: {option} or “{key}:” in report.yaml').format(
            option=option, key=key)))

    return (field(_('Course'), config.course, '--course', 'course'),
            field(_('Authors'), ', '.join(config.authors), '--author', 'authors'),
            field(_('Group'), config.group, '--group', 'group'),
            (_('Date'), cover_date(config.date)))


# -- the notes ------------------------------------------------------------------------------

def note_path(config, key):
    """Return the path of the note ``key`` ('intro', 1 ... 4, 'conclusions'), or None."""
    return None if config.notes is None else config.notes / NOTE_FILES[key]


def note_what(key):
    """Return what the note ``key`` holds, in words."""
    if key in NOTE_WHAT:
        return _(NOTE_WHAT[key])
    return _('the analysis of point {point}').format(point=key)


def note_blocks(config, key):
    """Return the blocks of the note ``key``, or a placeholder saying which file to write."""
    path = note_path(config, key)
    if path is not None and path.is_file():
        try:
            text = path.read_text(encoding='utf-8')
        except (OSError, UnicodeDecodeError) as error:
            raise InputError(f'{path}: cannot read ({getattr(error, "strerror", None) or error})'
                             ) from None
        blocks = markdown_blocks(text, path)
        if blocks:
            return blocks
    where = (f'{config.notes.name}/{NOTE_FILES[key]}' if config.notes is not None
             else _('{file} in a notes folder (--notes DIR, or “notes:” in report.yaml)').format(
                 file=NOTE_FILES[key]))
    return [Placeholder(_('[To be written by the authors] {what}: write it in {where} '
                          '(Markdown) and make the report again.').format(
                              what=note_what(key), where=where))]


def _chunks(lines):
    """Yield the blocks of lines of a Markdown text: fenced code and $$ kept whole."""
    chunk, fence = [], None
    for number, line in enumerate(lines, start=1):
        stripped = line.strip()
        if fence is not None:
            chunk.append((number, line))
            if stripped.startswith(fence) and len(chunk) > 1:
                yield chunk
                chunk, fence = [], None
            continue
        if stripped.startswith(('```', '~~~', '$$')) and not chunk:
            fence = stripped[:3] if not stripped.startswith('$$') else '$$'
            chunk.append((number, line))
            if fence == '$$' and stripped.endswith('$$') and len(stripped) > 4:
                yield chunk
                chunk, fence = [], None
            continue
        if not stripped:
            if chunk:
                yield chunk
            chunk = []
            continue
        chunk.append((number, line))
    if chunk:
        yield chunk


def markdown_blocks(text, path):
    """
    Return the report blocks of the Markdown ``text`` of the note at ``path``.

    Raises InputError naming the file and the line for an unclosed fence or a picture
    that is not there.
    """
    blocks = []
    for chunk in _chunks(text.splitlines()):
        first_number, first = chunk[0]
        stripped = first.strip()
        if stripped.startswith(('```', '~~~')):
            if len(chunk) < 2 or not chunk[-1][1].strip().startswith(stripped[:3]):
                raise InputError(f'{path}: line {first_number}: code block not closed '
                                 f'(expected a line {stripped[:3]})')
            blocks.append(Preformatted('\n'.join(line for _n, line in chunk[1:-1])))
            continue
        if stripped.startswith('$$'):
            latex = ' '.join(line.strip() for _n, line in chunk).strip()
            if not (latex.endswith('$$') and len(latex) > 4):
                raise InputError(f'{path}: line {first_number}: equation not closed '
                                 '(expected $$ at its end)')
            blocks.append(Equation(latex[2:-2].strip()))
            continue
        heading = HEADING.match(stripped)
        if heading and len(chunk) == 1:
            blocks.append(Heading(3 if len(heading.group(1)) <= 2 else 4, heading.group(2)))
            continue
        image = IMAGE.match(stripped)
        if image and len(chunk) == 1:
            picture = (path.parent / image.group(2)).resolve()
            if not picture.is_file():
                raise InputError(f'{path}: line {first_number}: no picture '
                                 f'{quote_input(image.group(2))} (a path relative to '
                                 f'{path.parent.name}/)')
            blocks.append(Figure(picture, image.group(1)))
            continue
        if LIST_ITEM.match(stripped):
            items = []
            for _n, line in chunk:
                item = LIST_ITEM.match(line.strip())
                if item:
                    items.append(item.group(1))
                elif items:
                    items[-1] += ' ' + line.strip()
            blocks.append(BulletList(tuple(items)))
            continue
        blocks.append(Paragraph(' '.join(line.strip() for _n, line in chunk), markup=True))
    return blocks
