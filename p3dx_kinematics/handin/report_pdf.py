"""
The report's blocks laid out as an A4 PDF with fpdf2; equations drawn by matplotlib mathtext.

Text is set in DejaVu Sans (the TTF that ships with matplotlib: it has the Greek letters,
sub- and superscripts the report uses), shaped by HarfBuzz (uharfbuzz) so that combining
dots sit over their letters (ξ̇, θ̇), preformatted text in DejaVu Sans Mono. Each
equation is rendered by mathtext to a 300 dpi PNG in memory and placed at its natural size
(11 pt), scaled down only when wider than the text column. Figures are embedded at their
share of the column width; one that does not fit in the rest of the page is drawn smaller
there (down to ``MIN_FIGURE_SCALE`` of its size) before it moves to the next page, so no
page is left half empty by a figure's size. Page 1 is the cover. Paths are shown relative
to the report's folder. No hand-written PDF syntax.
"""

import functools
import io
import math
from pathlib import Path
import re

from fpdf import FPDF
from fpdf.enums import MethodReturnValue, XPos, YPos
from fpdf.fonts import FontFace
import matplotlib
from matplotlib import mathtext
from matplotlib.font_manager import FontProperties
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.language import _
from p3dx_kinematics.handin.report_blocks import (BulletList, Cover, Equation, Figure, Heading,
                                                  Link, Paragraph, Placeholder, Preformatted,
                                                  relative_path, Table)
from PIL import Image
import uharfbuzz  # noqa: F401 - fpdf2's text shaping needs it; missing, say so at import

FONT_DIR = Path(matplotlib.get_data_path()) / 'fonts' / 'ttf'
FONTS = {('DejaVu', ''): 'DejaVuSans.ttf', ('DejaVu', 'B'): 'DejaVuSans-Bold.ttf',
         ('DejaVu', 'I'): 'DejaVuSans-Oblique.ttf', ('DejaVuMono', ''): 'DejaVuSansMono.ttf'}
EQUATION_DPI = 300
EQUATION_SIZE_PT = 11
HEADING_SIZES_PT = {1: 18, 2: 14, 3: 11.5, 4: 10}
BODY_SIZE_PT = 9.5
TABLE_SIZE_PT = 7.5
MONO_SIZE_PT = 7
MM_PER_INCH = 25.4
HEADINGS_STYLE = FontFace(family='DejaVu', emphasis='BOLD', fill_color=(232, 236, 242))
HIGHLIGHT_STYLE = FontFace(family='DejaVu', emphasis='BOLD', fill_color=(255, 236, 179))
PLACEHOLDER_FILL = (255, 248, 222)
PLACEHOLDER_TEXT = (120, 84, 0)
COVER_TITLE_SIZE_PT = 20
COVER_FIELD_SIZE_PT = 11
TABLE_PADDING_MM = 4.0
MIN_FIGURE_SCALE = 0.6
"""A figure may be drawn down to this share of its size to fill the rest of a page."""
MARKUP = re.compile(r'(\*\*|__)(.+?)\1|(?<![\w*])[*_](?!\s)(.+?)(?<!\s)[*_](?![\w*])')


@functools.lru_cache(maxsize=256)
def render_equation(latex):
    """Return ``(png bytes, width mm, height mm)`` of ``latex`` drawn by mathtext."""
    buffer = io.BytesIO()
    with matplotlib.rc_context({'mathtext.fontset': 'cm'}):
        mathtext.math_to_image(f'${latex}$', buffer, prop=FontProperties(size=EQUATION_SIZE_PT),
                               dpi=EQUATION_DPI, format='png')
    data = buffer.getvalue()
    with Image.open(io.BytesIO(data)) as image:
        width_px, height_px = image.size
    scale = MM_PER_INCH / EQUATION_DPI
    return data, width_px * scale, height_px * scale


class _ReportPdf(FPDF):
    """An FPDF with the report's fonts and a footer naming the page."""

    def __init__(self, footer_text):
        super().__init__(orientation='portrait', unit='mm', format='A4')
        self.footer_text = footer_text
        for (family, style), name in FONTS.items():
            self.add_font(family, style, str(FONT_DIR / name))
        self.set_text_shaping(True)
        self.set_margins(18, 16, 18)
        self.set_auto_page_break(True, margin=16)

    def footer(self):
        """Write the report's title and the page number, small, at the foot of every page."""
        self.set_y(-11)
        self.set_font('DejaVu', '', 7)
        self.set_text_color(130)
        page = _('page {page}/{pages}').format(page=self.page_no(), pages='{nb}')
        self.cell(0, 5, f'{self.footer_text} · {page}', align='C')
        self.set_text_color(0)


def _figure_size_mm(pdf, path, width=1.0):
    """
    Return the (width, height) [mm] a figure takes: its share of the column, at most a page.

    Raises InputError naming the file when it is not a whole, readable image.
    """
    try:
        with Image.open(path) as image:
            image.load()  # decode it all: a truncated file fails here, not inside fpdf2
            width_px, height_px = image.size
    except (OSError, Image.DecompressionBombError) as error:
        raise InputError(f'{path}: not a readable PNG figure ({error})') from None
    width_mm = pdf.epw * width
    height_mm = width_mm * height_px / width_px
    body = pdf.eph - 12  # leave room for the caption
    if height_mm > body:
        width_mm, height_mm = width_mm * body / height_mm, body
    return width_mm, height_mm


def _heading(pdf, block, following):
    # Keep a heading with what follows it: a figure whole, else a few lines.
    needed = 30.0
    if isinstance(following, Figure):
        needed = MIN_FIGURE_SCALE * _figure_size_mm(pdf, following.path,
                                                    following.width)[1] + 20.0
    if block.level <= 2 and pdf.get_y() > pdf.t_margin + 1:
        pdf.add_page()
    elif pdf.will_page_break(needed):
        pdf.add_page()
    size = HEADING_SIZES_PT.get(block.level, BODY_SIZE_PT)
    pdf.ln(2 if block.level == 3 else 0)
    pdf.set_font('DejaVu', 'B', size)
    pdf.multi_cell(0, size * 0.5, block.text, align='L', new_x=XPos.LMARGIN,
                   new_y=YPos.NEXT)
    if block.level <= 2:
        pdf.start_section(block.text, level=block.level - 1)
    pdf.ln(1.5)


def plain_text(text):
    """Return Markdown text with its ``**bold**`` and ``*italic*`` marks taken away."""
    return MARKUP.sub(lambda match: match.group(2) or match.group(3), text)


def _paragraph(pdf, text, style='', size=BODY_SIZE_PT):
    pdf.set_font('DejaVu', style, size)
    pdf.multi_cell(0, size * 0.48, text, align='L', new_x=XPos.LMARGIN, new_y=YPos.NEXT)
    pdf.ln(1.5)


def _placeholder(pdf, block):
    pdf.set_font('DejaVu', 'I', BODY_SIZE_PT)
    pdf.set_fill_color(*PLACEHOLDER_FILL)
    pdf.set_draw_color(*PLACEHOLDER_TEXT)
    pdf.set_text_color(*PLACEHOLDER_TEXT)
    pdf.multi_cell(0, BODY_SIZE_PT * 0.55, block.text, border=1, fill=True, align='L',
                   new_x=XPos.LMARGIN, new_y=YPos.NEXT, padding=2)
    pdf.set_text_color(0)
    pdf.set_draw_color(0)
    pdf.set_fill_color(255)
    pdf.ln(2.5)


def _bullets(pdf, block):
    pdf.set_font('DejaVu', '', BODY_SIZE_PT)
    indent = 5.0
    for item in block.items:
        pdf.set_x(pdf.l_margin)
        pdf.cell(indent, BODY_SIZE_PT * 0.48, '•')
        pdf.multi_cell(pdf.epw - indent, BODY_SIZE_PT * 0.48, plain_text(item), align='L',
                       new_x=XPos.LMARGIN, new_y=YPos.NEXT)
        pdf.ln(0.8)
    pdf.ln(1.0)


def _cover(pdf, block):
    pdf.set_y(pdf.t_margin + 40)
    pdf.set_font('DejaVu', 'B', COVER_TITLE_SIZE_PT)
    pdf.multi_cell(0, COVER_TITLE_SIZE_PT * 0.5, block.title, align='C', new_x=XPos.LMARGIN,
                   new_y=YPos.NEXT)
    pdf.start_section(block.title, level=0)
    pdf.ln(12)
    label_mm = 30.0
    left = pdf.l_margin + 20.0
    for label, value in block.fields:
        pdf.set_x(left)
        pdf.set_font('DejaVu', 'B', COVER_FIELD_SIZE_PT)
        pdf.cell(label_mm, COVER_FIELD_SIZE_PT * 0.55, f'{label}:')
        if isinstance(value, Placeholder):
            pdf.set_font('DejaVu', 'I', COVER_FIELD_SIZE_PT - 1)
            pdf.set_text_color(*PLACEHOLDER_TEXT)
            text = f'[{value.text}]'
        else:
            pdf.set_font('DejaVu', '', COVER_FIELD_SIZE_PT)
            text = value
        pdf.multi_cell(pdf.epw - label_mm - 40.0, COVER_FIELD_SIZE_PT * 0.55, text, align='L',
                       new_x=XPos.LMARGIN, new_y=YPos.NEXT)
        pdf.set_text_color(0)
        pdf.ln(2.5)
    pdf.ln(14)


def _equation(pdf, block):
    try:
        data, width_mm, height_mm = render_equation(block.latex)
    except ValueError as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else 'a syntax error'
        raise InputError(f'equation {block.latex[:80]!r}: matplotlib mathtext cannot draw it '
                         f'({first})') from None
    column = pdf.epw
    if width_mm > column:
        width_mm, height_mm = column, height_mm * column / width_mm
    if pdf.will_page_break(height_mm + 3):
        pdf.add_page()
    pdf.image(io.BytesIO(data), x=pdf.l_margin + (column - width_mm) / 2.0, y=pdf.get_y() + 1,
              w=width_mm, h=height_mm)
    pdf.set_y(pdf.get_y() + height_mm + 3)


def _text_width(pdf, text, factor=1.0):
    """Return the width [mm] of the widest line of ``text`` in the current font."""
    return max(factor * pdf.get_string_width(line) for line in str(text).split('\n'))


def _word_width(pdf, text, factor=1.0):
    """Return the width [mm] of the longest word of ``text``: no column is narrower."""
    return max([factor * pdf.get_string_width(word) for word in str(text).split()] or [0.0])


def table_widths(pdf, block):
    """
    Return the column widths [mm] of ``block``: as wide as their text, within the column.

    A column is as wide as its widest body cell or its header's longest word (headers
    wrap between words; they are bold, 15 % wider than measured in the regular face).
    When the table is wider than the text column, the columns with text that can wrap
    between words give up the excess, none narrower than its longest word; only a table
    whose words alone are too wide is scaled down as a whole.
    """
    columns = list(zip(block.header, *block.rows))
    natural = [max([_text_width(pdf, cell) for cell in column[1:]]
                   + [_word_width(pdf, column[0], 1.15)]) + TABLE_PADDING_MM
               for column in columns]
    minimum = [max([_word_width(pdf, cell) for cell in column[1:]]
                   + [_word_width(pdf, column[0], 1.15)]) + TABLE_PADDING_MM
               for column in columns]
    excess = sum(natural) - pdf.epw
    if excess <= 0.0:
        return natural
    slack = [n - m for n, m in zip(natural, minimum)]
    if sum(slack) >= excess:
        return [n - s * excess / sum(slack) for n, s in zip(natural, slack)]
    return [m * pdf.epw / sum(minimum) for m in minimum]


def _table_height_mm(pdf, block, widths):
    """Return about how tall [mm] the table is: its rows' wrapped lines."""
    line = TABLE_SIZE_PT * 0.5
    height = 0.0
    for row in (block.header,) + tuple(block.rows):
        lines = 1
        for cell, width in zip(row, widths):
            room = max(width - TABLE_PADDING_MM, 1.0)
            lines = max(lines, sum(max(1, math.ceil(pdf.get_string_width(part) / room))
                                   for part in str(cell).split('\n')))
        height += lines * line + 1.0
    return height


def _table(pdf, block):
    pdf.set_font('DejaVu', '', TABLE_SIZE_PT)
    widths = table_widths(pdf, block)
    # A table that fits on a page is not split: it starts on the next one if need be.
    height_mm = _table_height_mm(pdf, block, widths)
    if height_mm < pdf.eph - 20 and pdf.will_page_break(height_mm):
        pdf.add_page()
    with pdf.table(col_widths=widths, width=min(pdf.epw, sum(widths)), text_align='LEFT',
                   align='LEFT', line_height=TABLE_SIZE_PT * 0.5,
                   headings_style=HEADINGS_STYLE, first_row_as_headings=True) as table:
        table.row([str(cell) for cell in block.header])
        for index, row in enumerate(block.rows):
            table.row([str(cell) for cell in row],
                      style=HIGHLIGHT_STYLE if index in block.highlight else None)
    pdf.ln(2.5)


def _preformatted(pdf, block):
    pdf.set_font('DejaVuMono', '', MONO_SIZE_PT)
    pdf.set_fill_color(244, 244, 244)
    pdf.multi_cell(0, MONO_SIZE_PT * 0.45, block.text.rstrip('\n'), fill=True,
                   new_x=XPos.LMARGIN, new_y=YPos.NEXT)
    pdf.set_fill_color(255)
    pdf.ln(2.5)


def _figure_room_mm(pdf):
    """Return the height [mm] a figure may take in the rest of the page (its caption apart)."""
    return pdf.page_break_trigger - pdf.get_y() - 8


def _figure_fits(pdf, block):
    """Return whether ``block`` fits in the rest of the page, drawn smaller if need be."""
    height_mm = _figure_size_mm(pdf, block.path, block.width)[1]
    return _figure_room_mm(pdf) >= MIN_FIGURE_SCALE * height_mm


def _figure(pdf, block):
    width_mm, height_mm = _figure_size_mm(pdf, block.path, block.width)
    room_mm = _figure_room_mm(pdf)
    if height_mm > room_mm:
        if room_mm >= MIN_FIGURE_SCALE * height_mm:
            width_mm, height_mm = width_mm * room_mm / height_mm, room_mm
        else:
            pdf.add_page()
    pdf.image(str(block.path), x=pdf.l_margin + (pdf.epw - width_mm) / 2.0, y=pdf.get_y(),
              w=width_mm, h=height_mm)
    pdf.set_y(pdf.get_y() + height_mm + 1)
    _paragraph(pdf, block.caption, style='I', size=8)


def _link(pdf, block, out_dir):
    _paragraph(pdf, _('{text}: {path} (not embedded; open it beside the PDF).').format(
        text=block.text, path=relative_path(block.path, out_dir)))


def _text(pdf, block):
    _paragraph(pdf, plain_text(block.text) if block.markup else block.text)


def _equation_height_mm(pdf, block):
    try:
        _data, width_mm, height_mm = render_equation(block.latex)
    except ValueError:
        return 0.0  # drawing it will say what is wrong
    return (height_mm * min(1.0, pdf.epw / width_mm)) + 3.0


def _keep_with_next(pdf, blocks, index):
    """
    Keep the paragraph ``blocks[index]`` on one page with what it introduces.

    That is the equations that follow it, or the table that does. A new page starts before
    it when the page's end would split them and they take less than half a page together.
    """
    paragraph = blocks[index]
    following = []
    for block in blocks[index + 1:]:
        if isinstance(block, Equation) or (isinstance(block, Table) and not following):
            following.append(block)
            if isinstance(block, Table):
                break
        else:
            break
    if not following:
        return
    pdf.set_font('DejaVu', '', BODY_SIZE_PT)
    text = plain_text(paragraph.text) if paragraph.markup else paragraph.text
    height = pdf.multi_cell(0, BODY_SIZE_PT * 0.48, text, dry_run=True,
                            output=MethodReturnValue.HEIGHT) + 1.5
    for block in following:
        if isinstance(block, Table):
            pdf.set_font('DejaVu', '', TABLE_SIZE_PT)
            height += _table_height_mm(pdf, block, table_widths(pdf, block))
        else:
            height += _equation_height_mm(pdf, block)
    if height < pdf.eph / 2 and pdf.will_page_break(height):
        pdf.add_page()


RENDERERS = {Equation: _equation, Table: _table, Preformatted: _preformatted,
             Figure: _figure, Paragraph: _text, Placeholder: _placeholder,
             BulletList: _bullets, Cover: _cover}


def to_pdf(blocks, title, footer_text, out_dir):
    """
    Return the PDF of ``blocks`` as bytes; ``title`` goes into the document's metadata.

    ``footer_text`` is written small at the foot of every page; links are shown relative
    to ``out_dir``, the report's folder.
    """
    pdf = _ReportPdf(footer_text)
    pdf.set_title(title)
    pdf.set_creator('p3dx_kinematics')
    pdf.add_page()
    blocks = list(blocks)
    for index, block in enumerate(blocks):
        following = blocks[index + 1] if index + 1 < len(blocks) else None
        if isinstance(block, Figure) and isinstance(following, Figure) \
                and not _figure_fits(pdf, block) and _figure_fits(pdf, following):
            # The next figure fills the rest of this page; this one starts the next.
            blocks[index], blocks[index + 1] = following, block
            block, following = following, block
        if isinstance(block, Heading):
            _heading(pdf, block, following)
        elif isinstance(block, Link):
            _link(pdf, block, out_dir)
        else:
            if isinstance(block, Paragraph):
                _keep_with_next(pdf, blocks, index)
            RENDERERS[type(block)](pdf, block)
    return bytes(pdf.output())
