"""The exception type for user mistakes (bad files, parameters, arguments)."""


class InputError(ValueError):
    """
    A user-supplied value is invalid; the message says which, where and what is expected.

    Nodes and command-line tools turn it into one error line and exit code 2, never a
    traceback.
    """


QUOTE_LIMIT = 80
"""Longest piece of user input [characters] that an error message quotes."""


def quote_input(text, limit=QUOTE_LIMIT):
    """
    Return ``text`` in double quotes for an error message: short, one line, printable.

    Control characters (a NUL byte, a tab, a line end) are shown escaped, as Python writes
    them in a string literal (a NUL byte as backslash, x, 00); beyond
    ``limit`` characters the text is cut with an ellipsis and its full length is given, so
    a 10 MB line does not become a 10 MB message.
    """
    text = str(text)
    shown = ''.join(c if c.isprintable() else repr(c)[1:-1] for c in text[:limit])
    if len(text) > limit:
        return f'"{shown}..." ({len(text)} characters)'
    return f'"{shown}"'
