"""Independent tools for checking the reference implementation.

Everything here is written from the curriculum's definitions, not from the reference code:

* elementary rotations and translations, and forward kinematics as the literal product
  ``RotX(alpha) TransX(a) RotZ(theta) TransZ(d)`` of 4x4 matrices (``modified_dh_fk``), plus the
  *standard* DH product for the convention trap (``standard_dh_fk``);
* finite differences of high order (6th-order central) and the twist of frame n's origin obtained
  by differentiating the given ``fk_all`` along a joint velocity (``fd_twist``);
* random robots covering the cases the curriculum promises (n 2..7, R/P/mixed, alpha in
  {0, +-pi/2} and general, zero and non-zero a, d, theta), random rotations and Rodrigues' formula.

The only reference function used here is ``fk_all``, the forward kinematics the curriculum gives
to students ready-made; it is itself checked against ``modified_dh_fk`` in the tests.
"""

from __future__ import annotations

import math

import numpy as np

from reference import fk_all

PI = math.pi
SPECIAL_ALPHAS = (0.0, PI / 2, -PI / 2)

# --- elementary transforms -----------------------------------------------------------------


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def hom(R: np.ndarray | None = None, p=None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def trans(x: float, y: float, z: float) -> np.ndarray:
    return hom(p=[x, y, z])


def joint_values(dh, jt, q):
    """Rows ``(alpha, a, d, theta)`` with the joint variable added where the curriculum says."""
    rows = []
    for (alpha, a, d, theta), kind, qi in zip(np.asarray(dh, float), jt, q):
        if kind == "R":
            theta = theta + qi
        else:
            d = d + qi
        rows.append((alpha, a, d, theta))
    return rows


def modified_dh_fk(dh, jt, q) -> np.ndarray:
    """``(n, 4, 4)`` stack of ^0_iT from the literal product RotX TransX RotZ TransZ (Craig)."""
    T = np.eye(4)
    out = []
    for alpha, a, d, theta in joint_values(dh, jt, q):
        T = T @ hom(rot_x(alpha)) @ trans(a, 0, 0) @ hom(rot_z(theta)) @ trans(0, 0, d)
        out.append(T)
    return np.array(out)


def standard_dh_fk(dh, jt, q) -> np.ndarray:
    """The same numbers read as *standard* DH: RotZ(theta) TransZ(d) TransX(a) RotX(alpha)."""
    T = np.eye(4)
    out = []
    for alpha, a, d, theta in joint_values(dh, jt, q):
        T = T @ hom(rot_z(theta)) @ trans(0, 0, d) @ trans(a, 0, 0) @ hom(rot_x(alpha))
        out.append(T)
    return np.array(out)


# --- skew matrices, rotations ----------------------------------------------------------------


def skew_local(w) -> np.ndarray:
    w1, w2, w3 = w
    return np.array([[0.0, -w3, w2], [w3, 0.0, -w1], [-w2, w1, 0.0]])


def unskew_local(S) -> np.ndarray:
    """The vector of the skew-symmetric *part* of S (so a slightly non-skew FD matrix is fine)."""
    A = 0.5 * (np.asarray(S) - np.asarray(S).T)
    return np.array([A[2, 1], A[0, 2], A[1, 0]])


def rodrigues(w) -> np.ndarray:
    """exp(skew(w)) by Rodrigues' formula."""
    w = np.asarray(w, float)
    th = float(np.linalg.norm(w))
    if th < 1e-14:
        return np.eye(3) + skew_local(w)
    K = skew_local(w / th)
    return np.eye(3) + math.sin(th) * K + (1.0 - math.cos(th)) * K @ K


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """Uniform (Haar) rotation: QR of a Gaussian matrix with the sign of R's diagonal fixed."""
    Q, R = np.linalg.qr(rng.standard_normal((3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def some_rotations(rng: np.random.Generator, count: int) -> list[np.ndarray]:
    """The identity, the three half turns, and ``count`` uniform rotations."""
    special = [np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0])]
    return special + [random_rotation(rng) for _ in range(count)]


# --- finite differences ----------------------------------------------------------------------

#: 6th-order central difference weights for f'(0) at offsets -3h..3h (divide by 60 h).
_FD6 = ((-3, -1.0), (-2, 9.0), (-1, -45.0), (1, 45.0), (2, -9.0), (3, 1.0))


def central_diff(f, h: float = 1e-3):
    """d/dt f(t) at t = 0, 6th-order central difference: truncation ~ h^6, round-off ~ 1e-16/h."""
    acc = None
    for k, wgt in _FD6:
        val = wgt * np.asarray(f(k * h), dtype=float)
        acc = val if acc is None else acc + val
    return acc / (60.0 * h)


def fd_twist(dh, jt, q, qdot, h: float = 1e-3) -> np.ndarray:
    """``[v; omega]`` of frame n's origin in frame 0, by differentiating ``fk_all`` along qdot.

    v = d p_0n / dt; omega from the skew-symmetric part of Rdot R^T (the *spatial* angular
    velocity, expressed in frame 0; R^T Rdot would be the body one).
    """
    q = np.asarray(q, float)
    qdot = np.asarray(qdot, float)

    def tip(t):
        return fk_all(dh, jt, q + t * qdot)[-1]

    T0 = tip(0.0)
    dT = central_diff(tip, h)
    v = dT[:3, 3]
    omega = unskew_local(dT[:3, :3] @ T0[:3, :3].T)
    return np.concatenate([v, omega])


def fd_jacobian(dh, jt, q, h: float = 1e-3) -> np.ndarray:
    """The (6, n) Jacobian of frame n's origin, column i = fd_twist along e_i."""
    n = len(q)
    return np.column_stack([fd_twist(dh, jt, q, np.eye(n)[i], h) for i in range(n)])


# --- random robots ---------------------------------------------------------------------------


def random_robot(rng: np.random.Generator, n: int | None = None, family: str | None = None):
    """A random modified-DH table and joint types.

    ``family`` is ``"R"`` (all revolute), ``"P"`` (all prismatic) or ``"mixed"``; alpha is one of
    {0, +-pi/2} about half the time, a general angle otherwise; a, d and theta are zero about a
    third of the time each.
    """
    if n is None:
        n = int(rng.integers(2, 8))
    if family is None:
        family = ("R", "P", "mixed")[int(rng.integers(0, 3))]
    if family == "R":
        jt = "R" * n
    elif family == "P":
        jt = "P" * n
    else:
        kinds = list(rng.choice(["R", "P"], size=n))
        kinds[0], kinds[-1] = "R", "P"  # genuinely mixed
        rng.shuffle(kinds)
        jt = "".join(kinds)
    dh = np.zeros((n, 4))
    for i in range(n):
        if rng.random() < 0.5:
            dh[i, 0] = SPECIAL_ALPHAS[int(rng.integers(0, 3))]
        else:
            dh[i, 0] = rng.uniform(-PI, PI)
        for col in (1, 2, 3):
            if rng.random() >= 1 / 3:
                dh[i, col] = rng.uniform(-1.0, 1.0) if col < 3 else rng.uniform(-PI, PI)
    return dh, jt


def random_q(rng: np.random.Generator, jt: str) -> np.ndarray:
    return np.array([rng.uniform(-PI, PI) if k == "R" else rng.uniform(-1.0, 1.0) for k in jt])


def robot_cases(seed: int, count: int):
    """``count`` (dh, jt, q) cases: every (n, family) pair for n = 2..7 once per 18, every 4th at q = 0."""
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(count):
        n = 2 + k % 6
        family = ("R", "P", "mixed")[(k // 6) % 3]
        dh, jt = random_robot(rng, n=n, family=family)
        q = np.zeros(n) if k % 4 == 0 else random_q(rng, jt)
        cases.append((dh, jt, q))
    return cases


def case_id(case) -> str:
    dh, jt, q = case
    return f"{jt}{'-q0' if not np.any(q) else ''}"
