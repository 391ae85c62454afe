"""
The report's blocks laid out as an A4 PDF with fpdf2; equations drawn by matplotlib mathtext.

Text is set in DejaVu Sans (the TTF that ships with matplotlib: it has the Greek letters,
sub- and superscripts the report uses), shaped by HarfBuzz (uharfbuzz) so that combining
dots sit over their letters (ξ̇, θ̇), preformatted text in DejaVu Sans Mono. Each
equation is rendered by mathtext to a 300 dpi PNG in memory and placed at its natural size
(11 pt), scaled down only when wider than the text column. Figures are embedded at the
column width, on the next page when they would not fit. No hand-written PDF syntax.
"""

import io
from pathlib import Path

from fpdf import FPDF
from fpdf.enums import XPos, YPos
from fpdf.fonts import FontFace
import matplotlib
from matplotlib import mathtext
from matplotlib.font_manager import FontProperties
from p3dx_kinematics.errors import InputError
from p3dx_kinematics.handin.report_blocks import (Equation, Figure, Heading, Link, Paragraph,
                                                  Preformatted, Table)
from PIL import Image
import uharfbuzz  # noqa: F401 - fpdf2's text shaping needs it; missing, say so at import

FONT_DIR = Path(matplotlib.get_data_path()) / 'fonts' / 'ttf'
FONTS = {('DejaVu', ''): 'DejaVuSans.ttf', ('DejaVu', 'B'): 'DejaVuSans-Bold.ttf',
         ('DejaVu', 'I'): 'DejaVuSans-Oblique.ttf', ('DejaVuMono', ''): 'DejaVuSansMono.ttf'}
EQUATION_DPI = 300
EQUATION_SIZE_PT = 11
HEADING_SIZES_PT = {1: 18, 2: 14, 3: 11.5}
BODY_SIZE_PT = 9.5
TABLE_SIZE_PT = 7.5
MONO_SIZE_PT = 7
MM_PER_INCH = 25.4
HEADINGS_STYLE = FontFace(family='DejaVu', emphasis='BOLD', fill_color=(232, 236, 242))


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
        """Write the report's name and the page number at the foot of every page."""
        self.set_y(-11)
        self.set_font('DejaVu', '', 7.5)
        self.set_text_color(110)
        self.cell(0, 5, f'{self.footer_text} · page {self.page_no()}/{{nb}}', align='C')
        self.set_text_color(0)


def _figure_size_mm(pdf, path):
    """
    Return the (width, height) [mm] a figure takes: the column width, at most a page.

    Raises InputError naming the file when it is not a whole, readable image.
    """
    try:
        with Image.open(path) as image:
            image.load()  # decode it all: a truncated file fails here, not inside fpdf2
            width_px, height_px = image.size
    except (OSError, Image.DecompressionBombError) as error:
        raise InputError(f'{path}: not a readable PNG figure ({error})') from None
    width_mm = pdf.epw
    height_mm = width_mm * height_px / width_px
    body = pdf.eph - 12  # leave room for the caption
    if height_mm > body:
        width_mm, height_mm = width_mm * body / height_mm, body
    return width_mm, height_mm


def _heading(pdf, block, following):
    # Keep a heading with what follows it: a figure whole, else a few lines.
    needed = 30.0
    if isinstance(following, Figure):
        needed = _figure_size_mm(pdf, following.path)[1] + 20.0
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


def _paragraph(pdf, text, style='', size=BODY_SIZE_PT):
    pdf.set_font('DejaVu', style, size)
    pdf.multi_cell(0, size * 0.48, text, align='L', new_x=XPos.LMARGIN, new_y=YPos.NEXT)
    pdf.ln(1.5)


def _equation(pdf, block):
    data, width_mm, height_mm = render_equation(block.latex)
    column = pdf.epw
    if width_mm > column:
        width_mm, height_mm = column, height_mm * column / width_mm
    if pdf.will_page_break(height_mm + 3):
        pdf.add_page()
    pdf.image(io.BytesIO(data), x=pdf.l_margin + (column - width_mm) / 2.0, y=pdf.get_y() + 1,
              w=width_mm, h=height_mm)
    pdf.set_y(pdf.get_y() + height_mm + 3)


def _table(pdf, block):
    pdf.set_font('DejaVu', '', TABLE_SIZE_PT)
    # A column is as wide as its widest body cell or its header's longest word, so that
    # headers wrap between words; the table is scaled down to the column if wider.
    # (Headers are bold: 15 % wider than measured in the regular face.)
    widths = [max([pdf.get_string_width(str(cell)) for cell in column[1:]]
                  + [1.15 * pdf.get_string_width(word) for word in str(column[0]).split()])
              + 4.0 for column in zip(block.header, *block.rows)]
    with pdf.table(col_widths=widths, width=min(pdf.epw, sum(widths)), text_align='LEFT',
                   align='LEFT', line_height=TABLE_SIZE_PT * 0.5,
                   headings_style=HEADINGS_STYLE, first_row_as_headings=True) as table:
        for row in (block.header,) + tuple(block.rows):
            cells = table.row()
            for cell in row:
                cells.cell(str(cell))
    pdf.ln(2.5)


def _preformatted(pdf, block):
    pdf.set_font('DejaVuMono', '', MONO_SIZE_PT)
    pdf.set_fill_color(244, 244, 244)
    pdf.multi_cell(0, MONO_SIZE_PT * 0.45, block.text.rstrip('\n'), fill=True,
                   new_x=XPos.LMARGIN, new_y=YPos.NEXT)
    pdf.ln(2.5)


def _figure(pdf, block):
    width_mm, height_mm = _figure_size_mm(pdf, block.path)
    if pdf.will_page_break(height_mm + 8):
        pdf.add_page()
    pdf.image(str(block.path), x=pdf.l_margin + (pdf.epw - width_mm) / 2.0, y=pdf.get_y(),
              w=width_mm, h=height_mm)
    pdf.set_y(pdf.get_y() + height_mm + 1)
    _paragraph(pdf, block.caption, style='I', size=8)


def _link(pdf, block):
    _paragraph(pdf, f'{block.text}: {block.path} (not embedded; open it beside the PDF).')


RENDERERS = {Equation: _equation, Table: _table, Preformatted: _preformatted,
             Figure: _figure, Link: _link,
             Paragraph: lambda pdf, block: _paragraph(pdf, block.text)}


def to_pdf(blocks, title, footer_text):
    """Return the PDF of ``blocks`` as bytes; ``title`` goes into the document's metadata."""
    pdf = _ReportPdf(footer_text)
    pdf.set_title(title)
    pdf.set_creator('p3dx_report (p3dx_kinematics, fpdf2)')
    pdf.add_page()
    for index, block in enumerate(blocks):
        if isinstance(block, Heading):
            following = blocks[index + 1] if index + 1 < len(blocks) else None
            _heading(pdf, block, following)
        else:
            RENDERERS[type(block)](pdf, block)
    return bytes(pdf.output())
