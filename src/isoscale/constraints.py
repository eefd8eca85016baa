"""Inequality constraints on design parameters, parsed from text, never evaluated as code.

``Constraint("l1 + l2 <= 15")`` parses the expression with :mod:`ast` and
accepts only numbers, parameter names, ``+ - * / **``, unary minus, the
functions ``abs``, ``min``, ``max`` and ``sqrt``, and comparisons
(``< <= > >=``, chained as in ``1 <= l1 / l2 <= 2``). It evaluates on arrays
of parameter values, so a whole chunk of a design space is checked at once.

Comparisons allow for rounding: ``a <= b`` holds when ``a <= b + tol`` and
``a < b`` when ``a < b - tol``, with ``tol`` :data:`RELATIVE_TOLERANCE` (1e-9)
of the largest finite magnitude among the numbers that went into either side.
So ``l1 + l2 <= 0.30`` holds at l1 = 0.165, l2 = 0.135 (whose sum is
0.30000000000000004 in floating point) and a study gives the same designs in
metres, centimetres or millimetres.

A comparison whose side is not finite (an overflow to infinity, a division by
zero, NaN) fails for that design: ``1 / (l2 - 2) <= 1000`` excludes l2 = 2,
and an expression that is never finite makes every design break the constraint.
"""

from __future__ import annotations

import ast
import functools
import math
import operator
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .formatting import shown
from .numerics.validation import check_name

__all__ = ["RELATIVE_TOLERANCE", "Constraint", "Expression"]

#: Comparisons hold within this fraction of the magnitude of the numbers compared.
RELATIVE_TOLERANCE = 1e-9
#: The longest constraint text and the deepest nesting of its expression: far beyond any real
#: constraint, and short of what exhausts the parser's stack or memory.
MAX_LENGTH = 2000
MAX_DEPTH = 50

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY: dict[type[ast.unaryop], Callable[[Any], Any]] = {ast.USub: operator.neg, ast.UAdd: operator.pos}
# Each comparison with a tolerance ``tol`` that favours equality for <= and >=, not for < and >.
_COMPARE: dict[type, Callable[[Any, Any, Any], Any]] = {
    ast.Lt: lambda a, b, tol: a < b - tol,
    ast.LtE: lambda a, b, tol: a <= b + tol,
    ast.Gt: lambda a, b, tol: a > b + tol,
    ast.GtE: lambda a, b, tol: a >= b - tol,
}
_FUNCTIONS: dict[str, Callable[..., Any]] = {
    "abs": np.abs,
    "sqrt": np.sqrt,
    "min": np.minimum,
    "max": np.maximum,
}


class _Formula:
    """Text parsed with :mod:`ast` into an expression of numbers and parameter names, never run as
    code: what :class:`Constraint` and :class:`Expression` share.

    ``what`` names the formula in messages (``"constraint"``, ``"cost"``).
    """

    what = "formula"
    #: What the allowed list adds for this kind of formula, in messages.
    comparisons = ""

    def __init__(self, text: str, names: Iterable[str] | None = None) -> None:
        what = self.what
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"{what} must be a non-empty string, got {shown(text)}")
        if len(text) > MAX_LENGTH:
            raise ValueError(f"{what} {text[:40]!r}... has {len(text):,} characters; at most {MAX_LENGTH:,}")
        self.text = text
        try:
            tree = ast.parse(text.strip(), mode="eval").body
        except SyntaxError as error:
            raise ValueError(f"{what} {shown(text)} is not a valid expression: {error.msg}") from None
        except (RecursionError, MemoryError):
            raise ValueError(f"{what} {text[:40]!r}... is nested too deeply") from None
        self._check_top(tree)
        self._tree = tree
        used: set[str] = set()
        self._check(tree, used, 0)
        self.names = frozenset(used)
        if names is not None:
            known = list(names)
            for name in sorted(self.names):
                check_name(name, known, f"parameter in {what} {shown(text)}:")

    def _check_top(self, tree: ast.expr) -> None:
        """Refuse a formula of the wrong form (a constraint must compare, a cost must not)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.text!r})"

    def _value(self, values: Mapping[str, ArrayLike]) -> Any:
        """The formula at ``values`` (arrays broadcast), every parameter it names given."""
        missing = self.names - set(values)
        if missing:
            raise ValueError(f"{self.what} {shown(self.text)} needs values for {sorted(missing)}")
        with np.errstate(all="ignore"):
            return self._evaluate(self._tree, values)[0]

    def _check(self, node: ast.AST, used: set[str], depth: int) -> None:
        if depth > MAX_DEPTH:
            raise ValueError(f"{self.what} {self.text[:40]!r}: nested more than {MAX_DEPTH} deep")
        depth += 1
        if isinstance(node, ast.Compare) and depth == 1:  # (a comparison only at the top)
            for child in [node.left, *node.comparators]:
                self._check(child, used, depth)
        elif isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            self._check(node.left, used, depth)
            self._check(node.right, used, depth)
        elif isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            self._check(node.operand, used, depth)
        elif isinstance(node, ast.Name):
            used.add(node.id)
        elif (
            isinstance(node, ast.Constant)
            and isinstance(node.value, int | float)
            and not isinstance(node.value, bool)
        ):
            try:
                finite = math.isfinite(float(node.value))
            except OverflowError:
                finite = False
            if not finite:
                raise ValueError(
                    f"{self.what} {self.text[:40]!r}: the number {str(node.value)[:20]}... is too large"
                )
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in _FUNCTIONS
            and not node.keywords
            and len(node.args) == (1 if node.func.id in ("abs", "sqrt") else 2)
        ):
            for argument in node.args:
                self._check(argument, used, depth)
        else:
            piece = ast.unparse(node) if isinstance(node, ast.expr) else type(node).__name__
            raise ValueError(
                f"{self.what} {shown(self.text)}: {shown(piece)} is not allowed (use numbers, parameter "
                f"names, + - * / **, abs, min, max, sqrt{self.comparisons})"
            )

    def _evaluate(self, node: ast.AST, values: Mapping[str, ArrayLike]) -> tuple[Any, Any]:
        """``(value, scale)``: the value of ``node`` and the largest magnitude that went into it.

        The scale bounds the rounding error of sums and differences: ``0.3 - 0.2``
        carries the scale 0.3, not 0.1.
        """
        if isinstance(node, ast.Compare):
            left, left_scale = self._evaluate(node.left, values)
            result: Any = True
            for op, comparator in zip(node.ops, node.comparators, strict=True):
                right, right_scale = self._evaluate(comparator, values)
                # An infinite magnitude would make the tolerance infinite and the comparison hold
                # whatever the values: only finite magnitudes set it, and a side that is not finite fails.
                tolerance = RELATIVE_TOLERANCE * np.maximum(_finite(left_scale), _finite(right_scale))
                holds = _COMPARE[type(op)](left, right, tolerance)
                result = np.logical_and(result, holds & np.isfinite(left) & np.isfinite(right))
                left, left_scale = right, right_scale
            return result, 0.0
        if isinstance(node, ast.BinOp):
            (a, a_scale), (b, b_scale) = self._evaluate(node.left, values), self._evaluate(node.right, values)
            value = _BINARY[type(node.op)](a, b)
            if isinstance(node.op, ast.Add | ast.Sub):
                return value, np.maximum(_finite(a_scale), _finite(b_scale))
            return value, np.abs(value)
        if isinstance(node, ast.UnaryOp):
            value, scale = self._evaluate(node.operand, values)
            return _UNARY[type(node.op)](value), scale
        if isinstance(node, ast.Name):
            value = np.asarray(values[node.id], dtype=np.float64)
            return value, np.abs(value)
        if isinstance(node, ast.Call):
            assert isinstance(node.func, ast.Name)  # guaranteed by _check
            arguments = [self._evaluate(a, values) for a in node.args]
            value = _FUNCTIONS[node.func.id](*(v for v, _ in arguments))
            if node.func.id in ("abs", "min", "max"):  # the value is an argument's, with its scale
                return value, functools.reduce(np.maximum, [_finite(s) for _, s in arguments])
            return value, np.abs(value)
        assert isinstance(node, ast.Constant) and isinstance(node.value, int | float)  # by _check
        value = np.float64(node.value)  # NumPy arithmetic: overflow gives inf, not an error
        return value, np.abs(value)


class Constraint(_Formula):
    """A parsed inequality on named design parameters.

    Parameters
    ----------
    text : str
        For example ``"l1 + l2 <= 15"``.
    names : iterable of str, optional
        The parameter names the expression may use; an unknown name raises
        a ValueError that suggests the closest one.

    Attributes
    ----------
    text : str
    names : frozenset of str
        The parameter names the expression uses.
    """

    what = "constraint"
    comparisons = " and comparisons"

    def _check_top(self, tree: ast.expr) -> None:
        if not isinstance(tree, ast.Compare) or not all(type(op) in _COMPARE for op in tree.ops):
            raise ValueError(
                f"constraint {shown(self.text)} must be a comparison with <, <=, > or >=, e.g. 'l1 + l2 <= 15'"
            )

    def __call__(self, values: Mapping[str, ArrayLike]) -> NDArray[np.bool_]:
        """True where the constraint holds.

        Parameters
        ----------
        values : mapping of str to array_like
            At least the parameters in :attr:`names`; arrays broadcast.
        """
        return np.asarray(self._value(values), dtype=bool)


class Expression(_Formula):
    """A parsed expression of named design parameters, such as a cost ``"l1 + l2 + l3"``.

    It accepts what a constraint's sides accept (numbers, parameter names, ``+ - * / **``,
    ``abs``, ``min``, ``max``, ``sqrt``), and no comparison.

    Parameters
    ----------
    text : str
    names : iterable of str, optional
        The parameter names it may use.
    what : str
        What it is, in messages (default ``"expression"``).
    """

    what = "expression"

    def __init__(self, text: str, names: Iterable[str] | None = None, what: str = "expression") -> None:
        self.what = what
        super().__init__(text, names)

    def _check_top(self, tree: ast.expr) -> None:
        if isinstance(tree, ast.Compare):
            raise ValueError(
                f"{self.what} {shown(self.text)} must be an expression such as 'l1 + l2', not a comparison"
            )

    def __call__(self, values: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """Its value at each design (NaN or infinite where the expression is not finite there).

        Parameters
        ----------
        values : mapping of str to array_like
            At least the parameters in :attr:`names`; arrays broadcast.
        """
        return np.asarray(self._value(values), dtype=np.float64)


def _finite(scale: Any) -> Any:
    """``scale`` with its infinite or NaN magnitudes as 0: they bound no rounding error."""
    return np.where(np.isfinite(scale), scale, 0.0)
