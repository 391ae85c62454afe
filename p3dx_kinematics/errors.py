"""The exception type for user mistakes (bad files, parameters, arguments)."""


class InputError(ValueError):
    """
    A user-supplied value is invalid; the message says which, where and what is expected.

    Nodes and command-line tools turn it into one error line and exit code 2, never a
    traceback.
    """
