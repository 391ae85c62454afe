"""
The numbers of the docs hold: each quote of docs/doc_numbers.py, recomputed, to its digits.

A quote whose sentence was rewritten, or whose table moved, fails too (its pattern must
match once). The ``sweep`` quotes take the whole gain sweep (minutes): they are skipped
here, and ``python docs/doc_numbers.py --sweep`` checks them.
"""

from pathlib import Path
import re
import sys

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'docs'))
import doc_numbers  # noqa: E402, I100 - the registry lives beside the pages it checks


def quote_id(quote):
    """Return ``page:number as printed`` (or the page alone when the number is gone)."""
    try:
        return f'{Path(quote.page).name}:{quote.quoted()}'
    except (AssertionError, ValueError):
        return Path(quote.page).name


def tiered(quote):
    marks = {'ros': [pytest.mark.e2e],
             'sweep': [pytest.mark.skip(reason='the whole gain sweep (minutes): python '
                                               'docs/doc_numbers.py --sweep checks it')]}
    return pytest.param(quote, marks=marks.get(quote.tier, []), id=quote_id(quote))


@pytest.mark.parametrize('quote', [tiered(quote) for quote in doc_numbers.QUOTES])
def test_the_quoted_number_is_the_recomputed_one_to_its_printed_digits(quote):
    printed = quote.quoted()
    value = quote.figure()
    assert doc_numbers.holds(printed, value), (
        f'{quote.page} prints {printed}, the code gives {value:.6g}: {quote.pattern!r}')


@pytest.mark.parametrize('printed, value, expected', [
    ('0.055', 0.0551, True), ('0.055', 0.05549, True), ('0.055', 0.0556, False),
    ('0.24', 0.235, True), ('0.24', 0.2349, False), ('49', 49.4, True), ('49', 50, False),
    ('−0.98', -0.982, True), ('+0.98', 0.982, True), ('−0.98', 0.98, False),
])
def test_a_number_holds_when_the_figure_rounds_to_its_digits(printed, value, expected):
    assert doc_numbers.holds(printed, value) is expected


def test_a_cell_pattern_finds_the_nth_number_of_a_cell():
    row = '| right 7 / left 0 rad/s | 0.10 s | — | 0.99964, 0.99963 | 3.1 m/s², 17.6 rad/s² |'
    found = [re.search(doc_numbers.cell('right 7 / left 0 rad/s', column, index), row,
                       flags=re.M).group('n')
             for column, index in ((1, 0), (3, 0), (3, 1), (4, 0), (4, 1))]
    assert found == ['0.10', '0.99964', '0.99963', '3.1', '17.6']


def test_a_sentence_pattern_matches_across_a_line_break():
    pattern = doc_numbers.sentence('it runs on about ', ' m after')
    assert re.search(pattern, 'it runs on\nabout 0.235 m after').group('n') == '0.235'


def test_every_page_of_the_registry_exists_and_every_tier_is_known():
    assert {quote.tier for quote in doc_numbers.QUOTES} <= {'core', 'ros', 'sweep'}
    for quote in doc_numbers.QUOTES:
        assert (doc_numbers.ROOT / quote.page).exists(), quote.page
