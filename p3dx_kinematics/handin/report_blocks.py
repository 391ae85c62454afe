"""
The pieces a report is made of, and their Markdown form.

A report is a list of blocks: the cover, headings, paragraphs, equations (LaTeX in the
subset that matplotlib's mathtext draws, so the same text serves the Markdown ``$$...$$``
and the PDF's rendered image), tables, preformatted text, figures (paths of PNG files) and
placeholders (what the student still has to write). ``report_pdf`` lays the same blocks
out as a PDF. Every path is shown relative to the report's folder. No rclpy, no
matplotlib here.
"""

from dataclasses import dataclass
import os
from pathlib import Path


@dataclass(frozen=True)
class Heading:
    """A section title; ``level`` 1 is the report's title, 2 a scenario, 3 a subsection."""

    level: int
    text: str


@dataclass(frozen=True)
class Paragraph:
    """
    Running text (Unicode).

    With ``markup`` (the student's notes) ``**bold**`` and ``*italic*`` are Markdown: kept
    in report.md, shown as plain text in the PDF; without it, asterisks are text.
    """

    text: str
    markup: bool = False


@dataclass(frozen=True)
class Cover:
    """
    The title page: the title, the fields below it, ``(label, value)`` pairs in order.

    A value is a text, or a Placeholder for a field still to fill in.
    """

    title: str
    fields: tuple


@dataclass(frozen=True)
class Placeholder:
    """A marked gap the student fills in: ``text`` says what goes here and from which file."""

    text: str


@dataclass(frozen=True)
class BulletList:
    """An unordered list: ``items`` are texts (Markdown markup as in a marked Paragraph)."""

    items: tuple


@dataclass(frozen=True)
class Equation:
    """One displayed equation, LaTeX in the mathtext subset (no matrices, no environments)."""

    latex: str


@dataclass(frozen=True)
class Table:
    """
    A table: ``header`` a tuple of column titles, ``rows`` tuples of cell texts.

    ``highlight`` holds the indexes of rows to set off (bold, shaded): this run's row.
    """

    header: tuple
    rows: tuple
    highlight: tuple = ()


@dataclass(frozen=True)
class Preformatted:
    """Monospaced text kept line by line (the step-by-step working of pose_calculator)."""

    text: str


@dataclass(frozen=True)
class Figure:
    """A PNG figure at ``path`` with its caption, ``width`` a fraction of the text column."""

    path: Path
    caption: str
    width: float = 1.0


@dataclass(frozen=True)
class Link:
    """A file the report points to but does not embed (a run's video): ``text`` and ``path``."""

    text: str
    path: Path


def relative_path(path, out_dir):
    """Return ``path`` relative to ``out_dir`` with forward slashes (links, file names)."""
    return Path(os.path.relpath(Path(path).resolve(), Path(out_dir).resolve())).as_posix()


def _cell(text):
    return str(text).replace('|', '\\|').replace('\n', ' ')


def _cover_markdown(block):
    lines = [f'# {block.title}', '']
    for label, value in block.fields:
        shown = f'*[{value.text}]*' if isinstance(value, Placeholder) else value
        lines.append(f'**{label}:** {shown}  ')
    return '\n'.join(lines).rstrip()


def _table_markdown(block):
    def row_text(row, index):
        cells = [_cell(c) for c in row]
        if index in block.highlight:
            cells = [f'**{c}**' if c else c for c in cells]
        return '| ' + ' | '.join(cells) + ' |'

    lines = ['| ' + ' | '.join(_cell(h) for h in block.header) + ' |',
             '|' + '---|' * len(block.header)]
    lines.extend(row_text(row, index) for index, row in enumerate(block.rows))
    return '\n'.join(lines)


def to_markdown(blocks, out_dir):
    """Return the Markdown text of ``blocks``; file links are relative to ``out_dir``."""
    parts = []
    for block in blocks:
        if isinstance(block, Cover):
            parts.append(_cover_markdown(block))
        elif isinstance(block, Heading):
            parts.append('#' * block.level + ' ' + block.text)
        elif isinstance(block, Paragraph):
            parts.append(block.text)
        elif isinstance(block, Placeholder):
            parts.append(f'> **{block.text}**')
        elif isinstance(block, BulletList):
            parts.append('\n'.join(f'- {item}' for item in block.items))
        elif isinstance(block, Equation):
            parts.append(f'$$\n{block.latex}\n$$')
        elif isinstance(block, Table):
            parts.append(_table_markdown(block))
        elif isinstance(block, Preformatted):
            parts.append('```text\n' + block.text.rstrip('\n') + '\n```')
        elif isinstance(block, Figure):
            parts.append(f'![{block.caption}]({relative_path(block.path, out_dir)})\n\n'
                         f'*{block.caption}*')
        elif isinstance(block, Link):
            parts.append(f'[{block.text}]({relative_path(block.path, out_dir)})')
        else:
            raise TypeError(f'not a report block: {block!r}')
    return '\n\n'.join(parts) + '\n'
