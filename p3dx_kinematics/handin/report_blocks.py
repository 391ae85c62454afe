"""
The pieces a report is made of, and their Markdown form.

A report is a list of blocks: headings, paragraphs, equations (LaTeX in the subset that
matplotlib's mathtext draws, so the same text serves the Markdown ``$$...$$`` and the
PDF's rendered image), tables, preformatted text and figures (paths of PNG files).
``report_pdf`` lays the same blocks out as a PDF. No rclpy, no matplotlib here.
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
    """Running text (Unicode; ``**bold**`` is not interpreted)."""

    text: str


@dataclass(frozen=True)
class Equation:
    """One displayed equation, LaTeX in the mathtext subset (no matrices, no environments)."""

    latex: str


@dataclass(frozen=True)
class Table:
    """A table: ``header`` a tuple of column titles, ``rows`` tuples of cell texts."""

    header: tuple
    rows: tuple


@dataclass(frozen=True)
class Preformatted:
    """Monospaced text kept line by line (the step-by-step working of pose_calculator)."""

    text: str


@dataclass(frozen=True)
class Figure:
    """A PNG figure at ``path`` with its caption."""

    path: Path
    caption: str


@dataclass(frozen=True)
class Link:
    """A file the report points to but does not embed (a run's video): ``text`` and ``path``."""

    text: str
    path: Path


def _relative(path, out_dir):
    """Return ``path`` relative to ``out_dir`` with forward slashes (Markdown links)."""
    return Path(os.path.relpath(Path(path).resolve(), Path(out_dir).resolve())).as_posix()


def _cell(text):
    return str(text).replace('|', '\\|').replace('\n', ' ')


def to_markdown(blocks, out_dir):
    """Return the Markdown text of ``blocks``; file links are relative to ``out_dir``."""
    parts = []
    for block in blocks:
        if isinstance(block, Heading):
            parts.append('#' * block.level + ' ' + block.text)
        elif isinstance(block, Paragraph):
            parts.append(block.text)
        elif isinstance(block, Equation):
            parts.append(f'$$\n{block.latex}\n$$')
        elif isinstance(block, Table):
            lines = ['| ' + ' | '.join(_cell(h) for h in block.header) + ' |',
                     '|' + '---|' * len(block.header)]
            lines.extend('| ' + ' | '.join(_cell(c) for c in row) + ' |' for row in block.rows)
            parts.append('\n'.join(lines))
        elif isinstance(block, Preformatted):
            parts.append('```text\n' + block.text.rstrip('\n') + '\n```')
        elif isinstance(block, Figure):
            parts.append(f'![{block.caption}]({_relative(block.path, out_dir)})\n\n'
                         f'*{block.caption}*')
        elif isinstance(block, Link):
            parts.append(f'[{block.text}]({_relative(block.path, out_dir)})')
        else:
            raise TypeError(f'not a report block: {block!r}')
    return '\n\n'.join(parts) + '\n'
