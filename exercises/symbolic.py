"""Symbolic forward kinematics, for the hidden cases of ``jacobian_by_differentiation``."""

from __future__ import annotations

import numpy as np
import sympy as sp

EXACT_ALPHAS = (sp.Integer(0), sp.pi / 2, -sp.pi / 2)


def dh_transform(alpha, a, d, theta) -> sp.Matrix:
    """``RotX(alpha) TransX(a) RotZ(theta) TransZ(d)`` as a SymPy matrix."""
    ca, sa, ct, st = sp.cos(alpha), sp.sin(alpha), sp.cos(theta), sp.sin(theta)
    return sp.Matrix([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])


def symbolic_robot_position(rng: np.random.Generator, n: int, *, symbolic_lengths: bool = False
                            ) -> tuple[sp.Matrix, list[sp.Symbol], dict]:
    """A random ``n``-joint robot with exact parameters; the position of frame n's origin in q.

    With ``symbolic_lengths`` each non-zero ``a_{i-1}`` and ``d_i`` is a SymPy symbol (``a1``,
    ``d2``, ...; a constant, not a joint) half of the time, and at least one of them always is.

    Returns ``(x, q, shown)``: ``x`` a ``(3, 1)`` Matrix in the symbols ``q1..qn`` (and the
    lengths' symbols), ``shown["lengths"]`` the names of those symbols.
    """
    q = list(sp.symbols(f"q1:{n + 1}"))
    types = "".join(rng.choice(["R", "P"], size=n, p=[0.7, 0.3]))
    params = []
    for i in range(n):
        alpha = EXACT_ALPHAS[int(rng.integers(3))]
        a = sp.Rational(int(rng.integers(0, 11)), 10)
        d = sp.Rational(int(rng.integers(-5, 6)), 10)
        params.append([alpha, a, d, sp.Integer(0)])
    lengths = []
    if symbolic_lengths:
        slots = [(i, c) for i in range(n) for c in (1, 2)]
        chosen = [s for s in slots if params[s[0]][s[1]] != 0 and rng.random() < 0.5]
        if not chosen:
            chosen = [slots[int(rng.integers(len(slots)))]]
        for i, c in sorted(chosen):
            # a_{i-1} sits on row i (1-based), d_i too: the names a0.., d1.. follow the DH table
            name = f"a{i}" if c == 1 else f"d{i + 1}"
            params[i][c] = sp.Symbol(name, positive=True) if c == 1 else sp.Symbol(name, real=True)
            lengths.append(name)
    T = sp.eye(4)
    rows = []
    for i, (kind, (alpha, a, d, theta)) in enumerate(zip(types, params)):
        rows.append([str(alpha), str(a), str(d), str(theta)])
        if kind == "R":
            T = T * dh_transform(alpha, a, d, theta + q[i])
        else:
            T = T * dh_transform(alpha, a, d + q[i], theta)
    x = sp.Matrix(T[:3, 3])
    return x, q, {"dh": rows, "joint_types": types, "lengths": lengths}
