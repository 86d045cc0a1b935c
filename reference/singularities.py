"""Notebook 06: where a Jacobian loses rank, which direction it loses, and how far from it we are."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp
from sympy.simplify.fu import TR10i

from .conventions import SINGULAR_TOL, FloatArray, as_jacobian

__all__ = ["jacobian_determinant", "singular_conditions", "is_singular", "lost_direction", "manipulability"]


def jacobian_determinant(J: sp.Matrix) -> sp.Expr:
    """The determinant of a square symbolic Jacobian, simplified.

    Examples
    --------
    >>> q1, q2 = sp.symbols("q1 q2")
    >>> J = sp.Matrix([[-sp.sin(q1) - sp.sin(q1 + q2), -sp.sin(q1 + q2)],
    ...                [sp.cos(q1) + sp.cos(q1 + q2), sp.cos(q1 + q2)]])
    >>> jacobian_determinant(J)
    sin(q2)
    """
    constant, factors = _determinant_factors(J)
    return constant * sp.Mul(*[factor**power for factor, power in factors])


def singular_conditions(J: sp.Matrix, q: Sequence[sp.Symbol]) -> list[sp.Expr]:
    """Expressions in ``q`` whose zero sets together are exactly where ``det J = 0``.

    The determinant is factored; each factor that depends on ``q`` is one condition (constant
    factors, such as link lengths, are dropped, and so are repeats), the simplest first.

    Parameters
    ----------
    J : sympy.Matrix, (n, n)
        Entries depend on the symbols ``q`` alone; link lengths are numbers.
    q : list of sympy.Symbol

    Returns
    -------
    list of sympy.Expr
        Empty when ``det J`` never vanishes; ``[0]`` when it vanishes everywhere.

    Examples
    --------
    >>> q1, q2 = sp.symbols("q1 q2")
    >>> J = sp.Matrix([[-2 * sp.sin(q1) - sp.sin(q1 + q2), -sp.sin(q1 + q2)],
    ...                [2 * sp.cos(q1) + sp.cos(q1 + q2), sp.cos(q1 + q2)]])
    >>> singular_conditions(J, [q1, q2])
    [sin(q2)]
    """
    q = list(q)
    constant, factors = _determinant_factors(J)
    if constant == 0:
        return [sp.Integer(0)]
    conditions: list[sp.Expr] = []
    for factor, _power in factors:
        if not factor.free_symbols & set(q):
            continue
        # the same set written twice (sin(q1 + q2) and sin(q1)cos(q2) + cos(q1)sin(q2), say) is one set
        if not any(sp.expand_trig(factor - c) == 0 or sp.expand_trig(factor + c) == 0 for c in conditions):
            conditions.append(factor)
    return sorted(conditions, key=lambda c: (sp.count_ops(c), sp.default_sort_key(c)))  # simplest first


def _determinant_factors(J) -> tuple[sp.Expr, list[tuple[sp.Expr, int]]]:
    """``det J`` as a constant and a list of ``(factor, power)``, each factor in ``q`` folded back.

    With the sines and cosines of sums expanded, ``det J`` is a polynomial in the sines and
    cosines of single joints, whose factors are the common factors ``simplify()`` would find, in
    a fraction of its time. A factor that is a number once ``sin^2 = 1 - cos^2`` (the
    ``sin(q1)**2 + cos(q1)**2`` a rotation leaves behind) joins the constant; the others have
    their products of sines and cosines folded back into sines and cosines of sums (``TR10i``,
    the one step of ``trigsimp()`` they need).
    """
    J = sp.Matrix(J)
    if not J.is_square:
        raise ValueError(f"J: expected a square Matrix, got shape {J.shape}")
    det = sp.expand_trig(J.det())
    if not det.free_symbols:
        return det, []
    try:
        constant, polys = sp.Poly(det).factor_list()  # a Poly skips factor()'s rational-function work
        factors = [(f.as_expr(), power) for f, power in polys]
    except sp.polys.polyerrors.BasePolynomialError:
        constant, factors = sp.factor_list(det)
    kept = []
    for factor, power in factors:
        pythagorean = sp.expand(factor.subs({s**2: 1 - sp.cos(*s.args) ** 2 for s in factor.atoms(sp.sin)}))
        if pythagorean.is_number:
            constant *= pythagorean**power
            continue
        if factor.could_extract_minus_sign():  # -sin(q3) is written sin(q3), its sign in the constant
            factor, constant = -factor, constant * (-1) ** power
        kept.append((TR10i(factor), power))
    return constant, kept


def is_singular(J: FloatArray, tol: float = SINGULAR_TOL) -> bool:
    """``True`` when the smallest of the ``min(m, n)`` singular values of ``J`` is below ``tol``.

    Judge rank from singular values, not from the determinant: a determinant scales with the
    units and the size of the robot, and at an exact singularity comes out as about 1e-17.

    Examples
    --------
    >>> is_singular([[1.0, 2.0], [2.0, 4.0]]), is_singular(np.eye(2))
    (True, False)
    """
    J = as_jacobian(J, "J", rows=None)
    return bool(np.linalg.svd(J, compute_uv=False)[-1] < tol)


def lost_direction(J: FloatArray) -> FloatArray:
    """A unit task-space direction ``u`` that a singular ``(m, n)`` ``J`` (``m <= n``) cannot produce.

    ``u`` is the left singular vector of the smallest singular value, so ``J.T @ u`` is (nearly)
    zero: no joint velocity moves the task along ``u``. Its sign is fixed so that its largest
    entry is positive; ``-u`` is as good an answer.

    Examples
    --------
    >>> lost_direction([[1.0, 1.0], [0.0, 0.0]])
    array([0., 1.])
    """
    J = _wide(J, "lost_direction")
    U, _, _ = np.linalg.svd(J)
    u = U[:, -1]
    if u[np.argmax(np.abs(u))] < 0:
        u = -u
    return u + 0.0  # no negative zeros


def manipulability(J: FloatArray) -> float:
    """Yoshikawa's manipulability ``sqrt(det(J J^T))`` of an ``(m, n)`` ``J`` with ``m <= n``.

    Computed as the product of the ``m`` singular values, which is the same number but stays
    0 (not NaN) at an exact singularity, where ``det(J J^T)`` can come out slightly negative.

    Examples
    --------
    >>> manipulability([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0]])
    6.0
    """
    J = _wide(J, "manipulability")
    return float(np.prod(np.linalg.svd(J, compute_uv=False)))


def _wide(J, what: str) -> FloatArray:
    J = as_jacobian(J, "J", rows=None)
    m, n = J.shape
    if m > n:
        raise ValueError(f"J: {what} needs m <= n (no more task rows than joints), got shape {J.shape}")
    return J
