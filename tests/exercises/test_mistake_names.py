"""Mistake names are right or absent: a bank of classic mistakes, each with the name it must get.

Every answer below is written as a student would write it. It goes through hidden grading
in-process (the kernel's harness, the JSON boundary, ``judge`` and the task-level ``name_task``)
for a few students, and through the public check as it runs in a notebook. In hidden grading it
must get exactly the name it is listed with (``None``: no name at all); in the public check, that
name or none (a few public cases may not tell it). Over the bank, at least 70 % of the caught
mistakes that have a name must be named, and none misnamed.
"""

from __future__ import annotations

import functools
import json
import math
import types

import numpy as np
import pytest
import sympy as sp

import reference as ref
from exercises import wire
from exercises.catalog import EXERCISES
from exercises.spec import Exercise
from grader.course import cells
from grader.kernels.session import call_in_process
from grader.options import Options
from grader.judging.cases import plan
from grader.judging.verdicts import judge, name_task
from grader.results import SubmissionResult

SEEDS = ("student-1", "student-2", "student-3")
TASKS = {t.name: (ex, t) for ex in EXERCISES.values() for t in ex.tasks}
FEWER = {"jacobian_by_differentiation": 6, "jacobian_determinant": 6, "singular_conditions": 9}


@functools.lru_cache(maxsize=None)
def planned(task_name: str, student: str):
    """One student's hidden cases of one task, planned as grading plans them."""
    ex, task = TASKS[task_name]
    alone = Exercise(ex.name, ex.title, (task,))
    return plan(alone, b"k" * 32, student, Options(cases=FEWER))[task_name]


def hidden_results(task_name: str, student: str, func, call_timeout: float = Options().call_timeout):
    """The task's case results for ``func``, named as the feedback names them (a call that takes
    longer than ``call_timeout`` is a timeout, as in grading)."""
    _, task = TASKS[task_name]
    items = planned(task_name, student)
    sent = call_in_process({task_name: func}, task_name, [p.wire for p in items],
                           max_value_bytes=Options().max_value_bytes, call_timeout=call_timeout)
    return name_task(task, items, [judge(task, items[r["index"]], r) for r in sent])


def hidden_name(task_name: str, student: str, func):
    """``(caught, name)``: whether a case failed, and the name the failing cases got."""
    results = hidden_results(task_name, student, func)
    bad = [r for r in results if r.status != "passed"]
    names = {r.mistake for r in bad}
    assert len(names) <= 1, names  # one name for the task, on every failing case
    return bool(bad), (names.pop() if names else None)


@functools.lru_cache(maxsize=None)
def public_module(exercise_name: str):
    """The checks cell of a notebook, as its kernel defines it."""
    source = cells.public_checks_source()  # as the checks cell builds it
    module = types.ModuleType("jacobian_public_checks")
    module._wire = wire  # as the checks cell puts it there
    exec(compile(source, "jacobian_public_checks", "exec"), module.__dict__)  # noqa: S102 - our own source
    module._PUBLIC = json.loads(json.dumps(cells.public_data(EXERCISES[exercise_name]), allow_nan=False))
    return module


def public_name(task_name: str, func):
    """``(caught, name, report)`` of the public check. A plain name ("always False") that is true
    of the public answers is returned as ``None``: a few public cases may not tell it from the
    known mistake, and it says nothing untrue."""
    ex, _ = TASKS[task_name]
    module = public_module(ex.name)
    spec = module._PUBLIC[task_name]
    runs, stop = module._run_all(task_name, func, spec)
    report = module._report(task_name, func)
    if stop:
        return True, None, report
    caught = any(r["status"] != "passed" for r in runs)
    named, _, _ = module._named(spec, func, runs)
    if named and named[0] in module.PLAIN:
        value = named[0] == "always True"
        assert all(r["got"] is value or r["got"] == value for r in runs), (named, report)
        return caught, None, report
    return caught, (" / ".join(named) if named else None), report


# --- the bank --------------------------------------------------------------------------------


def _a(x):
    return np.asarray(x, dtype=float)


def skew_transposed(w):
    w1, w2, w3 = w
    return np.array([[0.0, w3, -w2], [-w3, 0.0, w1], [w2, -w1, 0.0]])


def skew_negated(w):
    return -ref.skew(w)


def skew_noisy(w):
    return ref.skew(w) + 1e-3 * np.arange(9.0).reshape(3, 3)


def skew_transposed_sometimes(w):
    return ref.skew(w).T if _a(w)[0] > 0 else ref.skew(w)


def unskew_upper(S):
    S = _a(S)
    return np.array([S[1, 2], S[2, 0], S[0, 1]])


def unskew_reversed(S):
    return ref.unskew(S)[::-1]


def unskew_one_sign(S):
    S = _a(S)
    return np.array([S[2, 1], S[2, 0], S[1, 0]])


def velocity_rel_subtracted(v_a, omega, p, v_rel=None):
    rel = np.zeros(3) if v_rel is None else _a(v_rel)
    return _a(v_a) - rel + np.cross(_a(omega), _a(p))


def velocity_in_base_transposed(R_ba, v_a, omega, p_a, v_rel_a=None):
    return ref.point_velocity_in_base(_a(R_ba).T, v_a, omega, p_a, v_rel_a)


def velocity_in_base_omega_rotated(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = _a(R_ba)
    rel = np.zeros(3) if v_rel_a is None else R @ _a(v_rel_a)
    return _a(v_a) + rel + np.cross(R @ _a(omega), R @ _a(p_a))


def propagate_swapped(dh, joint_types, q, qd):
    omega, v = ref.propagate_velocities(dh, joint_types, q, qd)
    return v, omega


def propagate_no_lever(dh, joint_types, q, qd):
    """Forgets omega x p in the linear velocity."""
    from reference.robot import link_transform

    dh = _a(dh).reshape(-1, 4)
    omega, v = np.zeros((len(q), 3)), np.zeros((len(q), 3))
    w_i, v_i, z = np.zeros(3), np.zeros(3), np.array([0.0, 0.0, 1.0])
    for i, (kind, (alpha, a, d, theta)) in enumerate(zip(joint_types, dh)):
        theta, d = (theta + q[i], d) if kind == "R" else (theta, d + q[i])
        R = link_transform(alpha, a, d, theta)[:3, :3].T
        w_i, v_i = R @ w_i + (qd[i] * z if kind == "R" else 0), R @ v_i + (qd[i] * z if kind == "P" else 0)
        omega[i], v[i] = w_i, v_i
    return omega, v


def tip_only_v_rotated(dh, joint_types, q, qd):
    omega, v = ref.propagate_velocities(dh, joint_types, q, qd)
    R = ref.fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.concatenate([R @ v[-1], omega[-1]])


def tip_in_frame_n(dh, joint_types, q, qd):
    omega, v = ref.propagate_velocities(dh, joint_types, q, qd)
    return np.concatenate([v[-1], omega[-1]])


def differentiation_transposed(x, q):
    return sp.Matrix(x).jacobian(list(q)).T


def differentiation_negated(x, q):
    return -sp.Matrix(x).jacobian(list(q))


def p_in_transposed(dh, joint_types, q):
    return ref.p_in_vectors(dh, joint_types, q).T


def jacobian_deg2rad(dh, joint_types, q):
    return ref.basic_jacobian(dh, joint_types, np.deg2rad(_a(q)))


def jacobian_transposed(dh, joint_types, q):
    return ref.basic_jacobian(dh, joint_types, q).T


def jacobian_omega_first(dh, joint_types, q):
    J = ref.basic_jacobian(dh, joint_types, q)
    return np.vstack([J[3:], J[:3]])


def jacobian_prismatic_as_angular(dh, joint_types, q):
    """A prismatic column as [0; z], as if it turned."""
    J = ref.basic_jacobian(dh, joint_types, q)
    for i, t in enumerate(joint_types):
        if t == "P":
            J[3:, i], J[:3, i] = J[:3, i].copy(), 0.0
    return J


def frame_only_angular_rotated(J_b, R_ab):
    J, R = _a(J_b).reshape(6, -1), _a(R_ab)
    return np.vstack([J[:3], R @ J[3:]])


def frame_unchanged(J_b, R_ab):
    return _a(J_b).reshape(6, -1)


def skew_frame_S_transposed(R_ab, S_b):
    return ref.skew_in_frame(R_ab, _a(S_b).T)


def skew_frame_one_sided(R_ab, S_b):
    return _a(R_ab) @ _a(S_b)


def ee_halves_swapped(J_n, p_ne):
    J = ref.end_effector_jacobian(J_n, p_ne)
    return np.vstack([J[3:], J[:3]])


def ee_unchanged(J_n, p_ne):
    return _a(J_n).reshape(6, -1)


def tool_omega_first(dh, jt, q, p):
    J = ref.tool_jacobian(dh, jt, q, p)
    return np.vstack([J[3:], J[:3]])


def tool_negated(dh, jt, q, p):
    return -ref.tool_jacobian(dh, jt, q, p)


def E_p_transposed(kind, x_p):
    return ref.E_position(kind, x_p).T


def E_r_negated(kind, x_r):
    return -ref.E_rotation(kind, x_r)


def analytic_without_E_r(J0, E_p, E_r):
    J = _a(J0).reshape(6, -1)
    return np.vstack([_a(E_p) @ J[:3], J[3:]])


def singular_beta_direct(kind, x_r):
    x = _a(x_r).reshape(-1)
    return bool(kind in ("euler_zyz", "euler_zyx") and abs(x[1]) < 1e-9)


def singular_never(kind, x_r):
    return False


def determinant_negated(J):
    return -sp.Matrix(J).det()


def conditions_last_joint(J, q):
    """Guesses that J is singular where the last joint's sine is zero, for every robot."""
    return [sp.sin(q[-1])]


def is_singular_sigma_max(J, tol=1e-9):
    return bool(np.linalg.svd(_a(J), compute_uv=False).max() < tol)


def is_singular_default_tol(J, tol=1e-9):
    return bool(np.linalg.svd(_a(J), compute_uv=False).min() < 1e-9)


def is_singular_rank_default(J, tol=1e-9):
    """An exact test, with no determinant: NumPy's default rank tolerance is at the level of rounding."""
    J = _a(J)
    return bool(np.linalg.matrix_rank(J) < min(J.shape))


def is_singular_det_exactly(J, tol=1e-9):
    """The notebook's "mistake the checks are built to catch": it also raises on a wide J."""
    return bool(np.linalg.det(_a(J)) == 0)


def differentiation_rounded(*args):
    """The right Jacobian with its numbers rounded to 8 significant digits."""
    return sp.N(ref.jacobian_by_differentiation(*args), 8)


def lost_row_of_U(J):
    U, _, _ = np.linalg.svd(_a(J))
    return U[-1]


def lost_first_column(J):
    U, _, _ = np.linalg.svd(_a(J))
    return U[:, 0]


def manipulability_doubled(J):
    return 2 * ref.manipulability(J)


def manipulability_det(J):
    J = _a(J)
    return float(np.prod(np.linalg.svd(J, compute_uv=False) ** 2))


def manipulability_degrees(J):
    return math.degrees(ref.manipulability(J))


#: (task, answer, the name it must get in hidden grading; None: no name)
BANK = [
    ("skew", skew_transposed, "skew transposed"),
    ("skew", skew_negated, "skew transposed"),
    ("skew", skew_noisy, None),
    ("skew", skew_transposed_sometimes, None),
    ("unskew", unskew_upper, "sign of w flipped"),
    ("unskew", unskew_reversed, "entries reversed"),
    ("unskew", unskew_one_sign, None),
    ("point_velocity", velocity_rel_subtracted, None),
    ("point_velocity_in_base", velocity_in_base_transposed, "R for R^T"),
    ("point_velocity_in_base", velocity_in_base_omega_rotated, None),
    ("propagate_velocities", propagate_swapped, "results swapped"),
    ("propagate_velocities", propagate_no_lever, "second result wrong"),
    ("tip_twist", tip_only_v_rotated, "angular part wrong"),
    ("tip_twist", tip_in_frame_n, "twist left in frame n"),
    ("jacobian_by_differentiation", differentiation_transposed, "transposed"),
    ("jacobian_by_differentiation", differentiation_negated, "negated"),
    ("jacobian_by_differentiation", differentiation_rounded, "rounded numbers"),
    ("p_in_vectors", p_in_transposed, "transposed"),
    ("basic_jacobian", jacobian_deg2rad, "q converted to radians"),
    ("basic_jacobian", jacobian_transposed, "transposed"),
    ("basic_jacobian", jacobian_omega_first, "[w; v] order"),
    ("basic_jacobian", jacobian_prismatic_as_angular, "prismatic joints' columns wrong"),
    ("change_jacobian_frame", frame_only_angular_rotated, "linear part wrong"),
    ("change_jacobian_frame", frame_unchanged, "rotated by R_ab^T"),
    ("skew_in_frame", skew_frame_S_transposed, "skew transposed"),
    ("skew_in_frame", skew_frame_one_sided, None),
    ("end_effector_jacobian", ee_halves_swapped, "halves swapped"),
    ("end_effector_jacobian", ee_unchanged, "linear part wrong"),
    ("tool_jacobian", tool_omega_first, "[w; v] order"),
    ("tool_jacobian", tool_negated, "negated"),
    ("E_position", E_p_transposed, "transposed"),
    ("E_rotation", E_r_negated, "negated"),
    ("analytic_jacobian", analytic_without_E_r, None),
    ("representation_singular", singular_beta_direct, None),
    ("representation_singular", singular_never, "always False"),
    ("jacobian_determinant", determinant_negated, "negated"),
    ("singular_conditions", conditions_last_joint, None),
    ("is_singular", is_singular_sigma_max, "always False"),
    ("is_singular", is_singular_default_tol, None),
    ("is_singular", is_singular_rank_default, "singular only when exactly singular"),
    ("lost_direction", lost_first_column, "the largest singular value's direction"),
    ("manipulability", manipulability_doubled, "scaled by 2"),
    ("manipulability", manipulability_det, "squared"),
    ("manipulability", manipulability_degrees, "scaled by 57.2958"),
]

#: The declared mistakes of every task, each its own entry of the bank.
DECLARED = [(t.name, m.answer, m.name) for ex in EXERCISES.values() for t in ex.tasks for m in t.mistakes]


def _id(entry):
    return f"{entry[0]}-{getattr(entry[1], '__name__', 'mistake')}-{entry[2]}"


@pytest.mark.parametrize("entry", BANK + DECLARED, ids=[_id(e) for e in BANK + DECLARED])
def test_each_answer_gets_its_name_or_none_in_hidden_grading(entry):
    task_name, func, want = entry
    caught_by = 0
    for student in SEEDS:
        caught, name = hidden_name(task_name, student, func)
        caught_by += caught
        if caught:
            assert name == want, (student, name, want)
    assert caught_by, f"{task_name}: no student's cases catch this answer"


@pytest.mark.parametrize("entry", BANK + DECLARED, ids=[_id(e) for e in BANK + DECLARED])
def test_the_public_check_gives_the_same_name_or_none(entry):
    task_name, func, want = entry
    caught, name, report = public_name(task_name, func)
    assert report.startswith("✗" if caught else "✓"), report
    assert name in (want, None), (name, want, report)
    if name is not None:
        first = report.splitlines()[-1]
        assert ("known mistake, " + want) in first or "What it looks like:" in first, report


def test_at_least_70_percent_of_the_caught_mistakes_are_named_and_none_misnamed():
    """The measured figures, printed: of the caught answers of the bank and the declared mistakes
    (per student in hidden grading), how many are named, also counting those listed without a
    name; and how many got a wrong name."""
    counts = {"hidden": [0, 0, 0, 0], "public": [0, 0, 0, 0]}  # caught, caught with a name listed, named, misnamed
    for task_name, func, want in BANK + DECLARED:
        for student in SEEDS:
            caught, name = hidden_name(task_name, student, func)
            _count(counts["hidden"], caught, name, want)
        caught, name, _ = public_name(task_name, func)
        _count(counts["public"], caught, name, want)
    for where, (caught, nameable, named, misnamed) in counts.items():
        print(f"{where}: {named} of {caught} caught answers named ({100 * named / caught:.0f} %); {named} of the "
              f"{nameable} with a name listed ({100 * named / nameable:.0f} %); {misnamed} misnamed")
    for caught, nameable, named, misnamed in counts.values():
        assert misnamed == 0
        assert named >= 0.7 * caught
        assert named >= 0.7 * nameable


def _count(counts, caught, name, want):
    if not caught:
        return
    counts[0] += 1
    counts[1] += want is not None
    counts[2] += want is not None and name == want
    counts[3] += name is not None and name != want


def test_an_exact_determinant_test_is_told_why_it_raises_on_a_wide_jacobian_and_named_nothing_else():
    """``det(J) == 0`` raises on a wide J (no name fits every case, as the rule wants); the cases
    that raised say why, in hidden grading and in the public check, and no other name is given."""
    for student in SEEDS:
        bad = [r for r in hidden_results("is_singular", student, is_singular_det_exactly) if r.status != "passed"]
        assert bad and {r.mistake for r in bad if r.status == "wrong"} <= {None}, student
        assert {r.mistake for r in bad if r.status == "raised"} == {"a square-only operation on a non-square matrix"}
    caught, name, report = public_name("is_singular", is_singular_det_exactly)
    assert caught and name is None, report
    assert "raised LinAlgError" in report and "Why it raised: det, inv, eig and solve need a square matrix" in report
    assert "known mistake" not in report and "What it looks like" not in report, report


def test_a_row_of_U_is_named_where_each_column_of_U_is_one_line_and_never_otherwise():
    """``U[-1]`` for ``U[:, -1]``: named by the public cases (each column of U a line there, up to
    its sign); hidden cases with a null space of two dimensions, or a 2-row J (where a row of U
    may be its last column), cannot be told, so hidden grading names nothing."""
    caught, name, report = public_name("lost_direction", lost_row_of_U)
    assert caught and name == "a row of U for a column", report
    assert "What it looks like: your direction is the last row of U, U[-1], not its last column" in report
    for student in SEEDS:
        caught, name = hidden_name("lost_direction", student, lost_row_of_U)
        assert caught and name in (None, "a row of U for a column"), (student, name)


def test_declared_mistakes_do_not_collide():
    """No two declared mistakes of a task give the same value on every hidden case of a student:
    neither could ever be named."""
    for task_name, (_, task) in TASKS.items():
        items = planned(task_name, SEEDS[0])
        for a in task.mistakes:
            for b in task.mistakes:
                if a.name >= b.name:
                    continue
                same = []
                for p in items:
                    va = dict((n, v) for n, _, v in p.mistakes).get(a.name)
                    vb = dict((n, v) for n, _, v in p.mistakes).get(b.name)
                    same.append((va is None) == (vb is None) and (va is None or _equal(task, p, va, vb)))
                assert not all(same), (task_name, a.name, b.name)


def _equal(task, p, a, b):
    from exercises.checks import matches_mistake

    return matches_mistake(task.compare, p.expected, a, b, **task.compare_options)


def test_feedback_words_a_known_mistake_and_a_diagnosis_differently():
    from grader.outputs import feedback
    from grader.pipeline import _task_result

    def feedback_of(task_name, func):
        _, task = TASKS[task_name]
        items = planned(task_name, SEEDS[0])
        sent = call_in_process({task_name: func}, task_name, [p.wire for p in items],
                               max_value_bytes=Options().max_value_bytes, call_timeout=Options().call_timeout)
        t = _task_result(task, list(items), sorted((judge(task, items[r["index"]], r) for r in sent),
                                                   key=lambda r: r.index))
        result = SubmissionResult("s", "01_rigid_motion", t.score, 1.0, [t])
        return t, feedback.markdown("s", [result])

    t, text = feedback_of("unskew", unskew_reversed)
    assert t.feedback.mistakes == {"entries reversed": t.total - t.passed}
    assert "**What it looks like:** Your entries are in reverse order." in text
    t, text = feedback_of("unskew", unskew_upper)
    assert "**This looks like a known mistake: sign of w flipped.**" in text
    t, text = feedback_of("skew", skew_noisy)
    assert not t.feedback.mistakes and "looks like" not in text
