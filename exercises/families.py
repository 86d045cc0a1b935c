"""The notebook 06 families: robots whose singular sets are known in closed form.

Each family gives a square symbolic Jacobian in the joint symbols ``q1..qn`` with link lengths
drawn as exact rationals (so SymPy factors its determinant exactly), the closed-form conditions
whose zero sets are exactly its singular configurations, and the same robot as a modified DH
table with a tool, whose ``tool_jacobian`` has the family's rows.

=================  ================  ============  =========================================
family             rows              joints        singular where
=================  ================  ============  =========================================
planar_2r          vx, vy            RR            sin q2 = 0
planar_3r          vx, vy, wz        RRR           sin q2 = 0
elbow_3r           vx, vy, vz        RRR           sin q3 = 0, l2 cos q2 + l3 cos(q2 + q3) = 0
scara              vx, vy, vz, wz    RRPR          sin q2 = 0
spherical_wrist    wx, wy, wz        RRR           sin q2 = 0
=================  ================  ============  =========================================
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from reference.robot import Robot

from .checks import lambdified

__all__ = ["Family", "FAMILIES", "make_family", "random_length"]

ROW_INDEX = {"vx": 0, "vy": 1, "vz": 2, "wx": 3, "wy": 4, "wz": 5}


@dataclass(frozen=True)
class Family:
    """One member of a family: its lengths fixed, its Jacobian and singular sets in closed form.

    Attributes
    ----------
    name : str
    rows : tuple of str
        Which rows of the 6 x n Jacobian (``"vx"`` .. ``"wz"``) the square Jacobian keeps.
    q : tuple of sympy.Symbol
        ``q1 .. qn``.
    lengths : dict of str to sympy.Rational
    jacobian : sympy.Matrix, (n, n)
        Entries in ``q`` alone (the lengths are numbers).
    conditions : tuple of sympy.Expr
        Closed-form expressions in ``q``; the Jacobian is singular exactly where one is zero.
    robot : Robot
        The same robot in modified DH form; ``tool_jacobian(robot, q, tool[:3, 3])`` restricted
        to ``rows`` equals ``jacobian`` (with the tool's rotation the identity).
    """

    name: str
    rows: tuple[str, ...]
    q: tuple[sp.Symbol, ...]
    lengths: dict[str, sp.Rational]
    jacobian: sp.Matrix
    conditions: tuple[sp.Expr, ...]
    robot: Robot
    _on_set: Callable[[np.random.Generator, int, np.ndarray], np.ndarray]

    @property
    def n(self) -> int:
        return len(self.q)

    @property
    def row_index(self) -> tuple[int, ...]:
        return tuple(ROW_INDEX[r] for r in self.rows)

    def jacobian_at(self, q: np.ndarray) -> np.ndarray:
        """The Jacobian evaluated at numeric ``q``, ``(n, n)`` float64."""
        return np.array(self._numeric_jacobian(*[float(x) for x in q]), dtype=np.float64)

    # lambdify prints and compiles code: once per family member, not once per configuration
    @functools.cached_property
    def _numeric_jacobian(self) -> Callable[..., list]:
        return lambdified(self.q, self.jacobian.tolist())

    @functools.cached_property
    def _numeric_conditions(self) -> list[Callable[..., float]]:
        return [lambdified(self.q, c) for c in self.conditions]

    def random_configuration(self, rng: np.random.Generator, margin: float = 0.2) -> np.ndarray:
        """A configuration away from every singular set: each condition is at least ``margin``
        (relative to the family's size) away from zero."""
        scale = float(max([1, *[abs(v) for v in self.lengths.values()]]))
        while True:
            q = rng.uniform(-math.pi, math.pi, size=self.n)
            if all(abs(f(*q)) > margin * scale for f in self._numeric_conditions):
                return q

    def singular_configuration(self, rng: np.random.Generator, which: int | None = None) -> np.ndarray:
        """A configuration on singular set number ``which`` (drawn when ``None``), exactly up to rounding."""
        which = int(rng.integers(len(self.conditions))) if which is None else which
        q = rng.uniform(-math.pi, math.pi, size=self.n)
        return self._on_set(rng, which, q)


def random_length(rng: np.random.Generator, lo: int = 3, hi: int = 20) -> sp.Rational:
    """An exact rational length ``k / 10`` with ``k`` in ``[lo, hi]``: 0.3 m to 2 m."""
    return sp.Rational(int(rng.integers(lo, hi + 1)), 10)


def _symbols(n: int) -> tuple[sp.Symbol, ...]:
    return tuple(sp.symbols(f"q1:{n + 1}", real=True))


def _tool(p: list[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _sin_zero(index: int):
    """Put joint ``index`` at 0 or pi (where ``sin q = 0``)."""

    def on_set(rng: np.random.Generator, which: int, q: np.ndarray) -> np.ndarray:
        q = q.copy()
        q[index] = float(rng.choice([0.0, math.pi]))
        return q

    return on_set


def planar_2r(rng: np.random.Generator, unit_product: bool = False) -> Family:
    """The planar 2R; with ``unit_product`` its lengths multiply to 1 (``l2 = 1 / l1``)."""
    l1 = random_length(rng)
    l2 = 1 / l1 if unit_product else random_length(rng)
    q1, q2 = q = _symbols(2)
    J = sp.Matrix(
        [
            [-l1 * sp.sin(q1) - l2 * sp.sin(q1 + q2), -l2 * sp.sin(q1 + q2)],
            [l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2), l2 * sp.cos(q1 + q2)],
        ]
    )
    robot = Robot("planar-2r", [[0, 0, 0, 0], [0, float(l1), 0, 0]], "RR", _tool([float(l2), 0, 0]))
    return Family("planar_2r", ("vx", "vy"), q, {"l1": l1, "l2": l2}, J, (sp.sin(q2),), robot, _sin_zero(1))


def planar_3r(rng: np.random.Generator) -> Family:
    l1, l2, l3 = (random_length(rng) for _ in range(3))
    q1, q2, q3 = q = _symbols(3)
    s1, s12, s123 = sp.sin(q1), sp.sin(q1 + q2), sp.sin(q1 + q2 + q3)
    c1, c12, c123 = sp.cos(q1), sp.cos(q1 + q2), sp.cos(q1 + q2 + q3)
    J = sp.Matrix(
        [
            [-l1 * s1 - l2 * s12 - l3 * s123, -l2 * s12 - l3 * s123, -l3 * s123],
            [l1 * c1 + l2 * c12 + l3 * c123, l2 * c12 + l3 * c123, l3 * c123],
            [1, 1, 1],
        ]
    )
    robot = Robot(
        "planar-3r", [[0, 0, 0, 0], [0, float(l1), 0, 0], [0, float(l2), 0, 0]], "RRR", _tool([float(l3), 0, 0])
    )
    return Family(
        "planar_3r", ("vx", "vy", "wz"), q, {"l1": l1, "l2": l2, "l3": l3}, J, (sp.sin(q2),), robot, _sin_zero(1)
    )


@functools.lru_cache(maxsize=1)
def _elbow_jacobian_in_lengths() -> tuple[sp.Matrix, tuple[sp.Symbol, ...]]:
    """The elbow arm's Jacobian with its lengths as symbols: differentiated once, and each member's
    lengths put in (the Matrix differentiating with them gives, in a twentieth of the time)."""
    l1, l2, l3 = lengths = sp.symbols("l1 l2 l3")
    q1, q2, q3 = q = _symbols(3)
    reach = l2 * sp.cos(q2) + l3 * sp.cos(q2 + q3)
    p = sp.Matrix([sp.cos(q1) * reach, sp.sin(q1) * reach, l1 + l2 * sp.sin(q2) + l3 * sp.sin(q2 + q3)])
    return p.jacobian(q), lengths


def elbow_3r(rng: np.random.Generator) -> Family:
    l1, l2, l3 = (random_length(rng) for _ in range(3))
    q1, q2, q3 = q = _symbols(3)
    reach = l2 * sp.cos(q2) + l3 * sp.cos(q2 + q3)  # distance of the wrist from axis 1
    J_lengths, symbols = _elbow_jacobian_in_lengths()
    J = J_lengths.xreplace(dict(zip(symbols, (l1, l2, l3))))
    robot = Robot(
        "elbow-3r",
        [[0, 0, float(l1), 0], [math.pi / 2, 0, 0, 0], [0, float(l2), 0, 0]],
        "RRR",
        _tool([float(l3), 0, 0]),
    )
    L2, L3 = float(l2), float(l3)

    def on_set(rng: np.random.Generator, which: int, q: np.ndarray) -> np.ndarray:
        q = q.copy()
        if which == 0:  # arm stretched out or folded back
            q[2] = float(rng.choice([0.0, math.pi]))
        else:  # wrist centre on the first joint's axis: (l2 + l3 c3) c2 - l3 s3 s2 = 0
            phi = math.atan2(L3 * math.sin(q[2]), L2 + L3 * math.cos(q[2]))
            q[1] = math.pi / 2 - phi + float(rng.choice([0.0, math.pi]))
        return q

    return Family(
        "elbow_3r", ("vx", "vy", "vz"), q, {"l1": l1, "l2": l2, "l3": l3}, J, (sp.sin(q3), reach), robot, on_set
    )


def scara(rng: np.random.Generator) -> Family:
    l1, l2 = random_length(rng), random_length(rng)
    q1, q2, q3, q4 = q = _symbols(4)
    J = sp.Matrix(
        [
            [-l1 * sp.sin(q1) - l2 * sp.sin(q1 + q2), -l2 * sp.sin(q1 + q2), 0, 0],
            [l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2), l2 * sp.cos(q1 + q2), 0, 0],
            [0, 0, 1, 0],
            [1, 1, 0, 1],
        ]
    )
    robot = Robot(
        "scara", [[0, 0, 0, 0], [0, float(l1), 0, 0], [0, float(l2), 0, 0], [0, 0, 0, 0]], "RRPR"
    )
    return Family("scara", ("vx", "vy", "vz", "wz"), q, {"l1": l1, "l2": l2}, J, (sp.sin(q2),), robot, _sin_zero(1))


def spherical_wrist(rng: np.random.Generator) -> Family:
    q1, q2, q3 = q = _symbols(3)
    J = sp.Matrix(
        [
            [0, -sp.sin(q1), sp.cos(q1) * sp.sin(q2)],
            [0, sp.cos(q1), sp.sin(q1) * sp.sin(q2)],
            [1, 0, sp.cos(q2)],
        ]
    )
    robot = Robot("spherical-wrist", [[0, 0, 0, 0], [-math.pi / 2, 0, 0, 0], [math.pi / 2, 0, 0, 0]], "RRR")
    return Family("spherical_wrist", ("wx", "wy", "wz"), q, {}, J, (sp.sin(q2),), robot, _sin_zero(1))


FAMILIES: dict[str, Callable[[np.random.Generator], Family]] = {
    "planar_2r": planar_2r,
    "planar_3r": planar_3r,
    "elbow_3r": elbow_3r,
    "scara": scara,
    "spherical_wrist": spherical_wrist,
}


def make_family(name: str, rng: np.random.Generator) -> Family:
    """A member of family ``name`` with random rational link lengths.

    Examples
    --------
    >>> fam = make_family("planar_2r", np.random.default_rng(0))
    >>> fam.jacobian.shape, fam.conditions
    ((2, 2), (sin(q2),))
    """
    try:
        build = FAMILIES[name]
    except KeyError:
        raise ValueError(f"name: expected one of {', '.join(FAMILIES)}, got {name!r}") from None
    return build(rng)
