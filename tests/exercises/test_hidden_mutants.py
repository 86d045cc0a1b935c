"""Plausible wrong answers that hidden grading must fail, for every student.

Each mutant below is written as a student would write it. For 20 students (seeds) its answers go
through the same JSON boundary as in grading (``call_in_process``, then the grader's decoder and
``judge``), and it must lose at least one hidden case of every student. The reference must pass
every one of those cases, and no bool answer may follow from a case's position in the list.
"""

from __future__ import annotations

import functools
import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from exercises.catalog import EXERCISES
from exercises.singularities import SINGULAR_VALUE_KINDS
from exercises.wire import encode
from grader.kernels.session import call_in_process
from grader.options import Options
from grader.judging.cases import PlannedCase
from grader.judging.verdicts import judge

SEEDS = range(20)
TASKS = {t.name: t for ex in EXERCISES.values() for t in ex.tasks}


@functools.lru_cache(maxsize=None)
def planned(task_name: str, seed: int) -> tuple[PlannedCase, ...]:
    """One student's hidden cases of ``task_name``, with their expected values and wire form."""
    task = TASKS[task_name]
    out = []
    for case in task.hidden(np.random.default_rng(seed), task.k):
        wire = {"args": encode(list(case.args)), "kwargs": encode(dict(case.kwargs))}
        out.append(PlannedCase(case, task.expected(case), [], wire))
    return tuple(out)


def verdicts(task_name: str, seed: int, func, *, until_wrong: bool = False) -> list:
    """How grading judges ``func`` on one student's hidden cases, through the kernel's harness.

    With ``until_wrong``, the cases go one at a time and stop at the first that is not passed."""
    items = planned(task_name, seed)
    options = Options()

    def call(wire):
        return call_in_process({task_name: func}, task_name, wire, max_value_bytes=options.max_value_bytes,
                               call_timeout=options.call_timeout)

    if until_wrong:
        out = []
        for p in items:
            (raw,) = call([p.wire])
            out.append(judge(TASKS[task_name], p, raw))
            if out[-1].status != "passed":
                break
        return out
    sent = call([p.wire for p in items])
    assert sorted(r["index"] for r in sent) == list(range(len(items)))
    return [judge(TASKS[task_name], items[r["index"]], r) for r in sent]


# --- the mutants -----------------------------------------------------------------------------

# 03 jacobian_by_differentiation


def jacobian_sorted_q(x, q):
    """Columns in the order of the sorted symbols, not in the order q was given."""
    return sp.Matrix(x).jacobian(sorted(q, key=lambda s: s.name))


def jacobian_free_symbols(x, q):
    """Differentiates by every symbol of x (link lengths too), sorted."""
    x = sp.Matrix(x)
    return x.jacobian(sorted(x.free_symbols, key=lambda s: s.name))


# 05 representation_singular


def _beta(x_r):
    return float(np.asarray(x_r, dtype=float).reshape(-1)[1])


def representation_loose_tol(kind, x_r):
    """Judged with 1e-3 instead of 1e-9."""
    if kind == "euler_zyz":
        return bool(abs(math.sin(_beta(x_r))) < 1e-3)
    if kind == "euler_zyx":
        return bool(abs(math.cos(_beta(x_r))) < 1e-3)
    return False


def representation_isclose(kind, x_r):
    """np.isclose(..., 0): an absolute tolerance of 1e-8, not 1e-9."""
    if kind == "euler_zyz":
        return bool(np.isclose(np.sin(_beta(x_r)), 0.0))
    if kind == "euler_zyx":
        return bool(np.isclose(np.cos(_beta(x_r)), 0.0))
    return False


def representation_quaternion_eta(kind, x_r):
    """Calls a quaternion singular where its scalar part is zero."""
    if kind == "euler_zyz":
        return bool(abs(math.sin(_beta(x_r))) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(math.cos(_beta(x_r))) < 1e-9)
    if kind == "quaternion":
        return bool(abs(float(np.asarray(x_r, dtype=float).reshape(-1)[0])) < 1e-9)
    return False


# 06 is_singular


def singular_by_matrix_rank(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.matrix_rank(J) < min(J.shape))


def singular_by_det_JJt(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    return bool(abs(np.linalg.det(J @ J.T)) < tol)


def singular_by_eig_JJt(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.eigvalsh(J @ J.T).min() < tol)


def singular_by_det_if_square(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    if J.shape[0] == J.shape[1]:
        return bool(abs(np.linalg.det(J)) < tol)
    return bool(np.linalg.svd(J, compute_uv=False)[-1] < tol)


def singular_tol_ignored(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.svd(J, compute_uv=False)[-1] < 1e-9)


def singular_by_condition_number(J, tol=1e-9):
    """A relative test (cond(J) beyond 1 / tol) where the contract says: smallest singular value < tol."""
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.cond(J) > 1 / tol)


def singular_relative_to_largest(J, tol=1e-9):
    s = np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)
    return bool(s[-1] < tol * s[0])


def representation_one_branch_only(kind, x_r):
    """Tests only beta = +pi/2 for ZYX and only beta = 0 for ZYZ: half the singular set."""
    beta = _beta(x_r)
    if kind == "euler_zyz":
        return bool(abs(beta) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(beta - math.pi / 2) < 1e-9)
    return False


# 06 singular_conditions


def _q_factors(J, q):
    det = sp.expand_trig(sp.Matrix(J).det())
    _, factors = sp.factor_list(det)
    return [f for f, _ in factors if f.free_symbols & set(q)]


def conditions_zero_det_empty(J, q):
    """Keeps the factors in q: for a determinant that is identically zero that leaves []."""
    return _q_factors(J, q)


def conditions_constant_det_everywhere(J, q):
    """No factor in q read as 'singular everywhere': [0] for a constant determinant too."""
    return _q_factors(J, q) or [sp.Integer(0)]


#: (task, mutant): each is a wrong answer that today's hidden cases gave full marks to.
MUTANTS = [
    ("jacobian_by_differentiation", jacobian_sorted_q),
    ("representation_singular", representation_loose_tol),
    ("representation_singular", representation_quaternion_eta),
    ("is_singular", singular_by_matrix_rank),
    ("is_singular", singular_by_det_JJt),
    ("is_singular", singular_by_eig_JJt),
    ("is_singular", singular_by_det_if_square),
    ("is_singular", singular_tol_ignored),
    ("singular_conditions", conditions_zero_det_empty),
    ("singular_conditions", conditions_constant_det_everywhere),
]
#: More wrong answers the new case kinds catch: np.isclose's 1e-8 passed for some students before,
#: differentiating by every free symbol was caught before too (now by the symbolic link lengths).
MORE_MUTANTS = [
    ("jacobian_by_differentiation", jacobian_free_symbols),
    ("representation_singular", representation_isclose),
    # a red team's: a relative criterion passed every student's cases (every J had its largest
    # singular value near 1), and one branch of the Euler singularities passed some students'
    ("is_singular", singular_by_condition_number),
    ("is_singular", singular_relative_to_largest),
    ("representation_singular", representation_one_branch_only),
]


@pytest.mark.parametrize("task_name,mutant", MUTANTS + MORE_MUTANTS,
                         ids=[f"{t}-{m.__name__}" for t, m in MUTANTS + MORE_MUTANTS])
def test_every_student_s_hidden_cases_fail_the_mutant(task_name, mutant):
    passed_all = [seed for seed in SEEDS
                  if all(v.status == "passed" for v in verdicts(task_name, seed, mutant, until_wrong=True))]
    assert not passed_all, f"{mutant.__name__} gets full marks on {task_name} for seeds {passed_all}"


GRADED = sorted({t for t, _ in MUTANTS} | {"manipulability", "lost_direction"})


@pytest.mark.parametrize("task_name", GRADED)
def test_the_reference_passes_every_hidden_case(task_name):
    task = TASKS[task_name]
    for seed in SEEDS:
        bad = [(planned(task_name, seed)[i].case.label, v.status, v.message[:200])
               for i, v in enumerate(verdicts(task_name, seed, task.reference)) if v.status != "passed"]
        assert not bad, (seed, bad[:3])


def _answer_kind(task_name: str, p: PlannedCase):
    """What a student could hope to guess from a case's position: the bool, zero or not, [0] or []."""
    if task_name in ("is_singular", "representation_singular"):
        return bool(p.expected)
    if task_name == "manipulability":
        return abs(float(p.expected)) < 1e-8
    if task_name == "singular_conditions":
        return next((t for t in p.case.tags if t in ("det-identically-zero", "det-constant")), "family")
    raise KeyError(task_name)


@pytest.mark.parametrize("task_name", ["is_singular", "representation_singular", "manipulability",
                                       "singular_conditions"])
def test_no_answer_kind_follows_from_the_case_index(task_name):
    by_seed = [[_answer_kind(task_name, p) for p in planned(task_name, seed)] for seed in SEEDS]
    kinds = {k for pattern in by_seed for k in pattern}
    assert len(kinds) >= 2
    for pattern in by_seed:  # every student gets every kind of answer
        assert set(pattern) == kinds, pattern
    assert len({tuple(p) for p in by_seed}) == len(by_seed), "two students share a pattern"
    for j in range(len(by_seed[0])):  # and no position holds the same kind for every student
        assert len({pattern[j] for pattern in by_seed}) > 1, f"case {j} is always {by_seed[0][j]!r}"


# --- the boundary cases are what they claim, by independent means ----------------------------


def test_is_singular_cases_sit_on_the_intended_side_of_tol():
    kinds = set()
    for seed in SEEDS:
        for p in planned("is_singular", seed):
            case = p.case
            J = np.asarray(case.args[0], dtype=float)
            tol = case.kwargs.get("tol", case.args[1] if len(case.args) > 1 else 1e-9)
            sigma_min = np.linalg.svd(J, compute_uv=False)[-1]
            intended = "singular" in case.tags
            assert "regular" in case.tags or intended
            assert p.expected is intended, (case.label, sigma_min, tol)
            kinds.add((intended, next(t for t in case.tags if t.startswith("kind="))))
            if "near-tol" in case.tags:  # well clear of tol on its side: 1.5x at least
                assert (sigma_min < tol / 1.5) if intended else (sigma_min > 1.5 * tol), (case.label, sigma_min, tol)
            if "small-det" in case.tags:
                assert J.shape[0] == J.shape[1] and abs(np.linalg.det(J)) < tol / 5 and sigma_min > 5 * tol
            if "large-det" in case.tags:
                assert J.shape[0] == J.shape[1] and abs(np.linalg.det(J)) > 5 * tol and sigma_min < tol / 1.5
            if "kind=spread-small" in case.tags:  # singular, though cond(J) is modest
                assert sigma_min < tol / 1.5 and np.linalg.cond(J) < 1 / tol
            if "kind=spread-large" in case.tags:  # regular, though cond(J) is beyond 1 / tol
                assert sigma_min > 1e3 * tol and np.linalg.cond(J) > 1 / tol
            if "kind=tiny" in case.tags:  # singular, and det(J J^T) in doubles is its true value, not rounding
                rows = mpmath.matrix(J.tolist())
                true = mpmath.det(rows * rows.T)
                assert sigma_min < tol / 1.5 and true > 0
                assert abs(np.linalg.det(J @ J.T) - true) < 1e-6 * true, (case.label, true)
    task = TASKS["is_singular"]
    each = task.k // 2  # as many singular cases as regular ones: each gets the first kinds of its list
    assert kinds == {(answer, f"kind={kind}") for answer, listed in SINGULAR_VALUE_KINDS.items()
                     for kind in listed[:each]}, kinds


def test_representation_cases_sit_on_the_intended_side_of_1e_9():
    for seed in SEEDS:
        for p in planned("representation_singular", seed):
            kind, x = p.case.args
            x = np.asarray(x, dtype=float).reshape(-1)
            intended = "singular" in p.case.tags
            assert p.expected is intended, p.case.label
            if kind in ("euler_zyz", "euler_zyx"):
                off = abs(math.sin(x[1])) if kind == "euler_zyz" else abs(math.cos(x[1]))
                assert (off < 1e-9 / 1.5) if intended else (off > 3e-9), (p.case.label, off)
            else:
                assert not intended
                if kind == "quaternion":
                    assert abs(np.linalg.norm(x) - 1) < 1e-12


def test_singular_conditions_edge_cases_have_the_determinant_they_claim():
    rng = np.random.default_rng(0)
    for seed in SEEDS:
        seen = set()
        for p in planned("singular_conditions", seed):
            J, q = p.case.args
            edge = {"det-identically-zero", "det-constant"} & set(p.case.tags)
            if not edge:
                continue
            seen |= edge
            assert p.case.extra["regular_points" if "det-constant" in edge else "singular_points"]
            f = sp.lambdify(q, sp.Matrix(J), "numpy")
            dets = [np.linalg.det(np.asarray(f(*rng.uniform(-math.pi, math.pi, len(q))), dtype=float))
                    for _ in range(20)]
            if "det-identically-zero" in p.case.tags:
                assert np.allclose(dets, 0.0, atol=1e-12), (p.case.label, dets[:3])
            else:
                assert np.allclose(dets, dets[0], atol=1e-12) and abs(dets[0]) > 1e-3, (p.case.label, dets[:3])
        assert seen == {"det-identically-zero", "det-constant"}, seed


@pytest.mark.parametrize("task_name", GRADED + ["jacobian_determinant"])
def test_the_same_seed_draws_the_same_cases(task_name):
    task = TASKS[task_name]
    a, b = (task.hidden(np.random.default_rng(11), task.k) for _ in range(2))
    assert [encode([c.args, dict(c.kwargs)]) for c in a] == [encode([c.args, dict(c.kwargs)]) for c in b]
    assert [c.label for c in a] == [c.label for c in b]
