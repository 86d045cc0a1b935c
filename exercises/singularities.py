"""Notebook 06 declared: determinants, singular sets, rank, lost directions, manipulability."""

from __future__ import annotations

import numpy as np
import sympy as sp

import reference as ref

from .cases import random_matrix_of_rank, random_robot_case
from .common import as_form, pick_form
from .families import FAMILIES, make_family
from .spec import Case, Exercise, Mistake, Task

FAMILY_NAMES = tuple(FAMILIES)


def _family_label(fam) -> str:
    lengths = ", ".join(f"{k} = {v}" for k, v in fam.lengths.items())
    return f"{fam.name.replace('_', ' ')} ({', '.join(fam.rows)})" + (f" with {lengths}" if lengths else "")


def _determinant_hidden(rng, k):
    out = []
    for j in range(k):
        fam = make_family(FAMILY_NAMES[j % len(FAMILY_NAMES)], rng)
        out.append(Case(_family_label(fam), (fam.jacobian,), shown={"J": str(fam.jacobian.tolist())}))
    return out


def _conditions_case(fam, rng, label=None) -> Case:
    singular = [fam.singular_configuration(rng, w).tolist() for w in range(len(fam.conditions)) for _ in range(3)]
    regular = [fam.random_configuration(rng).tolist() for _ in range(6)]
    return Case(label or _family_label(fam), (fam.jacobian, list(fam.q)), shown={"J": str(fam.jacobian.tolist())},
                extra={"symbols": [s.name for s in fam.q], "singular_points": singular, "regular_points": regular})


def _conditions_hidden(rng, k):
    # the elbow, with two singular sets, comes up twice as often
    names = FAMILY_NAMES + ("elbow_3r",)
    return [_conditions_case(make_family(names[j % len(names)], rng), rng) for j in range(k)]


def _conditions_expected(case: Case) -> dict:
    # the check evaluates det J at points, so it needs its value, not the simplified form
    # ref.jacobian_determinant would spend most of the planning time on
    J = sp.Matrix(case.args[0])
    return {**case.extra, "det": J.det()}


def _numeric_hidden(rng, k, *, singular_only=False):
    """Square and wide Jacobians, half exactly singular: families, random robots, built matrices."""
    out = []
    for j in range(k):
        singular = singular_only or j % 2 == 0
        source = j % 3
        if source == 0:
            fam = make_family(FAMILY_NAMES[(j // 3) % len(FAMILY_NAMES)], rng)
            q = fam.singular_configuration(rng) if singular else fam.random_configuration(rng)
            J = fam.jacobian_at(q)
            label = f"{_family_label(fam)} at {'a singular' if singular else 'a regular'} configuration"
        elif source == 1:
            rc = random_robot_case(rng, joints="R", configuration="singular" if singular else "random",
                                   n=int(rng.integers(6, 8)))
            J = ref.basic_jacobian(rc.robot.dh, rc.robot.joint_types, rc.q)
            if not singular and ref.is_singular(J, 1e-3):
                J = random_matrix_of_rank(rng, 6, rc.robot.n, 6)
            label = f"6x{J.shape[1]} Jacobian of a random robot" + (" at a singular configuration" if singular else "")
        else:
            m = int(rng.integers(2, 7))
            n = m + int(rng.integers(0, 3))
            J = random_matrix_of_rank(rng, m, n, m - 1 if singular else m)
            label = f"{m}x{n} matrix" + (" with a zero singular value" if singular else " of full rank")
        out.append(Case(label, (as_form(J, pick_form(rng)),), shown={"J": np.asarray(J).tolist()},
                        tags=("singular",) if singular else ("regular",)))
    return out


def _left_null_expected(case: Case) -> dict:
    return {"J": np.asarray(case.args[0], dtype=float)}


def _q(n):
    return list(sp.symbols(f"q1:{n + 1}", real=True))


def _planar_2r_symbolic(l1=1, l2=sp.Rational(4, 5)):
    q1, q2 = _q(2)
    return sp.Matrix([[-l1 * sp.sin(q1) - l2 * sp.sin(q1 + q2), -l2 * sp.sin(q1 + q2)],
                      [l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2), l2 * sp.cos(q1 + q2)]]), [q1, q2]


def _public_conditions():
    rng = np.random.default_rng(6)
    return [_conditions_case(make_family("planar_2r", rng), rng, "planar 2R"),
            _conditions_case(make_family("elbow_3r", rng), rng, "elbow 3R arm (vx, vy, vz)")]


def _public_numeric(singular_only=False):
    stretched = ref.tool_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0.3, 0.0], [0.8, 0, 0])[:2]
    bent = ref.tool_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0.3, 1.2], [0.8, 0, 0])[:2]
    cases = [Case("planar 2R stretched out (q2 = 0)", (stretched.tolist(),)),
             Case("2x3 matrix with a repeated row", ([[1.0, 2.0, 0.5], [1.0, 2.0, 0.5]],))]
    if not singular_only:
        cases.insert(1, Case("planar 2R bent (q2 = 1.2)", (bent.tolist(),)))
    return cases


def _diag_product(J):
    J = sp.Matrix(J)
    return sp.prod([J[i, i] for i in range(min(J.shape))])


def _missing_set(J, q):
    """Keep only the first condition: miss the others (the elbow's wrist-on-axis set, say)."""
    return ref.singular_conditions(J, q)[:1]


def _literal_manipulability(J):
    J = np.asarray(J, dtype=float)
    with np.errstate(invalid="ignore"):
        return float(np.sqrt(np.linalg.det(J @ J.T)))


def _det_exact(J):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.det(J @ J.T) == 0.0)


def _right_vector(J):
    _, _, Vt = np.linalg.svd(np.asarray(J, dtype=float))
    return Vt[-1]


EXERCISE = Exercise(
    name="06_singularities",
    title="Singularities",
    tasks=(
        Task("jacobian_determinant", 1, ref.jacobian_determinant, _determinant_hidden,
             lambda: [Case("planar 2R (l1 = 1, l2 = 0.8)", (_planar_2r_symbolic()[0],))],
             compare="sympy_equal", k=10, mistakes=(
            Mistake("product of the diagonal", "the determinant of a full matrix is not the product of its diagonal",
                    _diag_product),
        )),
        Task("singular_conditions", 2, ref.singular_conditions, _conditions_hidden, _public_conditions,
             compare="zero_sets", k=10, expect=_conditions_expected, mistakes=(
            Mistake("missing a singular set", "factor the whole determinant: every factor that depends on q is a "
                    "singular set (the elbow has two)", _missing_set),
        )),
        Task("is_singular", 1, ref.is_singular, _numeric_hidden, _public_numeric, compare="bool", mistakes=(
            Mistake("determinant judged exactly", "det(J J^T) of a singular J comes out near 1e-17, not 0: judge by "
                    "the smallest singular value against tol", _det_exact),
        )),
        Task("lost_direction", 1, ref.lost_direction, lambda rng, k: _numeric_hidden(rng, k, singular_only=True),
             lambda: _public_numeric(singular_only=True), compare="unit_left_null", expect=_left_null_expected,
             mistakes=(
            Mistake("right singular vector", "the lost direction lives in task space: the last column of U, not of V",
                    _right_vector),
        )),
        Task("manipulability", 1, ref.manipulability, _numeric_hidden, _public_numeric, mistakes=(
            Mistake("literal square root of det(J J^T)", "at a singularity det(J J^T) can come out slightly negative "
                    "and its square root NaN: multiply the singular values instead", _literal_manipulability),
        )),
    ),
)
