"""
Parse numbers as students write them: ``1.5``, ``-pi``, ``pi/4``, ``3*pi/2``, ``-0.5e-3``.

Only numeric literals, ``pi``, unary +/-, and + - * / are allowed; no names, calls or
attribute access, so parsing a user's file can never run code.
"""

import ast
import math
import operator

from p3dx_kinematics.errors import InputError, quote_input

_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub,
           ast.Mult: operator.mul, ast.Div: operator.truediv}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}


def parse_number(text, what='value'):
    """
    Return the finite float that ``text`` (a number or a str expression) denotes.

    Raises InputError naming ``what`` and the offending text when it is not a finite
    number or a simple expression in pi.
    """
    if isinstance(text, bool):
        raise InputError(f'{what}: expected a number, got {quote_input(text)}')
    if isinstance(text, (int, float)):
        value = float(text)
    else:
        value = _evaluate_expression(str(text).strip(), what)
    if not math.isfinite(value):
        raise InputError(f'{what}: expected a finite number, got {quote_input(text)}')
    return value


def _evaluate_expression(text, what):
    try:
        return float(text)
    except ValueError:
        pass
    try:
        tree = ast.parse(text, mode='eval')
        return float(_evaluate_node(tree.body))
    except (SyntaxError, ValueError, TypeError, ZeroDivisionError, OverflowError):
        hint = ' (use a decimal point, not a comma)' if ',' in text else ''
        raise InputError(f'{what}: expected a number such as 1.5, -pi or pi/4, got '
                         f'{quote_input(text)}{hint}') from None


def _evaluate_node(node):
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
            and not isinstance(node.value, bool):
        return node.value
    if isinstance(node, ast.Name) and node.id == 'pi':
        return math.pi
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_evaluate_node(node.operand))
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _BINARY[type(node.op)](_evaluate_node(node.left), _evaluate_node(node.right))
    raise ValueError('not a number expression')
