"""Values from a student's kernel: tagged JSON, decoded through a whitelist.

The kernel's harness encodes each return value as JSON: numbers, strings, booleans, ``None``,
lists, and tagged objects::

    {"_type": "ndarray", "dtype": "float64", "shape": [3], "data": [...]}
    {"_type": "tuple", "items": [...]}
    {"_type": "bool", "value": true}            # a NumPy bool
    {"_type": "sympy", "tree": [...]}           # an expression tree, see below
    {"_type": "unsupported", "type": "generator"}

A SymPy tree is ``[head, *args]``: ``["Symbol", "q1"]``, ``["Integer", "3"]``,
``["Rational", "1", "2"]``, ``["Float", "0.5"]``, ``["pi"]``, ``["E"]``, ``["Add", t1, t2]``,
``["sin", t]``, ``["Matrix", rows, cols, t11, t12, ...]``. Only the heads in ``_HEADS`` are
built, from SymPy's own classes; nothing is ``eval``-ed, ``sympify``-ed or unpickled, and sizes
are capped, so a hostile value can only fail to decode.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

MAX_NODES = 20_000
MAX_DEPTH = 200
MAX_DIGITS = 60
MAX_ARRAY = 1_000_000
_SYMBOL = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,30}$")


class DecodeError(ValueError):
    """A value from the kernel that is not in the accepted form."""


class Unsupported:
    """A value whose type cannot cross the boundary (a generator, a custom object, ...)."""

    def __init__(self, type_name: str):
        self.type_name = type_name

    def __repr__(self) -> str:
        return f"<unsupported {self.type_name}>"


def decode(value: Any) -> Any:
    """Decode a JSON value from the kernel into Python, NumPy and SymPy values."""
    budget = [MAX_NODES]
    return _decode(value, 0, budget)


def _decode(value: Any, depth: int, budget: list[int]) -> Any:
    budget[0] -= 1
    if budget[0] < 0 or depth > MAX_DEPTH:
        raise DecodeError("value too large or too deeply nested")
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, int):
        if abs(value) > 10**MAX_DIGITS:
            raise DecodeError("integer too large")
        return value
    if isinstance(value, float):
        return value
    if isinstance(value, list):
        return [_decode(v, depth + 1, budget) for v in value]
    if isinstance(value, dict):
        kind = value.get("_type")
        if kind == "ndarray":
            return _ndarray(value)
        if kind == "tuple":
            items = value.get("items")
            if not isinstance(items, list):
                raise DecodeError("tuple without items")
            return tuple(_decode(v, depth + 1, budget) for v in items)
        if kind == "bool":
            return np.bool_(bool(value.get("value")))
        if kind == "float":  # NaN and infinities, which JSON cannot spell
            text = value.get("value")
            if text not in ("nan", "inf", "-inf"):
                raise DecodeError(f"bad float {text!r}")
            return float(text)
        if kind == "sympy":
            return _sympy(value.get("tree"), 0, budget)
        if kind == "unsupported":
            return Unsupported(str(value.get("type", "?"))[:80])
        raise DecodeError(f"unknown tag {str(kind)[:40]!r}")
    raise DecodeError(f"unexpected JSON value of type {type(value).__name__}")


def _ndarray(value: dict) -> np.ndarray:
    shape, data, dtype = value.get("shape"), value.get("data"), value.get("dtype", "float64")
    if not isinstance(shape, list) or not all(isinstance(s, int) and 0 <= s <= MAX_ARRAY for s in shape):
        raise DecodeError("ndarray with a bad shape")
    size = math.prod(shape)
    if size > MAX_ARRAY or not isinstance(data, list) or len(data) != size:
        raise DecodeError("ndarray whose data does not fit its shape")
    if dtype == "bool":
        if not all(isinstance(x, bool) for x in data):
            raise DecodeError("bool ndarray with non-bool data")
        return np.array(data, dtype=bool).reshape(shape)
    out = np.empty(size, dtype=np.float64)
    for i, x in enumerate(data):
        if isinstance(x, bool) or not isinstance(x, (int, float, str)):
            raise DecodeError("ndarray with non-numeric data")
        if isinstance(x, str):
            if x not in ("nan", "inf", "-inf"):
                raise DecodeError("ndarray with non-numeric data")
            x = float(x)
        if isinstance(x, int) and abs(x) > 10**MAX_DIGITS:
            raise DecodeError("ndarray with an integer too large")
        out[i] = float(x)
    return out.reshape(shape)


def _heads():
    import sympy as sp

    return {
        "Add": sp.Add, "Mul": sp.Mul, "Pow": sp.Pow,
        "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "cot": sp.cot, "sec": sp.sec, "csc": sp.csc,
        "asin": sp.asin, "acos": sp.acos, "atan": sp.atan, "atan2": sp.atan2,
        "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh,
        "exp": sp.exp, "log": sp.log, "Abs": sp.Abs, "sign": sp.sign,
    }


_HEADS_CACHE: dict[str, Any] = {}


def _sympy(tree: Any, depth: int, budget: list[int]):
    import sympy as sp

    if not _HEADS_CACHE:
        _HEADS_CACHE.update(_heads())
    budget[0] -= 1
    if budget[0] < 0 or depth > MAX_DEPTH:
        raise DecodeError("expression too large or too deeply nested")
    if not isinstance(tree, list) or not tree or not isinstance(tree[0], str):
        raise DecodeError("malformed expression tree")
    head, args = tree[0], tree[1:]
    if head == "Symbol":
        if len(args) != 1 or not isinstance(args[0], str) or not _SYMBOL.match(args[0]):
            raise DecodeError("bad symbol name")
        return sp.Symbol(args[0])
    if head == "Integer":
        return sp.Integer(_int(args, 1)[0])
    if head == "Rational":
        p, q = _int(args, 2)
        if q == 0:
            raise DecodeError("rational with a zero denominator")
        return sp.Rational(p, q)
    if head == "Float":
        if len(args) != 1 or not isinstance(args[0], str) or len(args[0]) > 40:
            raise DecodeError("bad float")
        try:
            return sp.Float(float(args[0]))
        except ValueError:
            raise DecodeError("bad float") from None
    if head in ("pi", "E", "zoo", "oo", "nan", "I"):
        if head == "I":
            raise DecodeError("complex numbers are not expected")
        return {"pi": sp.pi, "E": sp.E, "zoo": sp.zoo, "oo": sp.oo, "nan": sp.nan}[head]
    if head == "Matrix":
        rows, cols = _int(args[:2], 2)
        entries = args[2:]
        if rows < 0 or cols < 0 or rows * cols != len(entries) or rows * cols > 400:
            raise DecodeError("bad matrix")
        return sp.ImmutableMatrix(rows, cols, [_sympy(e, depth + 1, budget) for e in entries])
    build = _HEADS_CACHE.get(head)
    if build is None:
        raise DecodeError(f"expression uses {head[:40]!r}, which is not accepted")
    children = [_sympy(a, depth + 1, budget) for a in args]
    if head == "Pow":
        if len(children) != 2:
            raise DecodeError("Pow takes two arguments")
        exponent = children[1]
        if exponent.is_Number and abs(float(exponent)) > 1000:
            raise DecodeError("exponent too large")
    try:
        return build(*children)
    except (TypeError, ValueError) as exc:
        raise DecodeError(f"{head}: {exc}") from None


def _int(args: list, count: int) -> list[int]:
    if len(args) != count:
        raise DecodeError("wrong number of integer arguments")
    out = []
    for a in args:
        if isinstance(a, bool) or not isinstance(a, (int, str)):
            raise DecodeError("bad integer")
        text = str(a)
        if len(text) > MAX_DIGITS or not re.fullmatch(r"-?\d+", text):
            raise DecodeError("bad integer")
        out.append(int(text))
    return out


#: What a SymPy value may hold to be decoded and compared in the grader's own process (see
#: ``cheap_to_judge``); anything bigger is judged in a bounded child process instead.
CHEAP_NODES = 5_000
CHEAP_DIGITS = 600
CHEAP_EXPONENT = 16


def cheap_to_judge(value: Any) -> bool:
    """Whether decoding and comparing ``value`` (raw JSON from the kernel) is cheap for sure.

    SymPy evaluates numbers exactly as it builds an expression: ``((10**1000)**1000)**1000`` is
    computed digit by digit, in C, beyond any signal's reach. A value is cheap when it has few
    nodes, few digits in its number literals, and only small literal exponents, whose product
    along any chain of powers of powers stays small (``sqrt(x**2 + y**2)``: 2 x 1/2). The right
    answers of the course are all cheap; the grader judges the rest under a bound (``bounded.py``).

    Examples
    --------
    >>> cheap_to_judge({"_type": "sympy", "tree": ["Pow", ["Symbol", "q1"], ["Integer", "2"]]})
    True
    >>> tower = ["Pow", ["Pow", ["Integer", "10"], ["Integer", "1000"]], ["Integer", "1000"]]
    >>> cheap_to_judge({"_type": "sympy", "tree": tower})
    False
    >>> ten = ["Add", ["Integer", "10"], ["Symbol", "q1"], ["Mul", ["Integer", "-1"], ["Symbol", "q1"]]]
    >>> cheap_to_judge({"_type": "sympy", "tree": ["Pow", ["Pow", ten, ["Integer", "9"]], ["Integer", "9"]]})
    False
    """
    budget = {"nodes": CHEAP_NODES, "digits": CHEAP_DIGITS}
    try:
        return _cheap(value, budget, 0)
    except RecursionError:
        return False


def _cheap(value: Any, budget: dict, depth: int) -> bool:
    budget["nodes"] -= 1
    if budget["nodes"] < 0 or depth > MAX_DEPTH:
        return False
    if isinstance(value, list):
        return all(_cheap(v, budget, depth + 1) for v in value)
    if isinstance(value, dict):
        if value.get("_type") == "sympy":
            return _cheap_tree(value.get("tree"), budget, depth + 1)
        if value.get("_type") == "ndarray":
            return True  # numbers only, at most the capped size of a result: cheap whatever they are
        return all(_cheap(v, budget, depth + 1) for v in value.values() if isinstance(v, (list, dict)))
    return True


def _cheap_tree(tree: Any, budget: dict, depth: int) -> bool:
    budget["nodes"] -= 1
    if budget["nodes"] < 0 or depth > MAX_DEPTH or not isinstance(tree, list) or not tree:
        return False
    head, args = tree[0], tree[1:]
    if head in ("Integer", "Rational", "Float"):
        budget["digits"] -= sum(len(str(a)) for a in args)
        return budget["digits"] >= 0
    if head == "Matrix":
        return all(_cheap_tree(a, budget, depth + 1) for a in args[2:])
    if head == "Pow":
        # whatever its base looks like (``10 + q1 - q1`` is the number 10 once built), a power is
        # cheap only with a small literal exponent, and powers of powers only up to a small total
        if len(args) != 2 or not _small_exponent(args[1]):
            return False
        power = budget.get("power", 1) * max(abs(int(t)) for t in args[1][1:])
        if power > CHEAP_EXPONENT:
            return False
        saved, budget["power"] = budget.get("power", 1), power
        try:
            return _cheap_tree(args[0], budget, depth + 1)
        finally:
            budget["power"] = saved
    return all(_cheap_tree(a, budget, depth + 1) for a in args if isinstance(a, list))


def _small_exponent(tree: Any) -> bool:
    if not isinstance(tree, list) or not tree:
        return False
    if tree[0] == "Integer" and len(tree) == 2:
        text = str(tree[1])
        return re.fullmatch(r"-?\d{1,3}", text) is not None and abs(int(text)) <= CHEAP_EXPONENT
    if tree[0] == "Rational" and len(tree) == 3:
        texts = [str(t) for t in tree[1:]]
        return all(re.fullmatch(r"-?\d{1,3}", t) for t in texts) and all(abs(int(t)) <= CHEAP_EXPONENT for t in texts)
    return False
