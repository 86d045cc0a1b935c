"""Symbolic forward kinematics, for the hidden cases of ``jacobian_by_differentiation``."""

from __future__ import annotations

import numpy as np
import sympy as sp

EXACT_ALPHAS = (sp.Integer(0), sp.pi / 2, -sp.pi / 2)


def dh_transform(alpha, a, d, theta) -> sp.Matrix:
    """``RotX(alpha) TransX(a) RotZ(theta) TransZ(d)`` as a SymPy matrix."""
    ca, sa, ct, st = sp.cos(alpha), sp.sin(alpha), sp.cos(theta), sp.sin(theta)
    return sp.Matrix([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])


def symbolic_robot_position(rng: np.random.Generator, n: int) -> tuple[sp.Matrix, list[sp.Symbol], dict]:
    """A random ``n``-joint robot with exact parameters; the position of frame n's origin in q.

    Returns ``(x, q, shown)``: ``x`` a ``(3, 1)`` Matrix in the symbols ``q1..qn``.
    """
    q = list(sp.symbols(f"q1:{n + 1}"))
    types = "".join(rng.choice(["R", "P"], size=n, p=[0.7, 0.3]))
    T = sp.eye(4)
    rows = []
    for i, kind in enumerate(types):
        alpha = EXACT_ALPHAS[int(rng.integers(3))]
        a = sp.Rational(int(rng.integers(0, 11)), 10)
        d = sp.Rational(int(rng.integers(-5, 6)), 10)
        theta = sp.Integer(0)
        rows.append([str(alpha), str(a), str(d), str(theta)])
        if kind == "R":
            T = T * dh_transform(alpha, a, d, theta + q[i])
        else:
            T = T * dh_transform(alpha, a, d + q[i], theta)
    x = sp.Matrix(T[:3, 3])
    return x, q, {"dh": rows, "joint_types": types}
