"""Known-wrong values that are sets: matched by what no machine changes, whichever BLAS computed them.

A null space's vector is matched by its subspace (any basis, either sign), a number that rounding
decides by the interval rounding allows, a test that rounding decides by both its outcomes. Each
mistake declared with its literal code (``Mistake.written``) holds what that code returns here
and in a Python that runs other OpenBLAS kernels.
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from exercises import wire
from exercises.catalog import EXERCISES
from exercises.checks import (AnyOf, NumbersBetween, UnitVectors, allclose_up_to_sign, compare, is_value_set,
                              known_wrong_data, known_wrong_value, matches_mistake, may_also_be_right,
                              mistake_can_fail)
from exercises.singularities import smallest_right_singular_vectors
from exercises.spec import Case, Exercise
from grader.judging.cases import plan
from grader.layout import ROOT
from grader.options import Options
from openblas import other_coretype

#: The mistakes whose value the machine picks, each with its literal code (``written``):
#: ``(exercise, task, mistake)`` names.
WRITTEN = [(ex.name, t.name, m.name) for ex in EXERCISES.values() for t in ex.tasks for m in t.mistakes
           if m.written is not None]


def _orthogonal(rng, n):
    return np.linalg.qr(rng.normal(size=(n, n)))[0]


def _wide_singular(rng, m, n):
    """An ``(m, n)`` J of rank ``m - 1``: its null space has ``n - m + 1`` dimensions."""
    s = np.concatenate([rng.uniform(0.5, 2.0, size=m - 1), [0.0]])
    return (_orthogonal(rng, m) * s) @ _orthogonal(rng, n)[:, :m].T


def _unit(v):
    return np.asarray(v, dtype=float) / np.linalg.norm(v)


# --- a subspace's unit vectors -----------------------------------------------------------------


def test_every_orthonormal_basis_of_a_null_space_gives_one_set_that_holds_each_vector_of_either_sign():
    rng = np.random.default_rng(1)
    J = _wide_singular(rng, 3, 6)
    B = smallest_right_singular_vectors(J)
    assert B.shape == (6, 4) and np.allclose(J @ B, 0.0, atol=1e-12)
    other = B @ _orthogonal(rng, 4)  # another basis of the same space, as another LAPACK may return
    one, two = UnitVectors.spanned_by(B), UnitVectors.spanned_by(other)
    assert np.allclose(one.projector, two.projector, atol=1e-12)
    expected = None  # whether a vector is in the set does not depend on the case's right answer
    for v in [*other.T, *(-other.T), _unit(other @ rng.normal(size=4))]:
        assert one.holds("unit_left_null", expected, v) and matches_mistake("unit_left_null", expected, one, v)


def test_a_vector_off_the_subspace_or_not_of_unit_length_is_not_in_it():
    rng = np.random.default_rng(2)
    J = _wide_singular(rng, 3, 5)
    B = smallest_right_singular_vectors(J)
    inside = _unit(B @ rng.normal(size=B.shape[1]))
    off = _unit(rng.normal(size=5) - B @ (B.T @ rng.normal(size=5)))  # orthogonal to the subspace
    space = UnitVectors.spanned_by(B)
    expected = None
    assert space.holds("unit_left_null", expected, inside)
    for v in (_unit(inside + 1e-3 * off), off, 2 * inside, inside[:4], [np.nan] * 5, "not a vector"):
        assert not matches_mistake("unit_left_null", expected, space, v), v


def test_the_right_singular_vector_is_matched_whichever_null_vector_the_svd_returns():
    """Another machine's ``Vt[-1]`` of a wide singular J is another vector of its null space: here,
    the SVD of ``J Q`` mapped back by an orthogonal ``Q``. Equality would tell the two apart."""
    task, mistake = _mistake("06_singularities", "lost_direction", "right singular vector")
    rng = np.random.default_rng(3)
    J = _wide_singular(rng, 4, 6)
    Q = _orthogonal(rng, 6)
    here, there = mistake.answer(J), Q @ mistake.answer(J @ Q)
    assert np.allclose(J @ there, 0.0, atol=1e-12) and not allclose_up_to_sign(here, there)[0]
    expected = task.expected(Case("a wide singular J", (J,)))
    value = mistake.wrong(J)
    assert matches_mistake(task.compare, expected, value, here) and matches_mistake(task.compare, expected, value,
                                                                                    there)
    assert not matches_mistake(task.compare, expected, value, task.reference(J))  # the lost direction is not


def test_a_subspace_is_right_wrong_or_both_exactly_where_its_vectors_are():
    """``J`` (3 x 1) loses the x-y plane: a subspace inside it is all right, one across it both,
    the z axis all wrong; checked against ``compare`` on vectors of each."""
    expected = {"J": [[0.0], [0.0], [1.0]]}
    x, y, z = np.eye(3)
    spaces = {"inside": (UnitVectors.spanned_by(np.c_[x, y]), [x, y, _unit(x - y)]),
              "across": (UnitVectors.spanned_by(np.c_[x, z]), [x, z, _unit(x + z)]),
              "outside": (UnitVectors.spanned_by(z), [z, -z])}
    for name, (space, members) in spaces.items():
        passes = [compare("unit_left_null", expected, v)[0] for v in members]
        assert all(space.holds("unit_left_null", expected, v) for v in members)
        assert space.can_pass("unit_left_null", expected) == any(passes), name
        assert space.can_fail("unit_left_null", expected) == (not all(passes)), name
        assert mistake_can_fail("unit_left_null", expected, space) == (not all(passes)), name
        assert may_also_be_right("unit_left_null", expected, space) == any(passes), name
    assert not UnitVectors.spanned_by([1.0, 0.0]).can_pass("unit_left_null", expected)  # vectors of another length


# --- numbers and outcomes that rounding decides -------------------------------------------------


def test_numbers_between_hold_the_interval_and_nan_only_where_allowed():
    noise, plain = NumbersBetween(0.0, 2e-7, nan=True), NumbersBetween(0.0, 2e-7)
    for g, held in ((np.nan, True), (0.0, True), (1e-7, True), (2e-7, True), (3e-7, False), (-1e-6, False)):
        assert noise.holds("allclose", 0.0, g) is held, g
    assert not plain.holds("allclose", 0.0, np.nan) and plain.holds("allclose", 0.0, np.array([[1e-7]]))
    assert not noise.holds("allclose", 0.0, [0.0, 0.0]) and not noise.holds("allclose", 0.0, True)


@pytest.mark.parametrize("low,high,nan,expected", [(0.0, 2e-7, True, 0.0), (0.5, 0.5, False, 0.5),
                                                   (1e-3, 2e-3, False, 0.0), (0.4, 0.6, False, 0.5)])
def test_numbers_between_are_right_or_wrong_as_their_members_are(low, high, nan, expected):
    values = NumbersBetween(low, high, nan=nan)
    members = [*np.linspace(low, high, 101), *([np.nan] if nan else [])]
    passes = [compare("allclose", expected, g)[0] for g in members]
    assert values.can_pass("allclose", expected) == any(passes)
    assert values.can_fail("allclose", expected) == (not all(passes))


def test_any_of_holds_each_outcome_and_is_right_or_wrong_as_they_are():
    either = AnyOf((True, False))
    assert either.holds("bool", True, True) and either.holds("bool", True, False)
    assert not either.holds("bool", True, "True")
    assert may_also_be_right("bool", False, either) and mistake_can_fail("bool", False, either)
    assert not mistake_can_fail("bool", True, AnyOf((True,)))


def test_a_set_travels_through_the_wire_and_json_as_its_plain_parts_and_comes_back_the_same():
    rng = np.random.default_rng(4)
    B = smallest_right_singular_vectors(_wide_singular(rng, 3, 5))
    for value in (UnitVectors.spanned_by(B), NumbersBetween(0.0, 1e-7, nan=True), AnyOf((True, False)), 0.25):
        form, plain = known_wrong_data(value)
        sent = json.loads(json.dumps({"set": form, "value": wire.encode(plain)}, allow_nan=False))
        back = known_wrong_value(sent["set"], wire.decode(sent["value"]))
        assert type(back) is type(value) and known_wrong_data(back)[0] == form
        if is_value_set(value):
            assert all(np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), atol=1e-15)
                       for a, b in zip(back.plain(), value.plain()))
    with pytest.raises(ValueError, match="unknown kind"):
        known_wrong_value("a basis", (B,))


# --- the notebook's mistakes, here and with other BLAS kernels ----------------------------------


def test_the_notebook_06_mistakes_the_machine_decides_are_declared_with_their_literal_code():
    assert {(t, m) for _, t, m in WRITTEN} >= {("lost_direction", "right singular vector"),
                                              ("manipulability", "literal square root of det(J J^T)"),
                                              ("is_singular", "singular only when exactly singular")}


@functools.lru_cache(maxsize=None)
def planned(exercise_name: str, task_name: str, student: str = "student-1"):
    ex = EXERCISES[exercise_name]
    return plan(Exercise(ex.name, ex.title, (ex.task(task_name),)), b"b" * 32, student, Options())[task_name]


def _mistake(exercise_name, task_name, mistake_name):
    task = EXERCISES[exercise_name].task(task_name)
    return task, next(m for m in task.mistakes if m.name == mistake_name)


@pytest.mark.parametrize("written", WRITTEN, ids=[f"{t}-{m}" for _, t, m in WRITTEN])
def test_each_set_holds_what_its_literal_code_returns_here(written):
    task, mistake = _mistake(*written)
    cases = [(task.expected(c), c) for c in task.public()] + [(p.expected, p.case) for p in planned(*written[:2])]
    for expected, case in cases:
        value = mistake.wrong(*case.args, **dict(case.kwargs))  # one value where rounding cannot change it
        got = mistake.written(*case.args, **dict(case.kwargs))
        assert matches_mistake(task.compare, expected, value, got, **task.compare_options), (case.label, got)


#: Runs in another Python: the right answer and the literal code of the mistake on the cases read
#: from stdin, each as the wire carries it.
_LITERALLY = """
import json, sys
from exercises import wire
from exercises.catalog import EXERCISES
out = []
for exercise_name, task_name, mistake_name, cases in json.load(sys.stdin):
    task = EXERCISES[exercise_name].task(task_name)
    mistake = next(m for m in task.mistakes if m.name == mistake_name)
    calls = [(wire.decode(c["args"]), wire.decode(c["kwargs"])) for c in cases]
    out.append([[wire.encode(f(*args, **kwargs)) for f in (task.reference, mistake.written)] for args, kwargs in calls])
print(json.dumps(out))
"""


def test_what_the_literal_code_returns_under_other_blas_kernels_is_in_each_set():
    """A Python running another ``OPENBLAS_CORETYPE`` than this one (a student's kernel on
    another machine, or this one's by default) returns other null vectors and other roundings:
    its right answers pass as judged here, and each value of the mistake is in the set worked out
    here, so each names the mistake."""
    coretype = other_coretype()
    if coretype is None:
        pytest.skip("this machine's OpenBLAS runs one kind of kernels only")
    asked = [[*w, [p.wire for p in planned(*w[:2])]] for w in WRITTEN]
    done = subprocess.run([sys.executable, "-c", _LITERALLY], input=json.dumps(asked), capture_output=True, text=True,
                          cwd=ROOT, env={**os.environ, "OPENBLAS_CORETYPE": coretype}, timeout=120, check=True)
    differ = {}
    for written, theirs in zip(WRITTEN, json.loads(done.stdout)):
        task, mistake = _mistake(*written)
        differ[written[1]] = 0
        for p, (right, sent) in zip(planned(*written[:2]), theirs):
            assert compare(task.compare, p.expected, wire.decode(right), **task.compare_options)[0], p.case.label
            got, mine = wire.decode(sent), mistake.written(*p.case.args, **dict(p.case.kwargs))
            value = next((v for n, _, v in p.mistakes if n == mistake.name), None)
            if value is None:  # right on this case: then what they return is right too
                assert compare(task.compare, p.expected, got, **task.compare_options)[0], (p.case.label, got)
                continue
            assert matches_mistake(task.compare, p.expected, value, got, **task.compare_options), (p.case.label, got)
            differ[written[1]] += not matches_mistake(task.compare, p.expected, mine, got, **task.compare_options)
    # the other kernels did change some values (which ones is the machine's: a null vector almost
    # always, a rounding of det(J J^T) only on some pairs of core types): matched by equality, those
    # would not name their mistake
    assert sum(differ.values()) > 0, differ
