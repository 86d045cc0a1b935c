"""Notebook 05: position and orientation coordinates, their rates, and the analytic Jacobian.

The basic Jacobian gives the twist ``[v; w]``. A task written in other coordinates, ``x_p`` for
position (cylindrical, spherical, ...) and ``x_r`` for orientation (Euler angles, a quaternion,
...), has rates ``xdot_p = E_p(x_p) v`` and ``xdot_r = E_r(x_r) w``, with ``v`` and ``w`` in
frame 0. Stacking them gives the analytic Jacobian ``blockdiag(E_p, E_r) @ J0``.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from .conventions import SINGULAR_TOL, FloatArray, as_array, as_jacobian, as_vector
from .rigid_motion import skew

__all__ = ["E_position", "E_rotation", "analytic_jacobian", "representation_singular"]

PositionKind = Literal["cartesian", "cylindrical", "spherical"]
RotationKind = Literal["euler_zyz", "euler_zyx", "quaternion", "direction_cosines"]
POSITION_KINDS: tuple[str, ...] = ("cartesian", "cylindrical", "spherical")
ROTATION_KINDS: tuple[str, ...] = ("euler_zyz", "euler_zyx", "quaternion", "direction_cosines")
#: Number of coordinates of each orientation representation (rows of its ``E_r``).
ROTATION_SIZES = {"euler_zyz": 3, "euler_zyx": 3, "quaternion": 4, "direction_cosines": 9}


def E_position(kind: PositionKind, x_p: FloatArray) -> FloatArray:
    """The ``(3, 3)`` matrix with ``xdot_p = E_p(x_p) v`` (``v`` the Cartesian velocity, frame 0).

    Parameters
    ----------
    kind : {"cartesian", "cylindrical", "spherical"}
        ``"cartesian"``: ``x_p = (x, y, z)``.
        ``"cylindrical"``: ``x_p = (rho, phi, z)`` with ``x = rho cos phi``, ``y = rho sin phi``.
        ``"spherical"``: ``x_p = (r, theta, phi)`` with ``x = r sin theta cos phi``,
        ``y = r sin theta sin phi``, ``z = r cos theta`` (theta from the z axis).
    x_p : (3,) array_like
        The position in those coordinates.

    Returns
    -------
    (3, 3) ndarray
        The inverse of ``d(x, y, z)/d(x_p)``. It does not exist at ``rho = 0``, ``r = 0`` or
        ``sin theta = 0``; there a ``ValueError`` is raised.

    Examples
    --------
    >>> E_position("cylindrical", [2.0, 0.0, 0.0])
    array([[1. , 0. , 0. ],
           [0. , 0.5, 0. ],
           [0. , 0. , 1. ]])
    """
    x_p = as_vector(x_p, "x_p")
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        rho, phi, _ = x_p
        if abs(rho) < SINGULAR_TOL:
            raise ValueError(f"x_p: cylindrical E_p does not exist at rho = 0, got x_p = {x_p.tolist()}")
        c, s = math.cos(phi), math.sin(phi)
        return np.array([[c, s, 0.0], [-s / rho, c / rho, 0.0], [0.0, 0.0, 1.0]]) + 0.0
    if kind == "spherical":
        r, theta, phi = x_p
        st, ct = math.sin(theta), math.cos(theta)
        if abs(r) < SINGULAR_TOL or abs(st) < SINGULAR_TOL:
            raise ValueError(f"x_p: spherical E_p does not exist at r = 0 or sin(theta) = 0, got x_p = {x_p.tolist()}")
        sp_, cp = math.sin(phi), math.cos(phi)
        return np.array(
            [
                [st * cp, st * sp_, ct],
                [ct * cp / r, ct * sp_ / r, -st / r],
                [-sp_ / (r * st), cp / (r * st), 0.0],
            ]
        ) + 0.0  # + 0.0 turns -0.0 into 0.0
    raise ValueError(f"kind: expected one of {', '.join(POSITION_KINDS)}, got {kind!r}")


def E_rotation(kind: RotationKind, x_r: FloatArray) -> FloatArray:
    """The matrix with ``xdot_r = E_r(x_r) w``, ``w`` the angular velocity in frame 0.

    Parameters
    ----------
    kind : {"euler_zyz", "euler_zyx", "quaternion", "direction_cosines"}
        ``"euler_zyz"``: ``x_r = (alpha, beta, gamma)``, ``R = Rz(alpha) Ry(beta) Rz(gamma)``.
        ``"euler_zyx"``: ``x_r = (alpha, beta, gamma)``, ``R = Rz(alpha) Ry(beta) Rx(gamma)``.
        ``"quaternion"``: ``x_r = (eta, eps1, eps2, eps3)``, a unit quaternion, scalar first.
        ``"direction_cosines"``: ``x_r`` is the columns ``r1, r2, r3`` of ``R`` stacked into 9
        numbers (a ``(3, 3)`` ``R`` is also accepted and stacked by columns).
    x_r : array_like

    Returns
    -------
    ndarray
        ``(3, 3)`` for Euler angles, ``(4, 3)`` for the quaternion, ``(9, 3)`` for direction
        cosines. The quaternion rate uses ``w`` in frame 0: ``etadot = -eps . w / 2``,
        ``epsdot = (eta I - skew(eps)) w / 2`` (a body-frame ``w`` would give ``+ skew(eps)``).
        Direction cosines move as ``rdot_k = w x r_k = -skew(r_k) w``.

    Raises
    ------
    ValueError
        Where ``E_r`` does not exist (``representation_singular`` is true), and for a
        quaternion that is not of unit length (within 1e-6).

    Examples
    --------
    >>> E_rotation("euler_zyx", [0.0, 0.0, 0.0])
    array([[0., 0., 1.],
           [0., 1., 0.],
           [1., 0., 0.]])
    """
    if kind in ("euler_zyz", "euler_zyx"):
        alpha, beta, _ = as_vector(x_r, "x_r")
        if representation_singular(kind, [alpha, beta, 0.0]):
            raise ValueError(f"x_r: {kind} E_r does not exist at beta = {beta!r} (a representation singularity)")
        ca, sa = math.cos(alpha), math.sin(alpha)
        cb, sb = math.cos(beta), math.sin(beta)
        if kind == "euler_zyz":
            # w = alphadot z + betadot Rz(alpha) y + gammadot Rz(alpha) Ry(beta) z, inverted
            return np.array([[-ca * cb / sb, -sa * cb / sb, 1.0], [-sa, ca, 0.0], [ca / sb, sa / sb, 0.0]]) + 0.0
        # w = alphadot z + betadot Rz(alpha) y + gammadot Rz(alpha) Ry(beta) x, inverted
        return np.array([[ca * sb / cb, sa * sb / cb, 1.0], [-sa, ca, 0.0], [ca / cb, sa / cb, 0.0]]) + 0.0
    if kind == "quaternion":
        x = as_vector(x_r, "x_r", 4)
        norm = float(np.linalg.norm(x))
        if abs(norm - 1.0) > 1e-6:
            raise ValueError(f"x_r: expected a unit quaternion, got one of length {norm:.6g}")
        eta, eps = x[0], x[1:]
        return 0.5 * np.vstack([-eps, eta * np.eye(3) - skew(eps)]) + 0.0
    if kind == "direction_cosines":
        x = np.asarray(x_r, dtype=np.float64)
        if x.shape == (3, 3):
            x = x.ravel(order="F")
        x = as_vector(x, "x_r", 9)
        r1, r2, r3 = x[0:3], x[3:6], x[6:9]
        return -np.vstack([skew(r1), skew(r2), skew(r3)]) + 0.0
    raise ValueError(f"kind: expected one of {', '.join(ROTATION_KINDS)}, got {kind!r}")


def analytic_jacobian(J0: FloatArray, E_p: FloatArray, E_r: FloatArray) -> FloatArray:
    """The analytic Jacobian ``blockdiag(E_p, E_r) @ J0``, shape ``(3 + k, n)``.

    Parameters
    ----------
    J0 : (6, n) array_like
        The basic Jacobian, ``[v; w]`` in frame 0.
    E_p : (3, 3) array_like
    E_r : (k, 3) array_like
        ``k`` is 3, 4 or 9, by representation.

    Examples
    --------
    >>> analytic_jacobian(np.eye(6)[:, :1], 2 * np.eye(3), np.ones((4, 3))).ravel()
    array([2., 0., 0., 0., 0., 0., 0.])
    """
    J0 = as_jacobian(J0, "J0")
    E_p = as_array(E_p, "E_p", (3, 3))
    E_r = as_array(E_r, "E_r", (None, 3))
    return np.vstack([E_p @ J0[:3], E_r @ J0[3:]])


def representation_singular(kind: RotationKind, x_r: FloatArray) -> bool:
    """``True`` where ``E_r`` does not exist at ``x_r``.

    ZYZ Euler angles are singular where ``sin(beta) = 0``, ZYX where ``cos(beta) = 0``, each
    judged as ``abs(...) < 1e-9``; quaternions and direction cosines never are.

    Examples
    --------
    >>> representation_singular("euler_zyz", [0.3, 0.0, 1.0]), representation_singular("euler_zyx", [0.3, 0.0, 1.0])
    (True, False)
    """
    if kind == "euler_zyz":
        return bool(abs(math.sin(as_vector(x_r, "x_r")[1])) < SINGULAR_TOL)
    if kind == "euler_zyx":
        return bool(abs(math.cos(as_vector(x_r, "x_r")[1])) < SINGULAR_TOL)
    if kind in ("quaternion", "direction_cosines"):
        return False
    raise ValueError(f"kind: expected one of {', '.join(ROTATION_KINDS)}, got {kind!r}")
