"""Notebook 03 declared: the Jacobian by differentiation, and with the p_in trick."""

from __future__ import annotations

import numpy as np
import sympy as sp

import reference as ref

from .common import robot_task_cases
from .spec import Case, Exercise, Mistake, Task
from .symbolic import symbolic_robot_position

PLANAR_2R = [[0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]
SCARA = [[0.0, 0.0, 0.4, 0.0], [0.0, 0.35, 0.0, 0.0], [np.pi, 0.3, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
#: A 3-D arm for the public cases: mixed joints, a twist that is not a multiple of pi/2, non-zero
#: a, d and offsets on every row (fixed numbers; the hidden robots are drawn at random).
ARM_RPRR = [[0.0, 0.0, 0.3, 0.4], [-np.pi / 2, 0.2, 0.1, 0.0], [0.6, 0.5, -0.15, -0.3], [np.pi / 2, 0.1, 0.25, 0.2]]


#: The kinds of case of ``jacobian_by_differentiation``, the first ones first when k is short: a
#: plain expression (the rule is the rule) and robot positions, with link lengths as numbers or
#: as symbols (constants, not joints: no column of their own).
DIFFERENTIATION_KINDS = ("plain", "robot-2-symbolic", "robot-3", "robot-2", "robot-3-symbolic", "plain-symbolic")


def _differentiation_hidden(rng, k):
    """q always comes in a shuffled order (never sorted): the columns follow the order given."""
    plan = [DIFFERENTIATION_KINDS[j % len(DIFFERENTIATION_KINDS)] for j in range(k)]
    out = []
    for i in rng.permutation(k):
        kind = plan[i]
        symbolic = kind.endswith("-symbolic")
        if kind.startswith("plain"):
            q = list(sp.symbols("q1:3"))
            c = [sp.Rational(int(rng.integers(1, 9)), int(rng.integers(1, 5))) for _ in range(3)]
            if symbolic:
                c[2] = sp.Symbol("k", positive=True)
            x = sp.Matrix([c[0] * q[0] ** 2 * sp.sin(q[1]), sp.exp(c[1] * q[0]) * sp.cos(q[1]) + c[2] * q[1]])
            q = _shuffled(rng, q)
            out.append(Case(f"a column of two expressions in q1, q2{', k a constant' if symbolic else ''}, "
                            f"q = {q}", (x, q), shown={"x": str(list(x)), "q": str(q)}, tags=(f"kind={kind}",)))
            continue
        n = int(kind.split("-")[1])
        x, q, shown = symbolic_robot_position(rng, n, symbolic_lengths=symbolic)
        q = _shuffled(rng, q)
        names = shown["lengths"]
        lengths = (f", with {names[0]} a symbol (a constant)" if len(names) == 1 else
                   f", with {', '.join(names)} symbols (constants)") if symbolic else ""
        out.append(Case(f"position of frame {n} of a {shown['joint_types']} robot{lengths}, q = {q}", (x, q),
                        shown={**shown, "x": "the position of frame n's origin", "q": str(q)}, tags=(f"kind={kind}",)))
    return out


def _shuffled(rng, q):
    """``q`` in an order drawn from ``rng``, never the one it came in."""
    while True:
        order = rng.permutation(len(q))
        if len(q) < 2 or np.any(order != np.arange(len(q))):
            return [q[int(i)] for i in order]


def _public_differentiation():
    q1, q2, q3 = sp.symbols("q1 q2 q3")
    l1, l2 = sp.symbols("l1 l2", positive=True)
    x = sp.Matrix([sp.cos(q1) + sp.Rational(4, 5) * sp.cos(q1 + q2), sp.sin(q1) + sp.Rational(4, 5) * sp.sin(q1 + q2)])
    x_lengths = sp.Matrix([l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2), l1 * sp.sin(q1) + l2 * sp.sin(q1 + q2)])
    polar = sp.Matrix([q3 * sp.cos(q1) * sp.cos(q2), q3 * sp.sin(q1) * sp.cos(q2), sp.Rational(1, 2) + q3 * sp.sin(q2)])
    return [
        Case("planar 2R tip (l1 = 1, l2 = 0.8)", (x, [q1, q2])),
        Case("x = [q1**2 * q2]", (sp.Matrix([q1**2 * q2]), [q1, q2])),
        Case("planar 2R tip with the link lengths l1, l2 as symbols (constants, not joints)", (x_lengths, [q1, q2])),
        Case("a polar R-R-P arm's tip, q given in the order [q3, q1, q2] (not sorted)", (polar, [q3, q1, q2])),
    ]


def _public_robot(with_tool=False):
    cases = [
        Case("planar 2R at q = 0", (PLANAR_2R, "RR", [0.0, 0.0])),
        Case("planar 2R at q = [0.3, 0.5]", (PLANAR_2R, "RR", [0.3, 0.5])),
        Case("SCARA (RRPR)", (SCARA, "RRPR", [0.2, -0.4, 0.1, 0.3])),
        Case("a 3-D RPRR arm with twisted links and offsets, dh and q as ndarrays",
             (np.array(ARM_RPRR), "RPRR", np.array([0.5, 0.2, -0.7, 1.1]))),
    ]
    return cases


def _p_in_wrong(dh, joint_types, q, *, kind):
    T = ref.fk_all(dh, joint_types, q)
    p = T[:, :3, 3]
    if kind == "p_0i":
        return p
    if kind == "reversed":
        return p - p[-1]
    # from the previous frame's origin (frame i-1)
    prev = np.vstack([np.zeros(3), p[:-1]])
    return p[-1] - prev


def _jacobian_wrong(dh, joint_types, q, *, kind):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    T = ref.fk_all(dh, joint_types, q)
    p = T[:, :3, 3]
    z = T[:, :3, 2]
    p_in = p[-1] - p
    if kind == "z_prev":
        z = np.vstack([[0.0, 0.0, 1.0], z[:-1]])
    if kind == "p_0i":
        p_in = p
    J = np.zeros((6, len(joint_types)))
    for i, t in enumerate(joint_types):
        if t == "R":
            J[:3, i] = np.cross(p_in[i], z[i]) if kind == "cross_reversed" else np.cross(z[i], p_in[i])
            J[3:, i] = z[i]
        elif kind != "no_prismatic":
            J[:3, i] = z[i]
    if kind == "omega_first":
        J = np.vstack([J[3:], J[:3]])
    return J


EXERCISE = Exercise(
    name="03_explicit_jacobian",
    title="The explicit Jacobian and the p_in trick",
    tasks=(
        Task(reference=ref.jacobian_by_differentiation, points=1, hidden=_differentiation_hidden,
             public=_public_differentiation, compare="sympy_equal", k=8, mistakes=(
            Mistake("transposed", "row r of the Jacobian belongs to x[r], column c to q[c]: yours is transposed",
                    lambda x, q: sp.Matrix(x).jacobian(list(q)).T),
            Mistake("columns in sorted order", "column c belongs to q[c], in the order q is given (it need not be "
                    "sorted): do not sort the symbols", lambda x, q: sp.Matrix(x).jacobian(sorted(q, key=str))),
        )),
        Task(reference=ref.p_in_vectors, points=1, hidden=lambda rng, k: robot_task_cases(rng, k),
             public=_public_robot, mistakes=(
            Mistake("p_0i used for p_in", "p_in runs from joint i's origin to frame n's origin: x_p - p_0i, not p_0i",
                    lambda *a: _p_in_wrong(*a, kind="p_0i")),
            Mistake("p_in reversed", "p_in points from joint i to the tip: x_p - p_0i, not p_0i - x_p",
                    lambda *a: _p_in_wrong(*a, kind="reversed")),
            Mistake("p_in from frame i-1's origin", "p_in starts at joint i, which in the modified convention sits "
                    "at frame i's origin p_0i, not at frame i-1's", lambda *a: _p_in_wrong(*a, kind="prev")),
        )),
        Task(reference=ref.basic_jacobian, points=2, hidden=lambda rng, k: robot_task_cases(rng, k),
             public=_public_robot, mistakes=(
            Mistake("[w; v] order", "rows are [v; w]: the linear velocity comes first", lambda *a: _jacobian_wrong(*a, kind="omega_first")),
            Mistake("p_0i used for p_in", "use p_in = x_p - p_0i, from joint i to the tip", lambda *a: _jacobian_wrong(*a, kind="p_0i")),
            Mistake("z_{i-1} for z_i", "in the modified DH convention joint i moves about z_i, the z axis of frame i "
                    "(T_0i[:3, 2]), not of frame i-1", lambda *a: _jacobian_wrong(*a, kind="z_prev")),
            Mistake("cross product reversed", "a revolute column is z_i x p_in, not p_in x z_i", lambda *a: _jacobian_wrong(*a, kind="cross_reversed")),
            Mistake("missing prismatic term", "a prismatic joint's column is [z_i; 0]", lambda *a: _jacobian_wrong(*a, kind="no_prismatic")),
        )),
    ),
)
