"""Transmission functions written as expressions in ``theta``, compiled safely.

The text becomes an :mod:`ast` tree, every node is checked against a
whitelist, and the tree is evaluated by walking it.  Nothing is ever handed
to ``eval``/``exec``/``compile``, so attribute access, subscripts, lambdas,
comprehensions and calls to anything but the whitelisted functions are
refused.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable

import numpy as np

from gears.limits import MAX_EXPRESSION_CHARS
from gears.transmission import (
    RATIO_TOL,
    TWO_PI,
    RatioProfile,
    check_open_driven_turn,
    check_ratio_range,
    closes,
    cumulative_trapezoid,
    driving_turn,
)
from geomtools.errors import InvalidDesign

__all__ = ["MAX_EXPRESSION_CHARS", "expression_ratio"]

_FUNCTIONS = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan,
    "arcsin": np.arcsin, "arccos": np.arccos, "arctan": np.arctan,
    "asin": np.arcsin, "acos": np.arccos, "atan": np.arctan,
    "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh,
    "exp": np.exp, "log": np.log, "log10": np.log10, "sqrt": np.sqrt, "abs": np.abs,
}
_CONSTANTS = {"pi": math.pi, "e": math.e}
_BINARY = {
    ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply,
    ast.Div: np.true_divide, ast.Pow: np.power,
}
_UNARY = {ast.USub: np.negative, ast.UAdd: np.positive}


def _refuse(text: str, node: ast.AST, why: str) -> InvalidDesign:
    piece = ast.get_source_segment(text, node) or type(node).__name__
    return InvalidDesign("expression", f"expression {text!r}: {why}: {piece!r}; allowed are "
                                       f"numbers, theta, pi, e, + - * / **, unary -, and "
                                       f"calls to {', '.join(sorted(_FUNCTIONS))}")


def _compile_expression(text: str, node: ast.AST) -> Callable[[np.ndarray], np.ndarray]:
    """A function of theta evaluating the checked tree ``node``."""
    if isinstance(node, ast.Expression):
        return _compile_expression(text, node.body)
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise _refuse(text, node, "only real numbers are allowed as constants")
        value = float(node.value)  # float arithmetic: 9**9**9 overflows, never hangs
        return lambda theta: value
    if isinstance(node, ast.Name):
        if node.id == "theta":
            return lambda theta: theta
        if node.id in _CONSTANTS:
            value = _CONSTANTS[node.id]
            return lambda theta: value
        raise _refuse(text, node, "unknown name")
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        op = _BINARY[type(node.op)]
        left = _compile_expression(text, node.left)
        right = _compile_expression(text, node.right)
        return lambda theta: op(left(theta), right(theta))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        op = _UNARY[type(node.op)]
        operand = _compile_expression(text, node.operand)
        return lambda theta: op(operand(theta))
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in _FUNCTIONS:
            raise _refuse(text, node, "only whitelisted functions may be called")
        if node.keywords or len(node.args) != 1:
            raise _refuse(text, node, "functions take exactly one positional argument")
        fn = _FUNCTIONS[node.func.id]
        arg = _compile_expression(text, node.args[0])
        return lambda theta: fn(arg(theta))
    raise _refuse(text, node, "not allowed")


def expression_ratio(text: str, turn_rad=TWO_PI) -> RatioProfile:
    """Transmission function written as an expression in ``theta``.

    Parameters
    ----------
    text : str
        For example ``"1.96 - 0.306*theta"`` or ``"1 + 0.2*sin(theta)"``.
        Allowed: numbers, the name ``theta``, the constants ``pi`` and ``e``,
        ``+ - * / **``, unary ``-`` and ``+``, and one-argument calls to
        ``sin cos tan arcsin arccos arctan sinh cosh tanh exp log log10 sqrt
        abs``.  The text is parsed with :mod:`ast` and evaluated by walking
        the checked tree; it is never executed as code.
    turn_rad : float, rad
        Driving turn ``Theta`` in ``(0, 2 pi]``; the domain is ``[0, Theta]``.

    Returns
    -------
    RatioProfile
        Closed when it covers a full turn with equal end ratios and the
        driven gear turns ``2 pi / m``; open otherwise.  The driven angle is
        integrated on a fine trapezoid grid.

    Raises
    ------
    InvalidDesign
        On ``expression`` for text that is not a valid expression, uses
        anything outside the whitelist, or gives a ratio that is not finite
        and positive on the whole turn or leaves :data:`RATIO_RANGE` (the
        angle is quoted), or an open pair whose driven gear turns more than
        360 deg; on ``turn_rad``.
    """
    if not isinstance(text, str):
        raise InvalidDesign("expression", f"expression must be a string, got {text!r}")
    if len(text) > MAX_EXPRESSION_CHARS:
        raise InvalidDesign("expression", f"expression is {len(text)} characters long, more "
                                          f"than {MAX_EXPRESSION_CHARS}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise InvalidDesign("expression", f"expression {text!r} does not parse: {exc.msg} "
                                          f"at column {exc.offset}") from None
    evaluate = _compile_expression(text.strip(), tree)
    turn = driving_turn(turn_rad)

    def ratio_fn(theta):
        with np.errstate(all="ignore"):
            return np.asarray(evaluate(np.asarray(theta, float)), float)

    fine = np.linspace(0.0, turn, max(int(turn * RATIO_TOL.check_points_per_rad), 2) + 1)
    values = np.broadcast_to(ratio_fn(fine), fine.shape)
    bad = ~np.isfinite(values) | (values <= 0.0)
    if np.any(bad):
        j = int(np.argmax(bad))
        raise InvalidDesign(
            "expression",
            f"Gr = {text} must be finite and positive on [0, {turn:.6g}] rad; it is "
            f"{values[j]:.6g} at theta = {fine[j]:.6g} rad ({math.degrees(fine[j]):.5g} deg)")
    check_ratio_range("expression", fine, values, f"Gr = {text}")
    driven_turn = float(cumulative_trapezoid(values, fine)[-1])
    profile = RatioProfile(ratio_fn=ratio_fn, domain=(0.0, turn), closed=False,
                           description=f"expression: Gr = {text}, theta in [0, {turn:.6g}] rad")
    closed = closes(float(values[0]), float(values[-1]), turn, driven_turn)
    if not closed:
        check_open_driven_turn("expression", driven_turn, f"Gr = {text} over {turn:.6g} rad")
        return profile
    return RatioProfile(ratio_fn=ratio_fn, domain=(0.0, turn), closed=True,
                        description=profile.description)
