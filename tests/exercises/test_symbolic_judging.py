"""Judging SymPy answers (``sympy_equal``, ``zero_sets``) against what a student who knows the
repository tries: padding a wrong answer with huge terms that cancel, symbols the right answer
does not have, the test points of the fixed seed, answers that would take hours to expand, and
feedback of hidden cases that would give the expected value away.

Every attack here was seen working on an earlier ``checks.py``; the tests of right answers in
other forms guard against refusing what is right."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import sympy as sp

from exercises.checks import _points, compare, matches_mistake

q1, q2, q3 = Q = sp.symbols("q1 q2 q3", real=True)
p1, p2 = sp.symbols("q1 q2")  # what the grader decodes: the same names, no assumptions
K = sp.Integer(10) ** 15


def pad(z, k=K):
    """Zero, written so that it is as large as k."""
    return k * sp.sin(z) ** 2 + k * sp.cos(z) ** 2 - k


def planar_2r(l1=1, l2=sp.Rational(4, 5)):
    return sp.Matrix([[-l1 * sp.sin(q1) - l2 * sp.sin(q1 + q2), -l2 * sp.sin(q1 + q2)],
                      [l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2), l2 * sp.cos(q1 + q2)]])


# --- padding --------------------------------------------------------------------------------------


@pytest.mark.parametrize("z", [q1, q2])
def test_a_wrong_matrix_padded_with_huge_terms_that_cancel_is_still_wrong(z):
    J = planar_2r()
    wrong = J.T  # the known mistake, transposed
    padded = wrong + sp.ones(2, 2) * pad(z)
    ok, message = compare("sympy_equal", J, padded)
    assert not ok and "entries differ" in message


def test_a_wrong_expression_padded_with_huge_terms_that_cancel_is_still_wrong():
    det = sp.Rational(4, 5) * sp.sin(q2)
    for wrong in (sp.Rational(4, 5) * sp.cos(q2), det + sp.Rational(1, 1000), det * (1 + sp.Float(1e-7))):
        assert not compare("sympy_equal", det, wrong + pad(p1))[0]
        assert not compare("sympy_equal", det, sp.Matrix([[wrong + pad(p2, 10**12)]]))[0]


def test_padded_right_answers_are_still_right():
    J = planar_2r()
    assert compare("sympy_equal", J, J + sp.Matrix([[pad(q1), 0], [pad(q2), 0]]))[0]
    assert compare("sympy_equal", sp.sin(q2), sp.sin(q2) + pad(p1))[0]


def test_a_relative_difference_of_1e_7_in_a_large_entry_is_caught_even_padded():
    big = 10**6 * sp.exp(q1) * sp.cos(q2)  # up to about 2e7
    expected = sp.Matrix([[big, q1], [q2, 1]])
    off = sp.Matrix([[big * (1 + sp.Float(1e-7)), q1], [q2, 1]])
    assert not compare("sympy_equal", expected, off)[0]
    ok, message = compare("sympy_equal", expected, off + sp.Matrix([[pad(q1), 0], [0, 0]]))
    assert not ok and "1 of 4 entries differ" in message and "row 0, column 0" in message


def test_equal_forms_pass():
    J = planar_2r()
    forms = [
        J.applyfunc(lambda e: sp.expand(sp.expand_trig(e))),  # sin(q1 + q2) expanded
        J.applyfunc(sp.factor),
        J.subs({q1: p1, q2: p2}),  # plain symbols for real ones
        J.evalf(),  # floats for 4/5
    ]
    for form in forms:
        assert compare("sympy_equal", J, form) == (True, "ok"), form
    assert compare("sympy_equal", (q1 + q2) ** 3 * sp.sin(q1), sp.expand((p1 + p2) ** 3) * sp.sin(p1))[0]
    assert compare("sympy_equal", sp.sin(2 * q1), 2 * sp.sin(p1) * sp.cos(p1))[0]
    assert compare("sympy_equal", sp.cos(q1) ** 2, (1 + sp.cos(2 * p1)) / 2)[0]
    assert compare("sympy_equal", sp.Abs(q1), sp.sqrt(p1**2))[0]  # for real q1
    assert compare("sympy_equal", sp.sin(q2), sp.Matrix([[sp.sin(p2)]]))[0]  # a 1x1 Matrix for a scalar


def test_an_unsimplified_determinant_passes_though_it_holds_a_symbol_the_simplified_one_does_not():
    J = planar_2r()
    raw = J.det()  # sin(q1)cos(q1 + q2) terms: q1 only cancels through trigonometry
    assert q1 in raw.free_symbols
    simplified = sp.Rational(4, 5) * sp.sin(q2)
    for seed in range(5):
        assert compare("sympy_equal", simplified, raw, seed=seed) == (True, "ok")


# --- stray symbols ----------------------------------------------------------------------------


def test_an_answer_that_depends_on_a_symbol_the_right_one_does_not_is_refused_by_name():
    x = sp.Symbol("x")
    for reveal in (True, False):
        ok, message = compare("sympy_equal", sp.sin(q2), sp.sin(p2) + x, reveal=reveal)
        assert not ok and "depends on x" in message, message
        ok, message = compare("sympy_equal", planar_2r(), planar_2r().subs(q2, sp.Symbol("l2")), reveal=reveal)
        assert not ok and "depends on l2" in message, message
    # a symbol SymPy cancels on its own is no symbol at all
    assert compare("sympy_equal", sp.sin(q2), sp.sin(p2) + x - x)[0]


def test_zero_sets_refuse_a_symbol_that_is_not_a_joint():
    expected = _zero_case()
    ok, message = compare("zero_sets", expected, [sp.sin(p2) * sp.Symbol("t")])
    assert not ok and "found t" in message


# --- the seed -------------------------------------------------------------------------------


def test_the_test_points_come_from_the_seed():
    a, b = _points(["q1", "q2"], seed=0), _points(["q1", "q2"], seed=12345)
    assert a == _points(["q1", "q2"], seed=0) and a != b
    J = planar_2r()
    for seed in (0, 1, 12345, 2**62 - 1):
        assert compare("sympy_equal", J, J.applyfunc(lambda e: sp.expand(sp.expand_trig(e))), seed=seed)[0]
    # an answer wrong only in a tiny region around the first point of seed 0: found there, and
    # (being wrong elsewhere by less than 1e-40) not at the points of another seed
    c1, c2 = a[0]["q1"], a[0]["q2"]
    bump = sp.exp(-10**4 * ((p1 - c1) ** 2 + (p2 - c2) ** 2))
    right = sp.sin(q2) + sp.cos(q1)
    assert not compare("sympy_equal", right, sp.sin(p2) + sp.cos(p1) + bump, seed=0)[0]
    assert compare("sympy_equal", right, sp.sin(p2) + sp.cos(p1) + bump, seed=12345)[0]


def test_every_kind_and_matches_mistake_accept_seed_and_reveal():
    knobs = {"seed": 7, "reveal": False}
    assert compare("allclose", [1.0, 2.0], [1.0, 2.0], **knobs)[0]
    assert compare("allclose_up_to_sign", [0.6, 0.8], [-0.6, -0.8], **knobs)[0]
    assert compare("bool", True, True, **knobs)[0]
    assert compare("unit_left_null", {"J": [[1.0, 1.0], [0.0, 0.0]]}, [0.0, 1.0], **knobs)[0]
    assert compare("sympy_equal", sp.sin(q1), sp.sin(p1), **knobs)[0]
    assert compare("zero_sets", _zero_case(), [sp.sin(p2)], **knobs)[0]
    assert matches_mistake("allclose", [1.0], [2.0], [2.0], **knobs)
    assert matches_mistake("sympy_equal", sp.sin(q1), sp.cos(q1), sp.cos(p1), **knobs)
    assert matches_mistake("zero_sets", _zero_case(), [sp.cos(p2)], [sp.cos(p2)], **knobs)


# --- bounded work -----------------------------------------------------------------------------


def test_a_huge_power_is_refused_without_being_expanded():
    a = sp.symbols("a1:9")
    start = time.monotonic()
    for expected in (sp.Integer(0), a[0]):
        ok, message = compare("sympy_equal", expected, sp.Add(*a) ** 1000)
        assert not ok and "exponent 1000" in message
    ok, message = compare("zero_sets", _zero_case(), [sp.sin(p2) * (p1 + p2) ** 1000])
    assert not ok and "exponent 1000" in message
    # a power tower SymPy has already multiplied out is a number too large to evaluate as one
    ok, message = compare("sympy_equal", sp.sin(q1), (sp.Integer(10) ** 1000) ** 3 * p1)
    assert not ok and "too large" in message
    # within the caps, evaluation at points is cheap: no expansion of (a1 + ... + a8)**100
    assert not compare("sympy_equal", sp.Integer(0), sp.Add(*a) ** 100)[0]
    assert time.monotonic() - start < 10


def test_an_answer_too_large_to_check_is_refused():
    ok, message = compare("sympy_equal", q1, sp.Add(*sp.symbols("x0:6000")))
    assert not ok and "too large" in message


def test_what_cannot_be_evaluated_is_a_wrong_answer_with_a_reason():
    ok, message = compare("sympy_equal", sp.sin(q1), sp.Function("f")(p1))
    assert not ok and "cannot evaluate" in message
    assert not compare("sympy_equal", sp.exp(q1), sp.exp(sp.exp(sp.exp(sp.exp(p1)))))[0]  # past 1e308


# --- zero_sets ---------------------------------------------------------------------------------


def _zero_case(det=sp.Rational(12, 25) * sp.sin(q2), seed=3):
    """A planar 2R's singular set, sin(q2) = 0, sampled as the case generators do."""
    rng = np.random.default_rng(seed)
    singular = [[float(rng.uniform(-3, 3)), float(rng.choice([0.0, math.pi]))] for _ in range(4)]
    regular = [rng.uniform(-3, 3, 2).tolist() for _ in range(6)]
    return {"symbols": ["q1", "q2"], "det": det, "singular_points": singular, "regular_points": regular}


@pytest.mark.parametrize("extra", [
    sp.cos(p1) ** 2,  # touches zero without changing sign
    sp.Abs(sp.cos(p1)),
    sp.sqrt(sp.cos(p1)),  # zero at the edge of where it is real
    10**400 * sp.cos(p1),  # too large for doubles
    sp.cos(p1) + pad(p1) * sp.sin(p1),  # noise in doubles hides the sign change
], ids=["touching", "abs", "sqrt-edge", "huge-constant", "padded"])
def test_a_list_that_adds_a_set_that_is_not_singular_is_wrong(extra):
    ok, message = compare("zero_sets", _zero_case(), [sp.sin(p2), extra])
    assert not ok, message


def test_right_lists_pass_in_any_form():
    case = _zero_case()
    for right in ([sp.sin(p2)], [sp.sin(q2)], [2 * sp.sin(p2) ** 2], [sp.sin(p2) + pad(p1)],
                  [sp.sin(p1 + p2) * sp.cos(p1) - sp.cos(p1 + p2) * sp.sin(p1)], [sp.tan(p2)]):
        assert compare("zero_sets", case, right) == (True, "ok"), right
    assert not compare("zero_sets", case, [sp.cos(p2)])[0]
    assert not compare("zero_sets", case, [sp.cos(p2) + pad(p1)])[0]


# --- reveal=False ---------------------------------------------------------------------------


def _revealing(kind, expected, got, secret):
    ok, hidden = compare(kind, expected, got, reveal=False)
    _, shown = compare(kind, expected, got)
    assert not ok
    assert secret not in hidden, hidden
    return hidden, shown


def test_hidden_messages_never_show_the_expected_value():
    hidden, shown = _revealing("allclose", 0.123456, 0.5, "0.123456")
    assert "0.123456" in shown and "0.5" in hidden
    hidden, _ = _revealing("allclose", [[0.123456, 2.0], [3.0, 4.0]], [[1.0, 2.0], [3.0, 4.0]], "0.123456")
    assert "row 0, column 0: yours 1" in hidden
    _revealing("allclose", (np.array([0.123456, 1.0]), 2.0), (np.array([0.5, 1.0]), 2.0), "0.123456")
    _revealing("allclose", 0.123456, float("nan"), "0.123456")
    _revealing("allclose_up_to_sign", [0.123456, 0.99235], [1.0, 0.0], "0.123456")
    hidden, _ = _revealing("bool", True, False, "True")
    assert hidden == "your answer False is wrong for this case"
    _revealing("unit_left_null", {"J": [[0.123456, 1.0], [0.0, 0.0]]}, [1.0, 0.0], "0.123456")
    hidden, shown = _revealing("sympy_equal", sp.Matrix([[0.123456 * q1, q2]]), sp.Matrix([[p1 + 1, p2]]), "0.123456")
    assert "[0, 0]" in hidden and "0.123456" in shown
    # not even the student's own entry: it may hold the right one (theirs + 1)
    hidden, _ = _revealing("sympy_equal", sp.Matrix([[sp.sin(q1), q2]]), sp.Matrix([[sp.sin(p1) + 1, p2]]), "sin(q1)")
    hidden, _ = _revealing("sympy_equal", 0.123456 * sp.sin(q2), sp.sin(p2), "0.123456")
    case = _zero_case()
    case["singular_points"][0][0] = 0.123456
    hidden, shown = _revealing("zero_sets", case, [sp.cos(p2)], "0.123456")
    assert "misses a singular set" in hidden and "0.123456" in shown
    case["det"] = sp.Rational(12, 25) * sp.sin(q2) * 0.123456 / 0.12
    hidden, shown = _revealing("zero_sets", case, [sp.sin(p2), sp.cos(p1)], "det J =")
    assert "cos(q1) = 0" in hidden and "det J =" in shown
