"""One wire format, both ways: every tag of ``exercises/wire.py`` survives the trip into a kernel
(the grader encodes, the harness and the public checks decode) and out of it (the harness
encodes, the grader decodes), and the harness and the checks cell really run that module's code.

The harness runs in-process (``call_in_process``: the very source sent into kernels, with a
stand-in for IPython's publisher, so every value crosses real JSON); the checks cell is built as a
release builds it and run in this process.
"""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from exercises import wire
from exercises.catalog import EXERCISES
from exercises.checks import known_wrong_data
from exercises.wire import encode
from grader.course import cells
from grader.judging import codec
from grader.judging.cases import plan
from grader.kernels import session
from grader.options import Options

MAX_BYTES = Options().max_value_bytes
q1, q2 = sp.symbols("q1 q2")
l1 = sp.Symbol("l1", positive=True)
r1 = sp.Symbol("r1", real=True)


class Gone:
    """What an unsupported value arrives as: an ``Unsupported`` named so."""

    def __init__(self, type_name):
        self.type_name = type_name


#: (name, value, what the other side gets): every tag, and the values each tag has edges for.
CASES = [
    ("none", None, None),
    ("str", "RPR", "RPR"),
    ("true", True, True),
    ("int", -7, -7),
    ("float", 2.5, 2.5),
    ("nan", float("nan"), float("nan")),
    ("inf", float("inf"), float("inf")),
    ("-inf", float("-inf"), float("-inf")),
    ("-0.0", -0.0, -0.0),
    ("numpy float", np.float64(0.25), 0.25),
    ("numpy nan", np.float64("nan"), float("nan")),
    ("numpy int", np.int64(3), 3.0),
    ("numpy bool", np.bool_(True), np.bool_(True)),
    ("complex", 1 + 2j, Gone("complex")),
    ("float array", np.array([[1.0, -0.0], [np.nan, -np.inf]]), np.array([[1.0, -0.0], [np.nan, -np.inf]])),
    ("int array", np.array([1, -2, 3]), np.array([1.0, -2.0, 3.0])),
    ("bool array", np.array([[True, False]]), np.array([[True, False]])),
    ("empty array", np.zeros((0, 3)), np.zeros((0, 3))),
    ("0-d array", np.array(4.5), np.array(4.5)),
    ("complex array", np.array([1j]), Gone("ndarray of complex128")),
    ("tuple", (1, 2.0), (1, 2.0)),
    ("empty tuple", (), ()),
    ("nested", [(1, [np.eye(2), {"a": (None, "x")}]), []], [(1, [np.eye(2), {"a": (None, "x")}]), []]),
    ("dict", {"tol": 1e-3, "inner": {"b": [float("inf")]}}, {"tol": 1e-3, "inner": {"b": [float("inf")]}}),
    ("dict with a _type key", {"_type": "sympy", "tree": 1}, {"_type": "sympy", "tree": 1}),
    ("dict with other keys", {1: "a"}, Gone("dict")),
    ("generator", (x for x in ()), Gone("generator")),
    ("symbol", q1, q1),
    ("symbol with assumptions", l1, l1),
    ("expression", sp.Rational(1, 2) * sp.sin(q1) ** 2 + sp.exp(-q2) * l1 - sp.pi + sp.E,
     sp.Rational(1, 2) * sp.sin(q1) ** 2 + sp.exp(-q2) * l1 - sp.pi + sp.E),
    ("functions", sp.atan2(q1, q2) + sp.Abs(sp.cos(r1)) + sp.log(sp.Float(0.5) + q2),
     sp.atan2(q1, q2) + sp.Abs(sp.cos(r1)) + sp.log(sp.Float(0.5) + q2)),
    ("infinities", [sp.oo, sp.zoo, sp.nan], [sp.oo, sp.zoo, sp.nan]),
    ("matrix", sp.Matrix([[q1, 0], [sp.cos(r1), 2]]), sp.Matrix([[q1, 0], [sp.cos(r1), 2]])),
    ("immutable matrix", sp.ImmutableMatrix([[l1, -1]]), sp.ImmutableMatrix([[l1, -1]])),
    ("empty matrix", sp.Matrix(0, 0, []), sp.Matrix(0, 0, [])),
]
IDS = [c[0] for c in CASES]


def same(a, b) -> bool:
    """``a`` is ``b``'s value and type: NaN equals NaN, ``-0.0`` is not ``0.0``, a SymPy symbol
    keeps its assumptions, a matrix its mutability."""
    if isinstance(b, Gone):
        return type(a).__name__ == "Unsupported" and a.type_name == b.type_name
    if type(a) is not type(b):
        return False
    if isinstance(b, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b, equal_nan=b.dtype != bool) and (
            b.dtype == bool or np.array_equal(np.signbit(a), np.signbit(b)))
    if isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))
    if isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(b, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in b)
    if b is sp.nan:
        return a is sp.nan
    return bool(a == b)


def as_sent(value):
    """``value`` as the format carries it: NumPy numbers as floats, number arrays as float64."""
    if isinstance(value, (np.integer, np.floating)) and not isinstance(value, np.bool_):
        return float(value)
    if isinstance(value, np.ndarray) and value.dtype.kind in "iuf":
        return value.astype(np.float64)
    if isinstance(value, (list, tuple)):
        return type(value)(as_sent(v) for v in value)
    if isinstance(value, dict):
        return {k: as_sent(v) for k, v in value.items()}
    return value


def harness_calls(func, wire_cases):
    """What the harness sends for ``func`` called on each case of ``wire_cases``."""
    return session.call_in_process({"f": func}, "f", wire_cases, max_value_bytes=MAX_BYTES, call_timeout=5.0)


@functools.lru_cache(maxsize=1)
def released_checks_source() -> str:
    return cells.checks_source(EXERCISES["01_rigid_motion"])


def checks_cell(wire_source: str | None = None) -> dict:
    """The namespace of a checks cell, as released; run with ``wire_source`` in place of the wire
    module's own source when given."""
    source = released_checks_source()
    if wire_source is not None:
        own = json.dumps(wire.source())
        assert own in source, "the checks cell does not hold the wire module's source"
        source = source.replace(own, json.dumps(wire_source))
    ns: dict = {}
    exec(compile(source, "checks", "exec"), ns)  # noqa: S102 - our own source
    return ns


def check_with(ns: dict, args: list, kwargs: dict, func) -> None:
    """Run the checks cell of ``ns`` on ``func``, with one case of these (already encoded) arguments."""
    ns["_checks_"]._PUBLIC = {"t": {"compare": "allclose", "options": {}, "cases": [
        {"label": "a case", "args": args, "kwargs": kwargs, "expected": 0.0, "mistakes": []}]}}
    try:
        ns["check"]("t", func)
    except ns["_checks_"].PublicCheckFailed:  # the function's answer is not what matters here
        pass


# --- the grader encodes, the kernel decodes ---------------------------------------------------


@pytest.mark.parametrize("name,value,arrives", CASES, ids=IDS)
def test_an_argument_reaches_the_students_function_through_the_harness(name, value, arrives):
    received = []

    def f(*args, **kwargs):
        received.append((args, kwargs))
        return 0.0

    sent = harness_calls(f, [{"args": encode([value]), "kwargs": encode({"x": value})}])
    assert sent[0]["status"] == "returned", sent
    (args, kwargs), = received
    assert len(args) == 1 and same(args[0], arrives), (args[0], arrives)
    assert list(kwargs) == ["x"] and same(kwargs["x"], arrives), (kwargs["x"], arrives)


@pytest.mark.parametrize("name,value,arrives", CASES, ids=IDS)
def test_an_argument_reaches_the_students_function_through_the_public_checks(name, value, arrives, capsys):
    received = []

    def f(*args, **kwargs):
        received.append((args, kwargs))
        return 0.0

    check_with(checks_cell(), json.loads(json.dumps(encode([value]))), json.loads(json.dumps(encode({"x": value}))), f)
    assert received, capsys.readouterr().out
    (args, kwargs), = received
    assert len(args) == 1 and same(args[0], arrives), (args[0], arrives)
    assert same(kwargs["x"], arrives), (kwargs["x"], arrives)


def test_nan_and_infinite_arguments_reach_the_students_function_as_floats(capsys):
    values = [float("nan"), float("inf"), float("-inf")]
    got = []

    def f(a, b, c, tol):
        got.append([a, b, c, tol])
        return 0.0

    harness_calls(f, [{"args": encode(values), "kwargs": encode({"tol": float("inf")})}])
    check_with(checks_cell(), encode(values), encode({"tol": float("-inf")}), f)
    assert len(got) == 2, capsys.readouterr().out
    for a, b, c, tol in got:
        assert all(type(x) is float for x in (a, b, c, tol)), [type(x) for x in (a, b, c, tol)]
        assert math.isnan(a) and b == math.inf and c == -math.inf and abs(tol) == math.inf


# --- the kernel encodes, the grader decodes ---------------------------------------------------


@pytest.mark.parametrize("name,value,arrives", CASES, ids=IDS)
def test_a_returned_value_reaches_the_grader_through_the_harness(name, value, arrives):
    sent = harness_calls(lambda: value, [{"args": [], "kwargs": {}}])
    assert sent[0]["status"] == "returned", sent
    got = wire.decode(sent[0]["value"])
    assert same(got, arrives), (got, arrives)


def test_the_grader_judges_sympy_values_plain():
    value = [l1 * r1, sp.Matrix([[r1]]), sp.ImmutableMatrix([[l1]])]
    sent = harness_calls(lambda: value, [{"args": [], "kwargs": {}}])
    got = codec.decode(sent[0]["value"])
    l1_, r1_ = sp.Symbol("l1"), sp.Symbol("r1")
    assert same(got, [l1_ * r1_, sp.ImmutableMatrix([[r1_]]), sp.ImmutableMatrix([[l1_]])]), got
    assert got[0] != value[0]  # the assumptions are gone, as they always were on the grader's side


# --- the data the course ships ------------------------------------------------------------------


@pytest.mark.parametrize("exercise", list(EXERCISES))
def test_every_value_the_course_sends_into_kernels_arrives_as_it_was(exercise):
    ex = EXERCISES[exercise]
    public = json.loads(json.dumps(cells.public_data(ex), allow_nan=False))
    for task in ex.tasks:
        for case, sent in zip(task.public(), public[task.name]["cases"]):
            expected = task.expected(case)
            assert same(wire.decode(sent["args"]), as_sent(list(case.args))), (task.name, case.label)
            assert same(wire.decode(sent["kwargs"]), as_sent(dict(case.kwargs))), (task.name, case.label)
            assert same(wire.decode(sent["expected"]), as_sent(expected)), (task.name, case.label)
            for (_, value), m in zip(task.known_wrong(case, expected), sent["mistakes"]):
                form, plain = known_wrong_data(value)  # a set of values travels as its plain parts
                assert m["set"] == form and same(wire.decode(m["value"]), as_sent(plain)), (task.name, m["name"])
    options = Options(cases={t.name: 3 for t in ex.tasks})
    for name, items in plan(ex, b"w" * 32, "student-1", options).items():
        for p in items:
            sent = json.loads(json.dumps(p.wire, allow_nan=False))
            assert same(wire.decode(sent["args"]), as_sent(list(p.case.args))), (name, p.case.label)
            assert same(wire.decode(sent["kwargs"]), as_sent(dict(p.case.kwargs))), (name, p.case.label)


# --- the harness and the checks cell run the wire module's own code ----------------------------

#: A tag that only a changed wire module knows, and a value only it encodes so.
EXTRA = '''

_TAGS["test-only"] = lambda reader, data, depth: ("decoded by the wire module", data["value"])
_encode_before = encode


def encode(value, limits=LIMITS):
    return {"_type": "test-only", "value": "sent"} if value == "marker" else _encode_before(value, limits)
'''


def test_the_code_sent_into_kernels_holds_the_wire_module_and_no_encoder_of_its_own():
    assert repr(wire.source()) in session.HARNESS
    for path in (Path(session.__file__).with_name("harness.py"), cells.EXERCISES_DIR / "public_checks.py"):
        text = path.read_text(encoding="utf-8")
        assert '"_type"' not in text and "'_type'" not in text and "sympify" not in text, path


def test_a_tag_known_only_to_the_wire_module_works_in_the_harness(monkeypatch):
    received = []

    def f(x):
        received.append(x)
        return "marker"

    case = [{"args": [{"_type": "test-only", "value": 7}], "kwargs": {}}]
    with pytest.raises(ValueError, match="unknown tag 'test-only'"):
        harness_calls(f, case)
    assert repr(wire.source()) in session.HARNESS
    monkeypatch.setattr(session, "HARNESS", session.HARNESS.replace(repr(wire.source()), repr(wire.source() + EXTRA)))
    sent = harness_calls(f, case)
    assert received == [("decoded by the wire module", 7)]
    assert sent[0]["value"] == {"_type": "test-only", "value": "sent"}


def test_a_tag_known_only_to_the_wire_module_works_in_the_public_checks(capsys):
    received = []

    def f(x):
        received.append(x)
        return 0.0

    check_with(checks_cell(), [{"_type": "test-only", "value": 7}], {}, f)
    assert "unknown tag 'test-only'" in capsys.readouterr().out and not received
    check_with(checks_cell(wire.source() + EXTRA), [{"_type": "test-only", "value": 7}], {}, f)
    assert received == [("decoded by the wire module", 7)], capsys.readouterr().out


# --- what the grader's decoder refuses, beyond ``test_judging`` ----------------------------------


@pytest.mark.parametrize("bad,plain", [
    ({"_type": "sympy", "tree": ["Symbol", "q1", {"__class__": True}]}, (True, False)),
    ({"_type": "sympy", "tree": ["Symbol", "q1", {"real": "yes"}]}, (True, False)),
    ({"_type": "sympy", "tree": ["Symbol", "q1", {}, {}]}, (True, False)),
    ({"_type": "sympy", "tree": ["Symbol", "q1", {"positive": True, "negative": True}]}, (False,)),
    ({"_type": "sympy", "tree": ["MutableDenseMatrix", 1, 1, ["Integer", "1"]]}, (True, False)),
    ({"_type": "dict", "items": [["a", 1]]}, (True, False)),
    ({"_type": "dict"}, (True, False)),
    ({"_type": None}, (True, False)),
])
def test_the_decoder_refuses_malformed_symbols_and_dicts(bad, plain):
    for p in plain:
        with pytest.raises(wire.DecodeError):
            wire.decode(bad, plain=p)


def test_a_costly_expression_inside_a_dict_is_not_cheap_to_judge():
    tower = {"_type": "sympy", "tree": ["Pow", ["Pow", ["Integer", "10"], ["Integer", "1000"]], ["Integer", "1000"]]}
    for hidden in ({"a": tower}, {"_type": "dict", "items": {"_type": "ndarray", "a": tower}},
                   {"_type": "tuple", "items": [{"b": tower}]}):
        assert not codec.cheap_to_judge(hidden), hidden
    assert codec.cheap_to_judge(encode({"a": sp.sin(q1) ** 2, "_type": np.eye(3)}))
