"""Notebook 03: the Jacobian by differentiation, and column by column with the p_in trick."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from .conventions import DHTable, FloatArray, Jacobian, as_chain
from .robot import fk_all

__all__ = ["jacobian_by_differentiation", "p_in_vectors", "basic_jacobian"]


def jacobian_by_differentiation(x: sp.Matrix, q: Sequence[sp.Symbol]) -> sp.Matrix:
    """``dx/dq``: entry ``(r, c)`` is the derivative of ``x[r]`` with respect to ``q[c]``.

    Parameters
    ----------
    x : sympy.Matrix, (m, 1)
        A column of expressions in the symbols ``q`` (other symbols are constants).
    q : list of sympy.Symbol, length n

    Returns
    -------
    sympy.Matrix, (m, n)

    Examples
    --------
    >>> q1, q2 = sp.symbols("q1 q2")
    >>> x = sp.Matrix([sp.cos(q1) + sp.cos(q1 + q2), sp.sin(q1) + sp.sin(q1 + q2)])
    >>> jacobian_by_differentiation(x, [q1, q2])
    Matrix([
    [-sin(q1) - sin(q1 + q2), -sin(q1 + q2)],
    [ cos(q1) + cos(q1 + q2),  cos(q1 + q2)]])
    """
    x = sp.Matrix(x)
    if x.shape[1] != 1:
        if x.shape[0] == 1:
            x = x.T
        else:
            raise ValueError(f"x: expected a column Matrix, got shape {x.shape}")
    q = list(q)
    if not all(isinstance(s, sp.Symbol) for s in q):
        raise ValueError(f"q: expected a list of SymPy symbols, got {q!r}")
    # left as differentiation gives them: any equal form is right, and simplifying (trigsimp
    # changes little more than where the minus signs go) would cost eight times the derivative
    return x.jacobian(q)


def p_in_vectors(dh: DHTable, joint_types: str, q: FloatArray) -> FloatArray:
    """From each joint's origin to frame n's origin: row ``i - 1`` is ``p_in = x_p - p_0i``, in frame 0.

    Parameters
    ----------
    dh : (n, 4) array_like
        Modified DH rows ``[alpha_{i-1}, a_{i-1}, d_i, theta_i]``.
    joint_types : str
        ``n`` letters, ``'R'`` or ``'P'``.
    q : (n,) array_like

    Returns
    -------
    (n, 3) ndarray
        The last row is always zero: frame n's origin seen from itself.

    Examples
    --------
    >>> p_in_vectors([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0, 0])
    array([[1., 0., 0.],
           [0., 0., 0.]])
    """
    T = fk_all(dh, joint_types, q)
    p_0i = T[:, :3, 3]
    x_p = p_0i[-1]
    return x_p - p_0i


def basic_jacobian(dh: DHTable, joint_types: str, q: FloatArray) -> Jacobian:
    """The basic Jacobian ``J0``: ``[v; w]`` of frame n's origin, in frame 0, shape ``(6, n)``.

    Column i is built from joint i's axis ``z_i`` (the z axis of frame i, in frame 0) and
    ``p_in`` (from joint i's origin to frame n's origin)::

        revolute:   [z_i x p_in; z_i]
        prismatic:  [z_i;        0  ]

    Rows are linear velocity first, then angular: ``[v; w]``. (Lynch and Park's space and body
    Jacobians stack ``[w; v]`` and refer to other points; they are not this matrix.)

    Parameters
    ----------
    dh : (n, 4) array_like
        Modified DH rows ``[alpha_{i-1}, a_{i-1}, d_i, theta_i]``.
    joint_types : str
        ``n`` letters, ``'R'`` or ``'P'``.
    q : (n,) array_like

    Returns
    -------
    (6, n) ndarray

    Examples
    --------
    >>> basic_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0.0, 0.0])[:, 0]
    array([0., 1., 0., 0., 0., 1.])
    """
    dh, joint_types, q = as_chain(dh, joint_types, q)
    T = fk_all(dh, joint_types, q)
    z = T[:, :3, 2]
    p_in = p_in_vectors(dh, joint_types, q)
    J = np.zeros((6, len(q)))
    for i, kind in enumerate(joint_types):
        if kind == "R":
            J[:3, i] = np.cross(z[i], p_in[i])
            J[3:, i] = z[i]
        else:
            J[:3, i] = z[i]
    return J
