"""The wire format: every value that crosses into or out of a student's kernel, as tagged JSON.

One module, used on both sides. The grader imports it to encode a case's arguments and the public
checks' data, and to decode what a kernel sends back; its *source* is sent into the kernel, where
the harness (``grader/kernels/harness.py``) and the public checks (``exercises/public_checks.py``)
run this very code. So it imports only the standard library, NumPy and (lazily) SymPy.

The format: ``None``, booleans, strings, integers and finite floats as themselves; lists as JSON
lists; dicts with string keys as JSON objects; everything else tagged with ``_type``::

    {"_type": "float", "value": "nan"}          # also "inf", "-inf" (JSON cannot spell them)
    {"_type": "bool", "value": true}            # a NumPy bool
    {"_type": "ndarray", "dtype": "float64", "shape": [3], "data": [1.0, "nan", 2.0]}
    {"_type": "ndarray", "dtype": "bool", "shape": [2], "data": [true, false]}
    {"_type": "tuple", "items": [...]}
    {"_type": "dict", "items": {"_type": ...}}  # a dict that has a key "_type"
    {"_type": "sympy", "tree": [...]}           # a SymPy expression or matrix, see below
    {"_type": "unsupported", "type": "generator"}

A number array crosses as float64 (integers too); NumPy numbers cross as Python floats; a complex
number, a custom object or a dict with keys that are not strings crosses as "unsupported".

A SymPy tree is ``[head, *args]``: ``["Symbol", "q1"]`` (or ``["Symbol", "l1", {"positive":
true}]`` with its assumptions), ``["Integer", "3"]``, ``["Rational", "1", "2"]``, ``["Float",
"0.5"]``, ``["pi"]``, ``["E"]``, ``["Add", t1, t2]``, ``["sin", t]``, ``["Matrix", rows, cols,
t11, t12, ...]`` (``"ImmutableMatrix"`` for an immutable one). ``decode`` builds only the heads it
knows, from SymPy's own classes; nothing is ``eval``-ed, ``sympify``-ed or unpickled, and sizes,
depth, digits and exponents are capped (``Limits``), so a hostile value can only fail to decode.

Examples
--------
>>> import numpy as np
>>> encode((np.array([1.0, float("nan")]), -0.0))
{'_type': 'tuple', 'items': [{'_type': 'ndarray', 'dtype': 'float64', 'shape': [2], 'data': [1.0, 'nan']}, -0.0]}
>>> decode(encode({"tol": float("inf")}))
{'tol': inf}
"""

import math
import re
from pathlib import Path
from typing import Any, Callable, NamedTuple

import numpy as np


class Limits(NamedTuple):
    """How much one value may hold, on either side of the boundary (the defaults are ``LIMITS``).

    A named tuple rather than a dataclass: this module also runs from its source, as a module
    that is not in ``sys.modules``, where a dataclass cannot always be built.
    """

    #: Entries of one array, list or dict.
    items: int = 1_000_000
    #: Nodes of a SymPy tree: of each SymPy object (encoding), of the whole value (decoding).
    nodes: int = 20_000
    #: Decoding: nesting of containers and of SymPy trees.
    depth: int = 200
    #: Encoding: nesting of containers.
    nesting: int = 50
    #: Digits of an integer (decoding); a larger integer is sent as a float.
    digits: int = 60
    #: Entries of a SymPy matrix.
    matrix: int = 400
    #: Largest literal exponent of a SymPy power.
    exponent: int = 1000


LIMITS = Limits()
#: An integer this large or larger is sent as a float.
_BIG_INT = 10**50
_SYMBOL = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,30}$")
_NON_FINITE = ("nan", "inf", "-inf")
#: The assumptions a symbol may be declared with (``sympy.Symbol("l1", positive=True)``).
_ASSUMPTIONS = frozenset((
    "commutative", "complex", "real", "extended_real", "imaginary", "hermitian", "antihermitian",
    "integer", "noninteger", "even", "odd", "prime", "composite", "rational", "irrational",
    "algebraic", "transcendental", "finite", "infinite", "zero", "nonzero", "positive", "negative",
    "nonnegative", "nonpositive", "extended_positive", "extended_negative", "extended_nonzero",
    "extended_nonnegative", "extended_nonpositive",
))


class DecodeError(ValueError):
    """A value that is not in the accepted form (malformed, too large, or not whitelisted)."""


class Unsupported:
    """A value whose type cannot cross the boundary (a generator, a custom object, ...)."""

    def __init__(self, type_name: str):
        self.type_name = type_name

    def __repr__(self) -> str:
        return f"<unsupported {self.type_name}>"


def source() -> str:
    """This module's text, as it is sent into a student's kernel."""
    return Path(__file__).read_text(encoding="utf-8")


# --- encoding ---------------------------------------------------------------------------------


def encode(value: Any, limits: Limits = LIMITS) -> Any:
    """``value`` as JSON-able data, tagged where JSON has no form of its own.

    Raises ``ValueError`` when the value is too large or too deeply nested for ``limits``.

    Examples
    --------
    >>> import sympy as sp
    >>> encode([1, 2.5, True, None, "RP"])
    [1, 2.5, True, None, 'RP']
    >>> encode(sp.sin(sp.Symbol("q1")))
    {'_type': 'sympy', 'tree': ['sin', ['Symbol', 'q1']]}
    >>> encode(iter([]))
    {'_type': 'unsupported', 'type': 'list_iterator'}
    """
    return _encode(value, limits, 0)


def _encode(x: Any, limits: Limits, depth: int) -> Any:
    if depth > limits.nesting:
        raise ValueError("value nested too deeply")
    if x is None or isinstance(x, (bool, str)):
        return x
    if isinstance(x, int):
        return x if abs(x) < _BIG_INT else float(x)
    if isinstance(x, float):
        return float(x) if math.isfinite(x) else {"_type": "float", "value": repr(float(x))}
    if isinstance(x, np.bool_):
        return {"_type": "bool", "value": bool(x)}
    if isinstance(x, (np.integer, np.floating)):
        return _encode(float(x), limits, depth + 1)
    if isinstance(x, np.ndarray):
        return _encode_array(np.asarray(x), limits)
    if isinstance(x, tuple):
        return {"_type": "tuple", "items": [_encode(v, limits, depth + 1) for v in x]}
    if isinstance(x, list):
        if len(x) > limits.items:
            raise ValueError("list too long")
        return [_encode(v, limits, depth + 1) for v in x]
    if isinstance(x, dict):
        if not all(isinstance(k, str) for k in x):
            return {"_type": "unsupported", "type": type(x).__name__[:60]}
        if len(x) > limits.items:
            raise ValueError("dict too long")
        items = {k: _encode(v, limits, depth + 1) for k, v in x.items()}
        return {"_type": "dict", "items": items} if "_type" in items else items
    try:
        import sympy

        if isinstance(x, (sympy.Basic, sympy.MatrixBase)):
            return {"_type": "sympy", "tree": _tree(x, [limits.nodes], sympy)}
    except ImportError:
        pass
    return {"_type": "unsupported", "type": type(x).__name__[:60]}


def _encode_array(a: np.ndarray, limits: Limits) -> dict:
    if a.dtype == bool:
        return {"_type": "ndarray", "dtype": "bool", "shape": list(a.shape), "data": a.ravel().tolist()}
    if a.dtype.kind not in "biuf":
        return {"_type": "unsupported", "type": "ndarray of " + str(a.dtype)}
    if a.size > limits.items:
        raise ValueError("array too large")
    flat = [v if math.isfinite(v) else repr(v) for v in a.astype(float).ravel().tolist()]
    return {"_type": "ndarray", "dtype": "float64", "shape": list(a.shape), "data": flat}


def _tree(x: Any, budget: list, sympy) -> list:
    budget[0] -= 1
    if budget[0] < 0:
        raise ValueError("expression too large")
    if isinstance(x, sympy.MatrixBase):
        head = "ImmutableMatrix" if isinstance(x, sympy.Basic) else "Matrix"  # mutable matrices are not Basic
        return [head, x.rows, x.cols, *[_tree(e, budget, sympy) for e in x]]
    if x.is_Symbol:
        given = {str(k): bool(v) for k, v in (getattr(x, "_assumptions_orig", None) or {}).items() if v is not None}
        return ["Symbol", x.name, given] if given else ["Symbol", x.name]
    if x.is_Integer:
        return ["Integer", str(int(x))]
    if x.is_Rational:
        return ["Rational", str(int(x.p)), str(int(x.q))]
    if x.is_Float:
        return ["Float", repr(float(x))]
    for name in _CONSTANTS:
        if x is getattr(sympy, name):
            return [name]
    return [type(x).__name__, *[_tree(a, budget, sympy) for a in x.args]]


_CONSTANTS = ("pi", "E", "zoo", "oo", "nan", "I")


# --- decoding ---------------------------------------------------------------------------------


def decode(data: Any, limits: Limits = LIMITS, *, plain: bool = False) -> Any:
    """Decode JSON ``data`` into Python, NumPy and SymPy values, through a whitelist.

    With ``plain=True``, SymPy values come back plain: symbols without their assumptions and
    every matrix immutable (how the grader judges a student's values).

    Raises
    ------
    DecodeError
        When ``data`` is malformed, too large for ``limits``, or uses what is not accepted.

    Examples
    --------
    >>> decode({"_type": "sympy", "tree": ["Mul", ["Integer", "2"], ["Symbol", "q1"]]})
    2*q1
    >>> decode({"_type": "sympy", "tree": ["__import__", ["Symbol", "os"]]})
    Traceback (most recent call last):
    ...
    exercises.wire.DecodeError: expression uses '__import__', which is not accepted
    """
    return _Reader(limits, plain).value(data, 0)


class _Reader:
    """One decoding: its limits, and the nodes it has left."""

    def __init__(self, limits: Limits, plain: bool):
        self.limits, self.plain, self.nodes = limits, plain, limits.nodes

    def spend(self, depth: int, what: str = "value") -> None:
        self.nodes -= 1
        if self.nodes < 0 or depth > self.limits.depth:
            raise DecodeError(f"{what} too large or too deeply nested")

    def value(self, data: Any, depth: int) -> Any:
        self.spend(depth)
        if data is None or isinstance(data, (bool, str)):
            return data
        if isinstance(data, int):
            if abs(data) > 10**self.limits.digits:
                raise DecodeError("integer too large")
            return data
        if isinstance(data, float):
            return data
        if isinstance(data, list):
            return [self.value(v, depth + 1) for v in data]
        if isinstance(data, dict):
            if "_type" not in data:
                return self.mapping(data, depth)
            kind = data["_type"]
            read = _TAGS.get(kind) if isinstance(kind, str) else None
            if read is None:
                raise DecodeError(f"unknown tag {str(kind)[:40]!r}")
            return read(self, data, depth)
        raise DecodeError(f"unexpected JSON value of type {type(data).__name__}")

    def mapping(self, data: dict, depth: int) -> dict:
        if not all(isinstance(k, str) for k in data):
            raise DecodeError("dict with keys that are not strings")
        return {k: self.value(v, depth + 1) for k, v in data.items()}


def _read_float(reader: _Reader, data: dict, depth: int) -> float:
    text = data.get("value")
    if text not in _NON_FINITE:
        raise DecodeError(f"bad float {text!r}")
    return float(text)


def _read_bool(reader: _Reader, data: dict, depth: int):
    return np.bool_(bool(data.get("value")))


def _read_tuple(reader: _Reader, data: dict, depth: int) -> tuple:
    items = data.get("items")
    if not isinstance(items, list):
        raise DecodeError("tuple without items")
    return tuple(reader.value(v, depth + 1) for v in items)


def _read_dict(reader: _Reader, data: dict, depth: int) -> dict:
    items = data.get("items")
    if not isinstance(items, dict):
        raise DecodeError("dict without items")
    return reader.mapping(items, depth)


def _read_unsupported(reader: _Reader, data: dict, depth: int) -> Unsupported:
    return Unsupported(str(data.get("type", "?"))[:80])


def _read_ndarray(reader: _Reader, data: dict, depth: int) -> np.ndarray:
    most = reader.limits.items
    shape, flat, dtype = data.get("shape"), data.get("data"), data.get("dtype", "float64")
    if not isinstance(shape, list) or not all(isinstance(s, int) and not isinstance(s, bool) and 0 <= s <= most
                                              for s in shape):
        raise DecodeError("ndarray with a bad shape")
    size = math.prod(shape)
    if size > most or not isinstance(flat, list) or len(flat) != size:
        raise DecodeError("ndarray whose data does not fit its shape")
    if dtype == "bool":
        if not all(isinstance(x, bool) for x in flat):
            raise DecodeError("bool ndarray with non-bool data")
        return np.array(flat, dtype=bool).reshape(shape)
    out = np.empty(size, dtype=np.float64)
    for i, x in enumerate(flat):
        if isinstance(x, bool) or not isinstance(x, (int, float, str)):
            raise DecodeError("ndarray with non-numeric data")
        if isinstance(x, str):
            if x not in _NON_FINITE:
                raise DecodeError("ndarray with non-numeric data")
            x = float(x)
        if isinstance(x, int) and abs(x) > 10**reader.limits.digits:
            raise DecodeError("ndarray with an integer too large")
        out[i] = float(x)
    return out.reshape(shape)


def _read_sympy(reader: _Reader, data: dict, depth: int):
    import sympy

    return _build(reader, data.get("tree"), 0, sympy)


#: What each tag is read by: ``read(reader, data, depth)``. A tag not here is refused.
_TAGS: dict[str, Callable[[_Reader, dict, int], Any]] = {
    "float": _read_float, "bool": _read_bool, "ndarray": _read_ndarray, "tuple": _read_tuple,
    "dict": _read_dict, "sympy": _read_sympy, "unsupported": _read_unsupported,
}

#: The SymPy functions a tree may use, by head (besides numbers, symbols, constants and matrices).
_FUNCTIONS = (
    "Add", "Mul", "Pow", "sin", "cos", "tan", "cot", "sec", "csc", "asin", "acos", "atan", "atan2",
    "sinh", "cosh", "tanh", "exp", "log", "Abs", "sign",
)


def _build(reader: _Reader, tree: Any, depth: int, sp):
    reader.spend(depth, "expression")
    if not isinstance(tree, list) or not tree or not isinstance(tree[0], str):
        raise DecodeError("malformed expression tree")
    head, args = tree[0], tree[1:]
    if head == "Symbol":
        return _symbol(args, reader.plain, sp)
    if head == "Integer":
        return sp.Integer(_ints(args, 1, reader.limits)[0])
    if head == "Rational":
        p, q = _ints(args, 2, reader.limits)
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
    if head in _CONSTANTS:
        if head == "I":
            raise DecodeError("complex numbers are not expected")
        return getattr(sp, head)
    if head in ("Matrix", "ImmutableMatrix"):
        rows, cols = _ints(args[:2], 2, reader.limits)
        entries = args[2:]
        if rows < 0 or cols < 0 or rows * cols != len(entries) or rows * cols > reader.limits.matrix:
            raise DecodeError("bad matrix")
        kind = sp.ImmutableMatrix if reader.plain or head == "ImmutableMatrix" else sp.Matrix
        return kind(rows, cols, [_build(reader, e, depth + 1, sp) for e in entries])
    if head not in _FUNCTIONS:
        raise DecodeError(f"expression uses {head[:40]!r}, which is not accepted")
    children = [_build(reader, a, depth + 1, sp) for a in args]
    if head == "Pow":
        if len(children) != 2:
            raise DecodeError("Pow takes two arguments")
        exponent = children[1]
        if exponent.is_Number and abs(float(exponent)) > reader.limits.exponent:
            raise DecodeError("exponent too large")
    try:
        return getattr(sp, head)(*children)
    except (TypeError, ValueError) as exc:
        raise DecodeError(f"{head}: {exc}") from None


def _symbol(args: list, plain: bool, sp):
    if len(args) not in (1, 2) or not isinstance(args[0], str) or not _SYMBOL.match(args[0]):
        raise DecodeError("bad symbol name")
    given = args[1] if len(args) == 2 else {}
    if not isinstance(given, dict) or not all(k in _ASSUMPTIONS and isinstance(v, bool) for k, v in given.items()):
        raise DecodeError("bad symbol assumptions")
    if plain or not given:
        return sp.Symbol(args[0])
    try:
        return sp.Symbol(args[0], **given)
    except Exception:  # noqa: BLE001 - contradictory assumptions, say
        raise DecodeError("bad symbol assumptions") from None


def _ints(args: list, count: int, limits: Limits) -> list[int]:
    if len(args) != count:
        raise DecodeError("wrong number of integer arguments")
    out = []
    for a in args:
        if isinstance(a, bool) or not isinstance(a, (int, str)):
            raise DecodeError("bad integer")
        text = str(a)
        if len(text) > limits.digits or not re.fullmatch(r"-?\d+", text):
            raise DecodeError("bad integer")
        out.append(int(text))
    return out


# --- arguments after a call --------------------------------------------------------------------


def unchanged(value: Any, sent: Any, depth: int = 0) -> bool:
    """Whether an argument is as it was when it crossed (``sent``: a second decode of the same wire).

    >>> a = np.zeros(2); b = a.copy(); a[0] = 1.0
    >>> unchanged(b.copy(), b), unchanged(a, b), unchanged([float("nan")], [float("nan")])
    (True, False, True)
    """
    if depth > 50:
        return True
    if isinstance(sent, np.ndarray):
        return isinstance(value, np.ndarray) and value.shape == sent.shape and bool(
            np.array_equal(value, sent, equal_nan=True))
    if isinstance(sent, (list, tuple)):
        return type(value) is type(sent) and len(value) == len(sent) and all(
            unchanged(x, y, depth + 1) for x, y in zip(value, sent))
    if isinstance(sent, dict):
        return isinstance(value, dict) and value.keys() == sent.keys() and all(
            unchanged(value[k], sent[k], depth + 1) for k in sent)
    if isinstance(sent, (int, float)) and not isinstance(sent, bool):  # a list's entry, say
        return isinstance(value, (int, float)) and (value == sent or (value != value and sent != sent))
    if hasattr(sent, "shape") and hasattr(sent, "applyfunc"):  # a SymPy Matrix, which is mutable
        try:
            return value.shape == sent.shape and bool(value == sent)
        except Exception:  # noqa: BLE001
            return False
    return True  # strings and SymPy expressions cannot be changed in place


def changed_in_place(args: tuple, kwargs: dict, sent: tuple, parameters: Callable[[], list]) -> list:
    """The names of the arguments a call changed in place: ``sent`` is ``(args, kwargs)`` decoded a
    second time before the call; ``parameters()`` the function's parameter names (asked only when a
    positional argument changed).

    >>> changed_in_place((np.ones(1),), {"k": [2]}, ((np.zeros(1),), {"k": [2]}), lambda: ["w"])
    ['w']
    """
    moved = [k for k, (a, b) in enumerate(zip(args, sent[0])) if not unchanged(a, b)]
    named = [k for k in kwargs if not unchanged(kwargs[k], sent[1].get(k))]
    if not moved:
        return named
    names = parameters()
    return [names[k] if k < len(names) else f"argument {k + 1}" for k in moved] + named


# --- the cost of decoding and comparing, before decoding ----------------------------------------

#: What a SymPy value may hold to be decoded and compared in the grader's own process (see
#: ``cheap_to_judge``); anything bigger is judged in a bounded child process instead.
CHEAP_NODES = 5_000
CHEAP_DIGITS = 600
CHEAP_EXPONENT = 16


def cheap_to_judge(value: Any, limits: Limits = LIMITS) -> bool:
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
        return _cheap(value, budget, 0, limits.depth)
    except RecursionError:
        return False


def _cheap(value: Any, budget: dict, depth: int, deepest: int) -> bool:
    budget["nodes"] -= 1
    if budget["nodes"] < 0 or depth > deepest:
        return False
    if isinstance(value, list):
        return all(_cheap(v, budget, depth + 1, deepest) for v in value)
    if not isinstance(value, dict):
        return True
    kind = value.get("_type")
    if kind == "sympy":
        return _cheap_tree(value.get("tree"), budget, depth + 1, deepest)
    if kind in ("ndarray", "float", "bool", "unsupported"):
        return True  # numbers only, at most the capped size of a result: cheap whatever they are
    if kind == "dict":  # its items are values of their own, whatever their keys say
        items = value.get("items")
        return not isinstance(items, dict) or all(_cheap(v, budget, depth + 1, deepest) for v in items.values())
    return all(_cheap(v, budget, depth + 1, deepest) for v in value.values() if isinstance(v, (list, dict)))


def _cheap_tree(tree: Any, budget: dict, depth: int, deepest: int) -> bool:
    budget["nodes"] -= 1
    if budget["nodes"] < 0 or depth > deepest or not isinstance(tree, list) or not tree:
        return False
    head, args = tree[0], tree[1:]
    if head in ("Integer", "Rational", "Float"):
        budget["digits"] -= sum(len(str(a)) for a in args)
        return budget["digits"] >= 0
    if head in ("Matrix", "ImmutableMatrix"):
        return all(_cheap_tree(a, budget, depth + 1, deepest) for a in args[2:])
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
            return _cheap_tree(args[0], budget, depth + 1, deepest)
        finally:
            budget["power"] = saved
    return all(_cheap_tree(a, budget, depth + 1, deepest) for a in args if isinstance(a, list))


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
