"""Singularities: numeric rank tests, lost directions, manipulability, and symbolic conditions.

Independence: numeric Jacobians are *built* with known singular values (J = U diag(s) V^T with
random orthogonal U, V), so rank, the lost direction (a column of U) and the manipulability
(prod s) are known before the function is called. The symbolic families have hand-derived
determinants (planar 2R: l1 l2 sin q2; elbow: -l2 l3 sin q3 (l2 cos q2 + l3 cos(q2 + q3))), and the
conditions returned by singular_conditions are judged by evaluating them numerically against
det J computed with NumPy, at random points, on the known singular sets, and at their own zeros
found by bisection.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from refcheck_helpers import PI
from reference import is_singular, jacobian_determinant, lost_direction, manipulability, singular_conditions


def orthogonal(rng, k: int) -> np.ndarray:
    Q, R = np.linalg.qr(rng.standard_normal((k, k)))
    return Q * np.sign(np.diag(R))


def built(rng, m: int, n: int, s) -> tuple[np.ndarray, np.ndarray]:
    """J (m x n) with singular values s (length min(m, n)); also returns U."""
    U, V = orthogonal(rng, m), orthogonal(rng, n)
    S = np.zeros((m, n))
    S[: len(s), : len(s)] = np.diag(s)
    return U @ S @ V.T, U


SHAPES = [(2, 2), (3, 3), (6, 6), (2, 3), (3, 5), (6, 7), (4, 6)]


# --- is_singular ----------------------------------------------------------------------------


@pytest.mark.parametrize("m, n", SHAPES)
def test_is_singular_on_built_jacobians(m, n):
    rng = np.random.default_rng(m * 10 + n)
    for _ in range(5):
        good = rng.uniform(0.5, 2.0, m)
        J, _ = built(rng, m, n, good)
        assert is_singular(J) is False
        bad = good.copy()
        bad[rng.integers(0, m)] = 0.0
        J, _ = built(rng, m, n, bad)
        assert is_singular(J) is True


def test_is_singular_hand_derived():
    assert is_singular([[1.0, 2.0], [2.0, 4.0]]) is True
    assert is_singular(np.eye(3)) is False
    assert is_singular([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]) is True  # a wide J with a zero row


def test_is_singular_respects_tol():
    rng = np.random.default_rng(3)
    J, _ = built(rng, 3, 4, [1.0, 0.7, 1e-6])
    assert is_singular(J) is False  # default 1e-9
    assert is_singular(J, tol=1e-5) is True
    assert is_singular(J, tol=1e-7) is False
    assert is_singular(J, 1e-5) is True  # positional too


def test_is_singular_is_scale_aware_not_det_based():
    """A tiny but well-conditioned J (det 1e-18) is not singular; the rule is on singular values."""
    assert is_singular(1e-6 * np.eye(3)) is False


# --- lost_direction -------------------------------------------------------------------------


@pytest.mark.parametrize("m, n", SHAPES)
def test_lost_direction_is_a_unit_left_null_vector(m, n):
    rng = np.random.default_rng(100 + m * 10 + n)
    for _ in range(5):
        s = rng.uniform(0.5, 2.0, m)
        k = int(rng.integers(0, m))
        s[k] = 0.0
        J, U = built(rng, m, n, s)
        u = lost_direction(J)
        assert u.shape == (m,) and u.dtype == np.float64
        assert np.linalg.norm(u) == pytest.approx(1.0, abs=1e-12)
        assert np.linalg.norm(J.T @ u) < 1e-9
        assert abs(u @ U[:, k]) == pytest.approx(1.0, abs=1e-9)  # the one lost direction, either sign


def test_lost_direction_hand_derived_planar_2r_stretched():
    """Planar 2R stretched out along x (q2 = 0): it cannot move along x."""
    l1, l2, q1 = 0.7, 0.6, 0.0
    J = [[-(l1 + l2) * math.sin(q1), -l2 * math.sin(q1)], [(l1 + l2) * math.cos(q1), l2 * math.cos(q1)]]
    u = lost_direction(J)
    np.testing.assert_allclose(np.abs(u), [1.0, 0.0], atol=1e-12)


def test_lost_direction_rejects_tall_jacobian():
    with pytest.raises(ValueError, match="J"):
        lost_direction(np.zeros((3, 2)))


# --- manipulability -------------------------------------------------------------------------


@pytest.mark.parametrize("m, n", SHAPES)
def test_manipulability_equals_sqrt_det_on_regular_jacobians(m, n):
    rng = np.random.default_rng(200 + m * 10 + n)
    for _ in range(5):
        s = rng.uniform(0.5, 2.0, m)
        J, _ = built(rng, m, n, s)
        w = manipulability(J)
        assert isinstance(w, float | np.floating)
        assert w == pytest.approx(math.sqrt(np.linalg.det(J @ J.T)), rel=1e-9)
        assert w == pytest.approx(float(np.prod(s)), rel=1e-9)


def test_manipulability_hand_derived_planar_2r():
    """For the planar 2R, sqrt(det(J J^T)) = |det J| = l1 l2 |sin q2|."""
    l1, l2 = 0.7, 0.4
    for q1, q2 in [(0.3, 1.1), (-2.0, -0.4), (1.0, 2.9)]:
        J = [[-l1 * math.sin(q1) - l2 * math.sin(q1 + q2), -l2 * math.sin(q1 + q2)],
             [l1 * math.cos(q1) + l2 * math.cos(q1 + q2), l2 * math.cos(q1 + q2)]]
        assert manipulability(J) == pytest.approx(l1 * l2 * abs(math.sin(q2)), rel=1e-12)


@pytest.mark.parametrize("m, n", SHAPES)
def test_manipulability_is_zero_not_nan_when_singular(m, n):
    rng = np.random.default_rng(300 + m * 10 + n)
    for _ in range(5):
        s = rng.uniform(0.5, 2.0, m)
        s[rng.integers(0, m)] = 0.0
        J, _ = built(rng, m, n, s)
        w = manipulability(J)
        assert math.isfinite(w) and abs(w) < 1e-8


def test_manipulability_where_literal_det_is_negative():
    """Rank-deficient 3x5 matrices for which det(J J^T) comes out negative in floating point:
    sqrt of it would be NaN; manipulability must still be a finite ~0."""
    rng = np.random.default_rng(400)
    found = 0
    for _ in range(2000):
        J, _ = built(rng, 3, 5, [rng.uniform(0.5, 2), rng.uniform(0.5, 2), 0.0])
        if np.linalg.det(J @ J.T) < 0:
            found += 1
            w = manipulability(J)
            assert math.isfinite(w) and abs(w) < 1e-8
            if found == 20:
                break
    assert found >= 5, "the search should find rank-deficient 3x5 J with det(J J^T) < 0"
    # and a singular planar 2R (q2 = pi)
    J = [[-0.7 * math.sin(0.3) + 0.4 * math.sin(0.3), 0.4 * math.sin(0.3)],
         [0.7 * math.cos(0.3) - 0.4 * math.cos(0.3), -0.4 * math.cos(0.3)]]
    w = manipulability(J)
    assert math.isfinite(w) and abs(w) < 1e-8


def test_manipulability_rejects_tall_jacobian():
    with pytest.raises(ValueError, match="J"):
        manipulability(np.ones((6, 5)))


# --- symbolic: determinants and singular conditions ------------------------------------------

q1, q2, q3, q4 = sp.symbols("q1 q2 q3 q4")
c, s = sp.cos, sp.sin


def planar_2r(l1, l2):
    return sp.Matrix([[-l1 * s(q1) - l2 * s(q1 + q2), -l2 * s(q1 + q2)],
                      [l1 * c(q1) + l2 * c(q1 + q2), l2 * c(q1 + q2)]])


def elbow(l1, l2, l3):
    """Position Jacobian (rows vx, vy, vz) of p = [c1 A, s1 A, l1 + l2 s2 + l3 s23], A = l2 c2 + l3 c23."""
    A = l2 * c(q2) + l3 * c(q2 + q3)
    p = sp.Matrix([c(q1) * A, s(q1) * A, l1 + l2 * s(q2) + l3 * s(q2 + q3)])
    return p.jacobian([q1, q2, q3])


R = sp.Rational
PLANAR_LENGTHS = [(R(7, 10), R(3, 5)), (R(1, 2), R(1, 2)), (R(5, 4), R(1, 3))]
ELBOW_LENGTHS = [(R(1, 2), R(2, 5), R(3, 10)), (R(3, 10), R(1, 2), R(1, 2))]


@pytest.mark.parametrize("l1, l2", PLANAR_LENGTHS)
def test_jacobian_determinant_planar_2r(l1, l2):
    det = jacobian_determinant(planar_2r(l1, l2))
    assert sp.simplify(det - l1 * l2 * s(q2)) == 0


@pytest.mark.parametrize("lengths", ELBOW_LENGTHS)
def test_jacobian_determinant_elbow(lengths):
    l1, l2, l3 = lengths
    det = jacobian_determinant(elbow(l1, l2, l3))
    expected = -l2 * l3 * s(q3) * (l2 * c(q2) + l3 * c(q2 + q3))
    f = sp.lambdify([q1, q2, q3], det - expected)
    rng = np.random.default_rng(1)
    for qv in rng.uniform(-PI, PI, (10, 3)):
        assert abs(f(*qv)) < 1e-12


def test_jacobian_determinant_rejects_non_square():
    with pytest.raises(ValueError):
        jacobian_determinant(sp.Matrix([[q1, q2, 0], [0, 1, q1]]))


def numeric_det(J, qs):
    f = sp.lambdify(qs, J, "numpy")
    return lambda *qv: float(np.linalg.det(np.array(f(*qv), dtype=float)))


def sign_change_roots(f, grid):
    """Zeros of a scalar f on a grid: exact grid zeros, and sign changes refined by bisection."""
    vals = [f(t) for t in grid]
    roots = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if fa == 0:
            roots.append(a)
        elif fa * fb < 0:
            lo, hi, flo = a, b, fa
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                fm = f(mid)
                if (fm < 0) == (flo < 0):
                    lo, flo = mid, fm
                else:
                    hi = mid
            roots.append(0.5 * (lo + hi))
    return roots


def check_conditions(J, qs, singular_points, rng, scan_axes):
    """The zero set of singular_conditions(J, qs) must equal {det J = 0}.

    * at random q, det J != 0 and every returned expression is nonzero;
    * at points of every known singular set, some returned expression is zero (nothing missed);
    * along lines in q (each axis in ``scan_axes`` from a random base point), every sign change of
      every returned expression is bisected and det J is zero there (nothing added).
    """
    conds = singular_conditions(J, qs)
    assert isinstance(conds, list) and conds, "expected a non-empty list of expressions"
    for expr in conds:
        assert sp.sympify(expr).free_symbols <= set(qs), f"{expr} depends on more than q"
    fs = [sp.lambdify(qs, expr, "math") for expr in conds]
    det = numeric_det(J, qs)

    for qv in rng.uniform(-PI, PI, (20, len(qs))):
        if abs(det(*qv)) > 1e-6:
            assert all(abs(f(*qv)) > 1e-9 for f in fs), f"a condition vanishes at regular q = {qv}"

    for qv in singular_points:
        assert abs(det(*qv)) < 1e-9, "test bug: the point should be singular"
        assert min(abs(f(*qv)) for f in fs) < 1e-12, f"no condition vanishes at singular q = {qv}"

    zeros_found = 0
    grid = np.linspace(-PI - 0.05, PI + 0.05, 400)
    for axis in scan_axes:
        base = rng.uniform(-PI, PI, len(qs))

        def at(t):
            qv = base.copy()
            qv[axis] = t
            return qv

        for f in fs:
            for root in sign_change_roots(lambda t: f(*at(t)), grid):
                assert abs(det(*at(root))) < 1e-9, f"{conds} vanish at q = {at(root)}, where det J != 0"
                zeros_found += 1
    return conds, zeros_found


@pytest.mark.parametrize("l1, l2", PLANAR_LENGTHS)
def test_singular_conditions_planar_2r(l1, l2):
    rng = np.random.default_rng(11)
    J = planar_2r(l1, l2)
    q1v = rng.uniform(-PI, PI, 4)
    points = [(a, b) for a in q1v for b in (0.0, PI, -PI)]
    _, zeros = check_conditions(J, [q1, q2], points, rng, scan_axes=[1, 1, 0])
    assert zeros >= 4  # q2 = -pi, 0, pi on both q2 scans


@pytest.mark.parametrize("lengths", ELBOW_LENGTHS)
def test_singular_conditions_elbow(lengths):
    l1, l2, l3 = (float(x) for x in lengths)
    rng = np.random.default_rng(12)
    J = elbow(*lengths)
    points = []
    for _ in range(4):
        a, b, t = rng.uniform(-PI, PI, 3)
        points += [(a, b, 0.0), (a, b, PI)]  # sin q3 = 0: stretched out or folded back
        # l2 cos q2 + l3 cos(q2 + q3) = 0: the wrist centre on the axis of joint 1
        # (write it as C cos(q2 + phi) = 0 with C cos phi = l2 + l3 cos q3, C sin phi = l3 sin q3)
        phi = math.atan2(l3 * math.sin(t), l2 + l3 * math.cos(t))
        if math.hypot(l2 + l3 * math.cos(t), l3 * math.sin(t)) > 1e-3:
            points.append((a, PI / 2 - phi, t))
    _, zeros = check_conditions(J, [q1, q2, q3], points, rng, scan_axes=[1, 2, 2, 1])
    assert zeros >= 4


def test_singular_conditions_other_families():
    """Planar 3R (vx, vy, wz), SCARA (vx, vy, vz, wz) and the ZYZ spherical wrist all lose rank
    exactly where sin q2 = 0."""
    rng = np.random.default_rng(13)
    l1, l2, l3 = R(2, 3), R(1, 2), R(1, 3)
    x = l1 * c(q1) + l2 * c(q1 + q2) + l3 * c(q1 + q2 + q3)
    y = l1 * s(q1) + l2 * s(q1 + q2) + l3 * s(q1 + q2 + q3)
    planar_3r = sp.Matrix([x, y, q1 + q2 + q3]).jacobian([q1, q2, q3])
    scara = sp.Matrix([[-l1 * s(q1) - l2 * s(q1 + q2), -l2 * s(q1 + q2), 0, 0],
                       [l1 * c(q1) + l2 * c(q1 + q2), l2 * c(q1 + q2), 0, 0],
                       [0, 0, -1, 0],
                       [1, 1, 0, 1]])
    wrist = sp.Matrix([[0, -s(q1), c(q1) * s(q2)], [0, c(q1), s(q1) * s(q2)], [1, 0, c(q2)]])
    for J, qs in [(planar_3r, [q1, q2, q3]), (scara, [q1, q2, q3, q4]), (wrist, [q1, q2, q3])]:
        base = rng.uniform(-PI, PI, (3, len(qs)))
        points = []
        for b in base:
            for v in (0.0, PI):
                p = b.copy()
                p[1] = v
                points.append(tuple(p))
        check_conditions(J, qs, points, rng, scan_axes=[1])


def test_singular_conditions_never_singular_and_always_singular():
    """det = 2 (constant): no conditions; det = 0 identically: [0] (zero everywhere)."""
    assert singular_conditions(sp.Matrix([[2, q1], [0, 1]]), [q1]) == []
    conds = singular_conditions(sp.Matrix([[s(q1), c(q1)], [2 * s(q1), 2 * c(q1)]]), [q1])
    assert len(conds) >= 1 and any(sp.simplify(e) == 0 for e in conds)
