"""Notebook 06 declared: determinants, singular sets, rank, lost directions, manipulability."""

from __future__ import annotations

import functools
import math

import numpy as np
import sympy as sp

import reference as ref
from reference.conventions import SINGULAR_TOL

from .cases import random_matrix_of_rank, random_robot_case
from .checks import AnyOf, NumbersBetween, UnitVectors
from .common import as_form, dealt, pick_form
from .families import FAMILIES, make_family, planar_2r, random_length
from .spec import Case, Exercise, Mistake, Task

FAMILY_NAMES = tuple(FAMILIES)


def _family_label(fam) -> str:
    lengths = ", ".join(f"{k} = {v}" for k, v in fam.lengths.items())
    return f"{fam.name.replace('_', ' ')} ({', '.join(fam.rows)})" + (f" with {lengths}" if lengths else "")


def _determinant_hidden(rng, k):
    out = []
    for name in dealt(rng, FAMILY_NAMES, k):
        fam = make_family(name, rng)
        out.append(Case(_family_label(fam), (fam.jacobian,), shown={"J": str(fam.jacobian.tolist())}))
    return out


def _conditions_case(fam, rng, label=None) -> Case:
    singular = [fam.singular_configuration(rng, w).tolist() for w in range(len(fam.conditions)) for _ in range(3)]
    regular = [fam.random_configuration(rng).tolist() for _ in range(6)]
    return Case(label or _family_label(fam), (fam.jacobian, list(fam.q)), shown={"J": str(fam.jacobian.tolist())},
                extra={"symbols": [s.name for s in fam.q], "singular_points": singular, "regular_points": regular})


#: The kinds of case of ``singular_conditions``, the first ones first when k is short: the two
#: edge cases of the contract (det J identically zero: ``[0]``; a non-zero constant: ``[]``),
#: every family (the elbow, with two singular sets, twice), and a constant determinant that only
#: sin^2 + cos^2 = 1 shows to be one. Beyond these, families again.
CONDITION_KINDS = ("det-identically-zero", "det-constant", "planar_2r", "planar_3r", "elbow_3r", "planar_2r-unit",
                   "scara", "spherical_wrist", "elbow_3r", "det-constant-turntable")


def _conditions_hidden(rng, k):
    plan = [CONDITION_KINDS[j] if j < len(CONDITION_KINDS) else str(rng.choice(FAMILY_NAMES)) for j in range(k)]
    out = []
    for i in rng.permutation(k):
        kind = plan[i]
        if kind.startswith("det-"):
            out.append(_edge_case(rng, kind))
        elif kind == "planar_2r-unit":  # l1 l2 = 1: det J is sin(q2) itself, a product with no constant factor
            out.append(_conditions_case(planar_2r(rng, unit_product=True), rng))
        else:
            out.append(_conditions_case(make_family(kind, rng), rng))
    return out


def _edge_case(rng, kind: str) -> Case:
    """A square Jacobian of a small robot whose determinant is identically zero or a constant.

    * identically zero, one of: the planar 3R (vx, vy, wz) with ``l2 = 0`` (joints 2 and 3 on
      one axis: two equal columns); the SCARA with ``l2 = 0`` (its roll axis on the elbow's:
      columns 2 and 4 equal); the elbow arm's (vx, vy, wz) rows (joints 2 and 3 move the wrist
      only in the arm's vertical plane, so vx and vy of their columns are proportional to
      (cos q1, sin q1): a 2 x 2 minor that vanishes everywhere);
    * a constant, one of: a planar PPR (an x-y table carrying a turning arm of length l, rows
      vx, vy, wz: det J = 1); a Cartesian PPP (axes along +-x, +-y, +-z: det J = +-1);
    * ``det-constant-turntable``: a planar RPP (a turntable carrying an x-y slide, rows vx, vy,
      wz), det J = cos^2 q1 + sin^2 q1 = 1.
    """
    if kind == "det-identically-zero":
        which = str(rng.choice(["planar_3r", "scara", "elbow_3r"]))
        if which == "planar_3r":
            l1, l3 = random_length(rng), random_length(rng)
            q1, q2, q3 = q = _q(3)
            s1, s123, c1, c123 = sp.sin(q1), sp.sin(q1 + q2 + q3), sp.cos(q1), sp.cos(q1 + q2 + q3)
            J = sp.Matrix([[-l1 * s1 - l3 * s123, -l3 * s123, -l3 * s123],
                           [l1 * c1 + l3 * c123, l3 * c123, l3 * c123], [1, 1, 1]])
            label = f"planar 3R (vx, vy, wz) with l1 = {l1}, l2 = 0, l3 = {l3}: joints 2 and 3 on one axis"
        elif which == "scara":
            l1 = random_length(rng)
            q1, q2, q3, q4 = q = _q(4)
            J = sp.Matrix([[-l1 * sp.sin(q1), 0, 0, 0], [l1 * sp.cos(q1), 0, 0, 0], [0, 0, 1, 0], [1, 1, 0, 1]])
            label = f"SCARA (vx, vy, vz, wz) with l1 = {l1}, l2 = 0: the roll axis on the elbow's axis"
        else:
            fam = make_family("elbow_3r", rng)
            q = list(fam.q)
            J = sp.Matrix.vstack(fam.jacobian[:2, :], sp.Matrix([[1, 0, 0]]))
            lengths = ", ".join(f"{k} = {v}" for k, v in fam.lengths.items())
            label = f"elbow 3R arm (vx, vy, wz) with {lengths}"
        points = [rng.uniform(-np.pi, np.pi, size=len(q)).tolist() for _ in range(6)]
        extra = {"symbols": [s.name for s in q], "singular_points": points, "regular_points": []}
        tags = ("det-identically-zero", f"kind={which}")
    else:
        if kind == "det-constant-turntable":
            which = "rpp"
        else:
            which = str(rng.choice(["ppr", "ppp"]))
        if which == "ppr":
            l3 = random_length(rng)
            q1, q2, q3 = q = _q(3)
            J = sp.Matrix([[1, 0, -l3 * sp.sin(q3)], [0, 1, l3 * sp.cos(q3)], [0, 0, 1]])
            label = f"planar PPR (vx, vy, wz): an x-y table carrying an arm of length {l3}"
        elif which == "ppp":
            q = _q(3)
            signs = rng.choice([-1, 1], size=3)
            J = sp.diag(*[int(v) for v in signs])
            label = "Cartesian PPP (vx, vy, vz) with axes along " + ", ".join(
                f"{'+' if v > 0 else '-'}{axis}" for v, axis in zip(signs, "xyz"))
        else:
            q1, q2, q3 = q = _q(3)
            s1, c1 = sp.sin(q1), sp.cos(q1)
            J = sp.Matrix([[-q2 * s1 - q3 * c1, c1, -s1], [q2 * c1 - q3 * s1, s1, c1], [1, 0, 0]])
            label = "planar RPP (vx, vy, wz): a turntable carrying an x-y slide"
        points = [rng.uniform(-np.pi, np.pi, size=len(q)).tolist() for _ in range(6)]
        extra = {"symbols": [s.name for s in q], "singular_points": [], "regular_points": points}
        tags = ("det-constant", f"kind={which}")
    return Case(label, (J, list(q)), shown={"J": str(J.tolist())}, extra=extra, tags=tags)


def _conditions_expected(case: Case) -> dict:
    # the check evaluates det J at points, so it needs its value, not the simplified form
    # ref.jacobian_determinant would spend most of the planning time on
    J = sp.Matrix(case.args[0])
    return {**case.extra, "det": J.det()}


#: The sources of the numeric Jacobians, each singular and regular (built matrices, the cheapest,
#: first: they fill the cases beyond a multiple of six).
NUMERIC_KINDS = tuple((source, singular) for source in ("matrix", "robot", "family") for singular in (True, False))


def _numeric_hidden(rng, k, *, singular_only=False):
    """Square and wide Jacobians, half exactly singular: families, random robots, built matrices.

    Which case is singular, and where each kind sits, is drawn from ``rng``."""
    kinds = tuple(kd for kd in NUMERIC_KINDS if kd[1]) if singular_only else NUMERIC_KINDS
    plan = dealt(rng, kinds, k)
    families = iter(dealt(rng, FAMILY_NAMES, sum(source == "family" for source, _ in plan)))
    out = []
    for source, singular in plan:
        J, label = _numeric_jacobian(rng, source, singular, families)
        out.append(Case(label, (as_form(J, pick_form(rng)),), shown={"J": np.asarray(J).tolist()},
                        tags=("singular",) if singular else ("regular",)))
    return out


def _numeric_jacobian(rng, source: str, singular: bool, families) -> tuple[np.ndarray, str]:
    if source == "family":
        fam = make_family(next(families), rng)
        q = fam.singular_configuration(rng) if singular else fam.random_configuration(rng)
        J = fam.jacobian_at(q)
        return J, f"{_family_label(fam)} at {'a singular' if singular else 'a regular'} configuration"
    if source == "robot":
        rc = random_robot_case(rng, joints="R", configuration="singular" if singular else "random",
                               n=int(rng.integers(6, 8)))
        J = ref.basic_jacobian(rc.robot.dh, rc.robot.joint_types, rc.q)
        if not singular and ref.is_singular(J, 1e-3):
            J = random_matrix_of_rank(rng, 6, rc.robot.n, 6)
        return J, f"6x{J.shape[1]} Jacobian of a random robot" + (" at a singular configuration" if singular else "")
    m = int(rng.integers(2, 7))
    n = m + int(rng.integers(0, 3))
    J = random_matrix_of_rank(rng, m, n, m - 1 if singular else m)
    return J, f"{m}x{n} matrix" + (" with a zero singular value" if singular else " of full rank")


#: The cases of ``is_singular`` by answer, the kinds every student gets first. Besides exact
#: singularities and regular Jacobians (families, random robots, built matrices):
#:
#: * ``{below,above}-tol-{small,large}-{kw,pos}``: the smallest singular value 0.2 to 0.6 times,
#:   or 2 to 5 times, a tolerance other than the default, small (1e-13 to 1e-10) or large (1e-6
#:   to 1e-2), passed as ``tol=`` or as the second argument. An answer that ignores ``tol``, or
#:   ranks by ``np.linalg.matrix_rank`` (its own tolerance), fails below a large one; one that
#:   ignores it fails above a small one too; and neither the size nor the form of ``tol`` tells
#:   the answer.
#: * ``below-default``: the smallest singular value 1e-13 to 1e-10, not zero: below 1e-9, above
#:   ``np.linalg.matrix_rank``'s own tolerance (about 1e-15 here).
#: * ``above-default``: the smallest singular value 2e-9 to 1e-7 (regular), where det(J J^T) and
#:   the eigenvalues of J J^T (its square) are below 1e-9.
#: * ``matrix`` (singular): a built matrix with a zero row, where even ``det(J J^T) == 0`` holds
#:   (so that an answer judged by that test is right somewhere, and can be told from one that
#:   always says False).
#: * ``sheared``: square and far from normal, every eigenvalue 1e-4 to 1e-3 and the smallest
#:   singular value below 1e-12 (the smallest |eigenvalue| is not the smallest singular value);
#: * ``large-det``: square, the smallest singular value 1e-11 to 1e-10 and the others large,
#:   ``|det J|`` 10 to 1000 times the tolerance; ``small-det``: square, uniformly small, ``|det J|``
#:   1e-3 to 1e-1 times the tolerance with every singular value far above it.
#: * ``tiny``: every singular value tiny, the smallest 1e-10 to 5e-10 and the others 2e-9 to 1e-8:
#:   singular, and ``det(J J^T)`` is far from 0 in floating point on any machine (elsewhere a
#:   singular J's rounds to either side of 0, or to 0 itself, as the machine's BLAS decides). It
#:   tells a test of ``det(J J^T) == 0`` from one that ignores ``tol``, whatever the machine.
#:
#: With the task's 22 cases, 11 singular and 11 regular, every student gets the first 11 kinds of each.
SINGULAR_VALUE_KINDS = {
    True: ("family", "below-tol-large-kw", "below-default", "sheared", "large-det", "robot", "matrix",
           "below-tol-large-pos",
           "below-tol-small-kw", "spread-small", "tiny", "below-tol-small-pos", "family"),
    False: ("family", "above-default", "small-det", "above-tol-small-kw", "above-tol-large-pos", "robot", "matrix",
            "above-tol-large-kw", "spread-large", "above-tol-small-pos", "family"),
}


def _is_singular_hidden(rng, k):
    """Half singular, half regular (the odd one either way), in an order drawn from ``rng``."""
    n_singular = k // 2 + int(k % 2 == 1 and rng.random() < 0.5)
    yes, no = SINGULAR_VALUE_KINDS[True], SINGULAR_VALUE_KINDS[False]
    plan = [(True, yes[j % len(yes)]) for j in range(n_singular)]
    plan += [(False, no[j % len(no)]) for j in range(k - n_singular)]
    plan = [plan[i] for i in rng.permutation(k)]
    families = iter(dealt(rng, FAMILY_NAMES, sum(kind == "family" for _, kind in plan)))
    out = []
    for singular, kind in plan:
        tags = ("singular" if singular else "regular", f"kind={kind}")
        args: tuple = ()
        kwargs: dict = {}
        if kind in ("family", "robot", "matrix"):
            J, label = _numeric_jacobian(rng, kind, singular, families)
            if kind == "matrix" and singular:  # a zero row: det(J J^T) is exactly 0, as a test of == 0 wants
                J = np.array(J, dtype=float)
                J[int(rng.integers(J.shape[0]))] = 0.0
                label += " (a zero row)"
        else:
            J, label, tol, more = _boundary_jacobian(rng, kind)
            tags += more
            if tol is not None and kind.endswith("-kw"):
                kwargs = {"tol": tol}
            elif tol is not None:
                args = (tol,)
        shown = {"J": np.asarray(J).tolist(), **({"tol": args[0]} if args else kwargs)}
        out.append(Case(label, (as_form(J, pick_form(rng)), *args), kwargs=kwargs, shown=shown, tags=tags))
    return out


def _boundary_jacobian(rng, kind: str):
    """``(J, label, tol or None, tags)`` for a boundary kind of ``SINGULAR_VALUE_KINDS``; ``tol``
    is ``None`` where the case leaves the default. J is built from the singular values it needs."""
    default = SINGULAR_TOL
    if kind in ("large-det", "small-det"):
        m = int(rng.integers(3, 7)) if kind == "large-det" else int(rng.integers(2, 7))
        n = m
    else:
        m = int(rng.integers(2, 7))
        n = m + int(rng.integers(0, 3))
    s = rng.uniform(0.5, 2.0, size=m)
    tol = None
    if "-tol-" in kind:
        side, _, size, _ = kind.split("-")
        tol = float(10.0 ** (rng.uniform(-13.0, -10.0) if size == "small" else rng.uniform(-6.0, -2.0)))
        s[0] = tol * (rng.uniform(0.2, 0.6) if side == "below" else rng.uniform(2.0, 5.0))
        what = f"just {side} tol"
    elif kind == "below-default":
        s[0] = 10.0 ** rng.uniform(-13.0, -10.0)
        what = "tiny but not zero"
    elif kind == "sheared":
        # far from normal: eigenvalues all a (1e-4 to 1e-3), a huge shear b, so the smallest
        # singular value, about a^2 / b, is below 1e-12 (a test of eigenvalues calls it regular)
        a, b = 10.0 ** rng.uniform(-4.0, -3.0), 10.0 ** rng.uniform(4.0, 6.0)
        T = np.diag(np.full(m, a)) + np.diag(np.full(m - 1, b), 1)
        Q = np.linalg.qr(rng.normal(size=(m, m)))[0]
        J = Q @ T @ Q.T
        return J, (f"{m}x{m} matrix far from normal: every eigenvalue about {a:.1e}, the smallest singular value "
                   "below tol"), None, ()
    elif kind == "above-default":
        s[0] = 10.0 ** rng.uniform(math.log10(2e-9), -7.0)
        what = "small but not below tol"
    elif kind == "large-det":
        # one singular value far below tol, the others large enough that |det J| = tol * 10^(1..3)
        s[0] = 10.0 ** rng.uniform(-11.0, -10.0)
        logs = rng.uniform(-0.5, 0.5, size=m - 1)
        target = math.log10(default) + rng.uniform(1.0, 3.0) - math.log10(s[0])
        s[1:] = 10.0 ** (logs - logs.mean() + target / (m - 1))
        what = "below tol although |det J| is not small"
    elif kind == "spread-small":
        # every singular value small, the smallest below tol: J J^T's condition number is modest
        # (a test relative to the largest singular value, or to cond(J), calls it regular)
        s = 10.0 ** rng.uniform(-3.0, -2.0, size=m)
        s[0] = 10.0 ** rng.uniform(-9.7, -9.3)
        what = "below tol, and so are the others nearly"
    elif kind == "tiny":
        # all small, none far from the others: det(J J^T) is tiny but its rounding tinier still
        s = 10.0 ** rng.uniform(math.log10(2e-9), -8.0, size=m)
        s[0] = 10.0 ** rng.uniform(-10.0, math.log10(5e-10))
        what = "below tol, and every other one tiny too"
    elif kind == "spread-large":
        # the smallest singular value well above tol, the largest huge: cond(J) beyond 1 / tol
        # (a test relative to the largest singular value calls it singular)
        s = 10.0 ** rng.uniform(-2.0, 7.0, size=m)
        s[0] = 10.0 ** rng.uniform(-3.0, -2.0)
        s[-1] = 10.0 ** rng.uniform(7.0, 8.0)
        what = "well above tol, the largest huge"
    else:  # small-det: every singular value scaled by c, so that |det J| = tol * 10^-(1..3)
        c = (default * 10.0 ** -rng.uniform(1.0, 3.0) / np.prod(s)) ** (1.0 / m)
        s = c * s
        what = "far above tol although |det J| is tiny"
    J = _with_singular_values(rng, m, n, s)
    if tol is None:
        passed = ", tol = 1e-9 (the default)"
    else:
        passed = f", tol = {tol:.1e} passed as " + ("tol=" if kind.endswith("-kw") else "the second argument")
    tags = ("near-tol",) if "-tol-" in kind else ((kind,) if kind.endswith("-det") else ())
    return J, f"{m}x{n} matrix whose smallest singular value is {what}{passed}", tol, tags


def _with_singular_values(rng, m: int, n: int, s) -> np.ndarray:
    """An ``(m, n)`` matrix (``m <= n``) with singular values ``s`` (length m), random singular vectors."""
    U, _ = np.linalg.qr(rng.normal(size=(m, m)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return (U * np.asarray(s, dtype=float)) @ V[:, :m].T


def _left_null_expected(case: Case) -> dict:
    return {"J": np.asarray(case.args[0], dtype=float)}


def _q(n):
    return list(sp.symbols(f"q1:{n + 1}", real=True))


#: The public cases' link lengths: exact rationals that are not tenths, so that no hidden case
#: (whose lengths are k/10) has the same symbolic Jacobian.
L1, L2 = sp.Rational(5, 4), sp.Rational(3, 4)


def _planar_2r_symbolic(l1=L1, l2=L2):
    q1, q2 = _q(2)
    return sp.Matrix([[-l1 * sp.sin(q1) - l2 * sp.sin(q1 + q2), -l2 * sp.sin(q1 + q2)],
                      [l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2), l2 * sp.cos(q1 + q2)]]), [q1, q2]


def _elbow_symbolic(l1=sp.Rational(1, 2), l2=L1, l3=L2):
    """The elbow 3R arm's (vx, vy, vz) rows: det J = -l2 l3 sin q3 (l2 cos q2 + l3 cos(q2 + q3))."""
    q1, q2, q3 = q = _q(3)
    reach = l2 * sp.cos(q2) + l3 * sp.cos(q2 + q3)
    p = sp.Matrix([sp.cos(q1) * reach, sp.sin(q1) * reach, l1 + l2 * sp.sin(q2) + l3 * sp.sin(q2 + q3)])
    return p.jacobian(q), q


def _elbow_wrist_on_axis(q1: float, q3: float, branch: int) -> list[float]:
    """A configuration of the public elbow arm with its wrist centre on joint 1's axis."""
    l2, l3 = float(L1), float(L2)
    q2 = math.pi / 2 - math.atan2(l3 * math.sin(q3), l2 + l3 * math.cos(q3)) + branch * math.pi
    return [q1, q2, q3]


#: The determinant's public link lengths: products of them (10/9, 50/27, 20/27) are no short
#: binary or decimal fractions, so a determinant rounded to a few digits (``sp.N(d, 3)``,
#: ``sp.N(d, 6)``) fails, as the notebook says; not tenths either (see ``L1, L2``).
DET_L1, DET_L2 = sp.Rational(5, 3), sp.Rational(2, 3)


def _public_determinant():
    return [Case("planar 2R (l1 = 5/3, l2 = 2/3)", (_planar_2r_symbolic(DET_L1, DET_L2)[0],)),
            Case("elbow 3R arm (vx, vy, vz) with l2 = 5/3, l3 = 2/3: a 3x3 determinant",
                 (_elbow_symbolic(l2=DET_L1, l3=DET_L2)[0],))]


def _fixed_conditions_case(label, J, q, singular, regular, tags=()) -> Case:
    return Case(label, (J, list(q)), shown={"J": str(J.tolist())}, tags=tags,
                extra={"symbols": [s.name for s in q], "singular_points": singular, "regular_points": regular})


def _public_conditions():
    J2, q2 = _planar_2r_symbolic()
    elbow, q3 = _elbow_symbolic()
    a1, a2, a3 = _q(3)
    l1, l3 = L1, L2
    planar_3r_l2_zero = sp.Matrix([[-l1 * sp.sin(a1) - l3 * sp.sin(a1 + a2 + a3), -l3 * sp.sin(a1 + a2 + a3),
                                    -l3 * sp.sin(a1 + a2 + a3)],
                                   [l1 * sp.cos(a1) + l3 * sp.cos(a1 + a2 + a3), l3 * sp.cos(a1 + a2 + a3),
                                    l3 * sp.cos(a1 + a2 + a3)], [1, 1, 1]])
    ppr = sp.Matrix([[1, 0, -L2 * sp.sin(a3)], [0, 1, L2 * sp.cos(a3)], [0, 0, 1]])
    anywhere = [[0.3, -1.2, 2.0], [-2.5, 0.7, -0.4], [1.4, 2.9, 0.1], [0.0, 0.0, 0.0]]
    return [
        _fixed_conditions_case("planar 2R (l1 = 5/4, l2 = 3/4)", J2, q2,
                               [[0.4, 0.0], [-1.3, math.pi], [2.2, 0.0]], [[0.4, 1.1], [-1.3, -2.0], [2.2, 0.6]]),
        _fixed_conditions_case("planar 2R with l1 = 4/3, l2 = 3/4: det J is exactly sin(q2)",
                               _planar_2r_symbolic(sp.Rational(4, 3), L2)[0], q2,
                               [[0.4, 0.0], [-1.3, math.pi], [2.2, 0.0]], [[0.4, 1.1], [-1.3, -2.0], [2.2, 0.6]]),
        _fixed_conditions_case("elbow 3R arm (vx, vy, vz) with l2 = 5/4, l3 = 3/4: two singular sets", elbow, q3,
                               [[0.7, 0.4, 0.0], [-1.0, 1.2, math.pi], _elbow_wrist_on_axis(0.7, 0.8, 0),
                                _elbow_wrist_on_axis(-2.2, 2.0, 1)],
                               [[0.5, 0.3, 1.2], [-1.4, -0.6, -2.0], [2.3, 2.1, 0.9]]),
        _fixed_conditions_case("planar 3R (vx, vy, wz) with l1 = 5/4, l2 = 0, l3 = 3/4: joints 2 and 3 on one axis, "
                               "so det J = 0 everywhere", planar_3r_l2_zero, [a1, a2, a3], anywhere, [],
                               tags=("det-identically-zero",)),
        _fixed_conditions_case("planar PPR (vx, vy, wz): an x-y table carrying an arm of length 3/4, so det J is a "
                               "non-zero constant", ppr, [a1, a2, a3], [], anywhere, tags=("det-constant",)),
    ]


def _two_link(l1, l2, q):
    """The (vx, vy) rows of a planar 2R arm's tip Jacobian."""
    return ref.tool_jacobian([[0, 0, 0, 0], [0, l1, 0, 0]], "RR", q, [l2, 0, 0])[:2]


#: The planar 2R arm of notebook 06 (l1 = 0.8, l2 = 0.6) stretched out at q = (0.5, 0), as the
#: text says: det J comes out as about 7e-17 in floating point, not 0, and det(J J^T) slightly
#: negative (a literal square root is NaN).
STRETCHED = _two_link(0.8, 0.6, [0.5, 0.0])


def _planar_3r_xy(q):
    """The (vx, vy) rows of a planar 3R arm's tip Jacobian: 2 x 3, wide."""
    return ref.tool_jacobian([[0, 0, 0, 0], [0, 0.8, 0, 0], [0, 0.6, 0, 0]], "RRR", q, [0.4, 0, 0])[:2]


def _public_is_singular():
    return [
        Case("planar 2R (l1 = 0.8, l2 = 0.6) stretched out at q = (0.5, 0): det J is about 7e-17, not 0",
             (STRETCHED.tolist(),)),
        Case("the same arm nearly stretched, q2 = 1e-5: the smallest singular value is about 3e-6, not below 1e-9",
             (_two_link(0.8, 0.6, [0.5, 1e-5]).tolist(),)),
        Case("the same arm closer still, q2 = 1e-8, tol not passed: the smallest singular value is about 3.2e-9, "
             "above the default tol = 1e-9, so not singular", (_two_link(0.8, 0.6, [0.5, 1e-8]).tolist(),)),
        Case("a planar 3R's (vx, vy) rows: a 2x3 Jacobian of full rank", (_planar_3r_xy([0.4, -0.9, 1.3]),)),
        Case("a tiny arm's 6x6 Jacobian, diag(1e-4, 1e-4, 1e-4, 1, 1, 1): det J is 1e-12, yet its smallest singular "
             "value, 1e-4, is far above 1e-9", (np.diag([1e-4, 1e-4, 1e-4, 1.0, 1.0, 1.0]).tolist(),)),
        Case("a badly scaled 3x3, diag(1e3, 1e3, 1e-10): det J is 1e-4, yet its smallest singular value is below 1e-9",
             (np.diag([1e3, 1e3, 1e-10]).tolist(),)),
        Case("a sheared 2x2, [[1e-5, 1e5], [0, 1e-5]]: both eigenvalues are 1e-5, its smallest singular value 1e-15",
             ([[1e-5, 1e5], [0.0, 1e-5]],)),
        Case("a 2R micro-arm (links of 2 mm and 1.5 mm) at q2 = 0.3, tol = 1e-3 passed as tol=: its smallest "
             "singular value, about 2.4e-4, is below tol", (_two_link(0.002, 0.0015, [0.5, 0.3]).tolist(),),
             kwargs={"tol": 1e-3}),
    ]


def _public_lost_direction():
    elbow = ref.tool_jacobian([[0, 0, 0.5, 0], [np.pi / 2, 0, 0, 0], [0, 0.8, 0, 0]], "RRR", [0.7, 0.4, 0.0],
                              [0.6, 0, 0])[:3]
    scara = ref.basic_jacobian([[0, 0, 0, 0], [0, 0.7, 0, 0], [0, 0.5, 0, 0], [0, 0, 0, 0]], "RRPR",
                               [0.3, 0.0, 0.1, 0.5])[:3]
    return [
        Case("planar 2R (l1 = 0.8, l2 = 0.6) stretched out at q = (0.5, 0)", (STRETCHED.tolist(),)),
        Case("elbow 3R arm (vx, vy, vz) with its elbow stretched out (q3 = 0): 3x3", (elbow,)),
        Case("a SCARA's (vx, vy, vz) rows with its elbow stretched out (q2 = 0): 3x4, wide", (scara.tolist(),)),
    ]


def _public_manipulability():
    return [
        Case("planar 2R (l1 = 0.8, l2 = 0.6) stretched out at q = (0.5, 0): manipulability 0", (STRETCHED.tolist(),)),
        Case("the same arm bent the other way, q2 = -1.2 (det J < 0), as an ndarray",
             (np.array(_two_link(0.8, 0.6, [0.5, -1.2]), dtype=float),)),
        Case("a planar 3R's (vx, vy) rows: a 2x3 Jacobian of full rank", (_planar_3r_xy([0.4, -0.9, 1.3]).tolist(),)),
        Case("a large planar 2R (links of 3 m and 2 m) stretched out at q = (2.3, 0): manipulability 0, though "
             "det(J J^T) comes out near 3e-14", (_two_link(3.0, 2.0, [2.3, 0.0]).tolist(),)),
    ]


def _diag_product(J):
    J = sp.Matrix(J)
    return sp.prod([J[i, i] for i in range(min(J.shape))])


@functools.lru_cache(maxsize=32)
def _reference_conditions(J: sp.ImmutableMatrix, q: tuple) -> tuple:
    # the mistakes below all start from the right answer: planning computes it once per case
    return tuple(ref.singular_conditions(J, list(q)))


def _conditions(J, q) -> list:
    return list(_reference_conditions(sp.ImmutableMatrix(J), tuple(q)))


def _missing_set(J, q):
    """Keep only the first condition: miss the others (the elbow's wrist-on-axis set, say)."""
    return _conditions(J, q)[:1]


def _zero_det_empty(J, q):
    """Keep the factors that depend on q: for a determinant that is zero everywhere, none."""
    conditions = _conditions(J, q)
    return [] if conditions == [0] else conditions


def _constant_det_everywhere(J, q):
    """No factor depends on q taken to mean 'singular everywhere', for a non-zero constant too."""
    return _conditions(J, q) or [sp.Integer(0)]


def det_JJt_range(J) -> tuple[float, float]:
    """``(low, high)``: where ``np.linalg.det(J @ J.T)`` lands in double precision, whatever order
    of operations a machine's BLAS and LAPACK take.

    Forming ``J J^T`` errs in entry ``(i, j)`` by at most about ``n eps |J_i| |J_j|`` (rows ``J_i``),
    Gaussian elimination by about ``m^2 eps`` times the entries (Higham, *Accuracy and Stability
    of Numerical Algorithms*, 3.5 and 9.3): relative to the rows, so the bound is worked out for
    ``J`` with its rows scaled to length 1 (``det`` scales by the squared lengths). There a
    perturbation of norm ``d`` moves the determinant by at most ``prod(l_i + d) - prod(l_i)``,
    ``l_i`` the eigenvalues of ``J J^T`` (Ipsen and Rehman, 2008), themselves known to within
    ``d``. The interval is twice that bound with four times the error sizes: wide where ``J`` is
    singular (the true value, 0, is below the rounding), a sliver elsewhere. A zero row of ``J``
    makes a zero row and column of ``J J^T`` and a zero pivot in any order of operations: the
    determinant is then exactly 0.

    Parameters
    ----------
    J : (m, n) array_like
        A Jacobian (any ``m``, ``n``).

    Examples
    --------
    >>> low, high = det_JJt_range([[1.0, 2.0], [2.0, 4.0]])  # singular: det(J J^T) rounds to either side of 0
    >>> low < 0.0 < high < 1e-10
    True
    >>> det_JJt_range([[1.0, 0.0], [0.0, 0.0]])  # a zero row: exactly 0
    (0.0, 0.0)
    >>> low, high = det_JJt_range([[1e3, 0.0], [0.0, 1e-10]])  # badly scaled, but not singular to rounding
    >>> 0.99e-14 < low < high < 1.01e-14
    True
    """
    J = np.asarray(J, dtype=float)
    m, n = J.shape
    lengths = np.sqrt(np.sum(J * J, axis=1))
    if not np.all(lengths > 0.0):
        return 0.0, 0.0
    eps = float(np.finfo(float).eps)
    s = np.linalg.svd(J / lengths[:, None], compute_uv=False)
    eigenvalues = np.zeros(m)  # of the scaled J J^T: the squared singular values, 0 for a tall J's missing ones
    eigenvalues[:min(m, s.size)] = s[:m] ** 2
    error = 4.0 * (n + m * m) * eps * m  # m: the squared norm of the scaled J
    exact, top = float(np.prod(eigenvalues)), float(np.prod(eigenvalues + error))
    width = 2.0 * (top - exact) + 2.0 * m * eps * top
    scale = float(np.prod(lengths ** 2))
    return scale * (exact - width), scale * (exact + width)


def _sqrt_det_as_written(J):
    J = np.asarray(J, dtype=float)
    with np.errstate(invalid="ignore"):
        return float(np.sqrt(np.linalg.det(J @ J.T)))


def _det_exact_as_written(J, tol=SINGULAR_TOL):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.det(J @ J.T) == 0.0)


def _last_row_of_Vt(J):
    _, _, Vt = np.linalg.svd(np.asarray(J, dtype=float))
    return Vt[-1]


def _literal_manipulability(J):
    """``sqrt(det(J J^T))`` computed literally: where ``det(J J^T)`` can round below 0 (a singular
    J), NaN or a small number, whichever the machine's rounding gives."""
    low, high = det_JJt_range(J)
    return NumbersBetween(math.sqrt(max(low, 0.0)), math.sqrt(max(high, 0.0)), nan=low < 0.0)


def _det_exact(J, tol=SINGULAR_TOL):
    """``det(J J^T) == 0`` computed literally: True or False, whichever the machine's rounding
    gives, where ``det(J J^T)`` can round to 0 and also not (True only for a zero row of J)."""
    low, high = det_JJt_range(J)
    zero, nonzero = low <= 0.0 <= high, not low == high == 0.0
    return AnyOf((True, False)) if zero and nonzero else zero


#: Singular values closer than this fraction of the largest to the smallest count as the smallest:
#: rounding mixes their singular vectors differently on each machine (the square root of eps,
#: far above what rounding moves a singular value by, far below any gap the cases mean).
SAME_SINGULAR_VALUE = 2.0 ** -26


def smallest_right_singular_vectors(J) -> np.ndarray:
    """Orthonormal columns spanning the right singular vectors of J's smallest singular value.

    A wide J's missing singular values count as 0, so for a singular or wide J this is its null
    space: ``Vt[-1]`` of ``np.linalg.svd(J)`` is one unit vector of it, and which one (a sign, a
    direction in a null space that is not a line) depends on the machine's LAPACK.

    Parameters
    ----------
    J : (m, n) array_like

    Returns
    -------
    (n, d) ndarray

    Examples
    --------
    >>> smallest_right_singular_vectors([[1.0, 0.0, 0.0]]).shape  # a 1 x 3 J: a plane of null vectors
    (3, 2)
    """
    _, s, Vt = np.linalg.svd(np.asarray(J, dtype=float))
    values = np.zeros(Vt.shape[0])
    values[:s.size] = s
    near = values <= values.min() + SAME_SINGULAR_VALUE * values.max()
    return Vt[near].T


def _right_vector(J):
    """``Vt[-1]`` of J's SVD, a joint-space vector: any unit vector of the right singular vectors
    of J's smallest singular value, of either sign, for the machine picks one."""
    return UnitVectors.spanned_by(smallest_right_singular_vectors(J))


EXERCISE = Exercise(
    name="06_singularities",
    title="Singularities",
    tasks=(
        Task(reference=ref.jacobian_determinant, points=1, hidden=_determinant_hidden,
             public=_public_determinant,
             compare="sympy_equal", k=10, mistakes=(
            Mistake("product of the diagonal", "the determinant of a full matrix is not the product of its diagonal",
                    _diag_product),
        )),
        Task(reference=ref.singular_conditions, points=2, hidden=_conditions_hidden, public=_public_conditions,
             compare="zero_sets", k=10, expect=_conditions_expected, mistakes=(
            Mistake("missing a singular set", "factor the whole determinant: every factor that depends on q is a "
                    "singular set (the elbow has two)", _missing_set),
            Mistake("identically zero determinant", "when det J is zero for every q (two joints on one axis, say), "
                    "every configuration is singular: return [0], not an empty list", _zero_det_empty),
            Mistake("constant determinant", "a non-zero constant det J never vanishes: no configuration is "
                    "singular, so return an empty list, not [0]", _constant_det_everywhere),
        )),
        Task(reference=ref.is_singular, points=1, hidden=_is_singular_hidden, public=_public_is_singular,
             compare="bool", k=22, mistakes=(
            Mistake("singular only when exactly singular", "your function calls J singular only where it is "
                    "singular to rounding (a zero row, or a smallest singular value at the level of rounding), as an "
                    "exact test does: det(J) == 0, det(J J^T) == 0 or np.linalg.matrix_rank(J) with NumPy's default "
                    "tolerance, say. A J whose smallest singular value is below tol but far above rounding is "
                    "singular too: compare the smallest singular value with tol", _det_exact, _det_exact_as_written),
        )),
        Task(reference=ref.lost_direction, points=1,
             hidden=lambda rng, k: _numeric_hidden(rng, k, singular_only=True), public=_public_lost_direction,
             compare="unit_left_null", expect=_left_null_expected,
             mistakes=(
            Mistake("right singular vector", "the lost direction lives in task space: the last column of U, not of V",
                    _right_vector, _last_row_of_Vt),
        )),
        Task(reference=ref.manipulability, points=1, hidden=_numeric_hidden, public=_public_manipulability,
             mistakes=(
            Mistake("literal square root of det(J J^T)", "at a singularity det(J J^T) comes out as rounding error, "
                    "near 1e-16 or slightly negative, and its square root turns that into about 1e-8 (or NaN): multiply "
                    "the singular values instead", _literal_manipulability,
                    _sqrt_det_as_written),
        )),
    ),
)
