"""
The languages of the hand-in documents: gettext catalogues, compiled by Babel when used.

The messages are written in English in the code: the msgid is the English text, so the
English report needs no catalogue (a catalogue of its own could only drift from the code)
and a message without a translation shows as readable English, never as a bare key; the
test ``test_report_language.py`` fails when any msgid lacks its Spanish translation. Each
other language has ``locale/<lang>/LC_MESSAGES/p3dx_report.po`` beside this module,
installed with the package (``setup.py`` package data, so ``pip install -e .`` and
``colcon build`` both carry it), read and compiled in memory by Babel on first use: no
compiled ``.mo`` file to go stale, no build step.

The code marks a message with ``_('...')`` (translated where it is used) or ``N_('...')``
(a constant, translated later with ``_``); placeholders are ``{name}`` filled by
``str.format`` after the translation, so a translator may reorder them. The language in
force is set for a block of code with ``use_language('es')``; outside one, the English
source text is used. Numbers keep the decimal point in every language: they are the
numbers of the run's CSV and JSON files and of the terminal. No per-language branch
anywhere: a language is a catalogue. No rclpy.
"""

import contextlib
import contextvars
import datetime
import functools
import gettext
import io
from pathlib import Path

from babel.dates import format_date
from babel.messages.mofile import write_mo
from babel.messages.pofile import read_po
from p3dx_kinematics.errors import InputError

DOMAIN = 'p3dx_report'
SOURCE_LANGUAGE = 'en'
DEFAULT_LANGUAGE = 'es'
LANGUAGES = ('es', 'en')
"""The languages there is a catalogue for (the source language needs none)."""
LOCALE_DIR = Path(__file__).resolve().with_name('locale')

_active = contextvars.ContextVar('p3dx_report_language', default=None)


def catalogue_path(language):
    """Return the path of the ``.po`` catalogue of ``language``."""
    return LOCALE_DIR / language / 'LC_MESSAGES' / f'{DOMAIN}.po'


def check_language(language):
    """Return ``language`` if there is a catalogue for it, else raise InputError."""
    if language not in LANGUAGES:
        raise InputError(f'language {language!r}: expected one of {", ".join(LANGUAGES)}')
    return language


@functools.lru_cache(maxsize=None)
def translations(language):
    """
    Return the gettext translations of ``language``, compiled from its ``.po`` by Babel.

    The source language gives NullTranslations (the msgids are its text). Raises
    InputError for an unknown language or a catalogue that cannot be read.
    """
    check_language(language)
    if language == SOURCE_LANGUAGE:
        return gettext.NullTranslations()
    path = catalogue_path(language)
    try:
        with open(path, 'rb') as stream:
            catalogue = read_po(stream, locale=language, domain=DOMAIN)
    except (OSError, ValueError) as error:
        raise InputError(f'{path}: cannot read the {language} catalogue ({error})') from None
    compiled = io.BytesIO()
    write_mo(compiled, catalogue, use_fuzzy=False)
    compiled.seek(0)
    return gettext.GNUTranslations(compiled)


@contextlib.contextmanager
def use_language(language):
    """Translate the messages of the code run inside this block into ``language``."""
    token = _active.set((language, translations(language)))
    try:
        yield
    finally:
        _active.reset(token)


def current_language():
    """Return the language in force (the source language outside ``use_language``)."""
    active = _active.get()
    return SOURCE_LANGUAGE if active is None else active[0]


def _(message):
    """Return ``message`` (an English msgid) in the language in force."""
    active = _active.get()
    return message if active is None else active[1].gettext(message)


def N_(message):  # noqa: N802 - the gettext convention for "marked, translated later"
    """Return ``message`` untranslated: marks a constant for the catalogue."""
    return message


def ngettext(singular, plural, count):
    """Return the singular or plural form of a message for ``count``, translated."""
    active = _active.get()
    if active is None:
        return singular if count == 1 else plural
    return active[1].ngettext(singular, plural, count)


def long_date(day):
    """Return ``day`` (a datetime.date) written out in the language in force."""
    return format_date(day, format='long', locale=current_language())


def today():
    """Return today's date (local time)."""
    return datetime.date.today()
