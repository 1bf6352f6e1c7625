"""Safe parsing of the small expression language of robot files.

Allowed: numbers, ``pi``, declared names, ``+ - * / **``, unary minus, ``sin``, ``cos``,
``sqrt`` and parentheses. The text is parsed with :mod:`ast` and translated node by node into
sympy; nothing is evaluated. Numeric literals become exact rationals (``1.045`` → 209/200) so
that the symbolic derivation downstream stays exact.
"""

from __future__ import annotations

import ast
import difflib
from collections.abc import Iterable

import sympy as sp

from fswgen.errors import ExpressionError

FUNCTIONS = {"sin": sp.sin, "cos": sp.cos, "sqrt": sp.sqrt}
CONSTANTS = {"pi": sp.pi}
RESERVED = frozenset(FUNCTIONS) | frozenset(CONSTANTS)


def closest(name: str, candidates: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest candidate, or an empty string."""
    match = difflib.get_close_matches(name, sorted(candidates), n=1, cutoff=0.6)
    return f" (did you mean '{match[0]}'?)" if match else ""


def number(value: float | int) -> sp.Expr:
    """An exact sympy number from a YAML number (floats through their shortest repr)."""
    if isinstance(value, bool):
        raise ExpressionError("a boolean is not a number")
    if isinstance(value, int):
        return sp.Integer(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise ExpressionError(f"non-finite number {value!r}")
    return sp.Rational(repr(float(value)))


def parse_expression(text: str | int | float, names: Iterable[str]) -> sp.Expr:
    """Parse ``text`` into a sympy expression whose free symbols are among ``names``.

    Raises :class:`ExpressionError` with a one-line reason for anything outside the language.
    """
    if isinstance(text, bool):
        raise ExpressionError("expected a number or an expression, got a boolean")
    if isinstance(text, int | float):
        return number(text)
    if not isinstance(text, str):
        raise ExpressionError(f"expected a number or an expression, got {type(text).__name__}")
    allowed = set(names)
    source = text.strip()
    if not source:
        raise ExpressionError("empty expression")
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"cannot parse expression {text!r}: {exc.msg}") from None
    return _translate(tree.body, allowed, text)


_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}


def _translate(node: ast.AST, allowed: set[str], text: str) -> sp.Expr:
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, int | float):
            raise ExpressionError(f"{node.value!r} is not a number in {text!r}")
        return number(node.value)
    if isinstance(node, ast.Name):
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        if node.id in FUNCTIONS:
            raise ExpressionError(f"function '{node.id}' used without arguments in {text!r}")
        if node.id not in allowed:
            raise ExpressionError(f"unknown name '{node.id}' in {text!r}{closest(node.id, allowed)}")
        return sp.Symbol(node.id, real=True)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left = _translate(node.left, allowed, text)
        right = _translate(node.right, allowed, text)
        if isinstance(node.op, ast.Div) and right == 0:
            raise ExpressionError(f"division by zero in {text!r}")
        return _BINARY[type(node.op)](left, right)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        operand = _translate(node.operand, allowed, text)
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = node.func.id if isinstance(node.func, ast.Name) else "?"
            raise ExpressionError(f"unknown function '{name}' in {text!r} (allowed: cos, sin, sqrt)")
        if len(node.args) != 1 or node.keywords:
            raise ExpressionError(f"'{node.func.id}' takes exactly one argument in {text!r}")
        return FUNCTIONS[node.func.id](_translate(node.args[0], allowed, text))
    raise ExpressionError(
        f"{type(node).__name__.lower()} is not allowed in {text!r} (numbers, names, + - * / **, sin, cos, sqrt)"
    )
