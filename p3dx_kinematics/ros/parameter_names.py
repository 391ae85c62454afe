"""
Parameter names a node was given but does not declare (misspelt ``-p`` overrides).

Pure functions, no rclpy: ``ros.parameters.warn_undeclared_parameters`` feeds them the names a
node was given on the command line or in a params file and the names it declares.
"""

import difflib

# Parameters that rclpy or rcl may read from overrides without the node declaring them.
IMPLICIT_PREFIXES = ('qos_overrides.',)


def closest_name(name, candidates):
    """Return the candidate most like ``name`` (difflib ratio >= 0.6), or None."""
    matches = difflib.get_close_matches(name, sorted(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


def undeclared_names(given, declared):
    """
    Return ``[(name, closest declared name or None)]`` for each given name not declared.

    ``given`` and ``declared`` are iterables of parameter names; the result is sorted by
    name, and names under ``IMPLICIT_PREFIXES`` are never reported.
    """
    declared = set(declared)
    return [(name, closest_name(name, declared)) for name in sorted(set(given))
            if name not in declared and not name.startswith(IMPLICIT_PREFIXES)]


def undeclared_message(name, closest, where):
    """Return the one-line warning for parameter ``name``, unknown to ``where``."""
    hint = f'; did you mean {closest}?' if closest else ''
    return (f'parameter {name} (given on the command line or in a params file) is not a '
            f'parameter of {where}: ignored{hint}')
