"""Notebook 01: skew matrices and the velocity of a point on a moving body."""

from __future__ import annotations

import numpy as np

from .conventions import FloatArray, Rotation, Vector3, as_array, as_rotation, as_vector

__all__ = ["skew", "unskew", "point_velocity", "point_velocity_in_base"]


def skew(w: Vector3) -> Rotation:
    """The cross-product matrix of ``w``: ``skew(w) @ p == np.cross(w, p)`` for every ``p``.

    Parameters
    ----------
    w : (3,) array_like

    Returns
    -------
    (3, 3) ndarray
        ``[[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]]``, skew-symmetric.

    Examples
    --------
    >>> skew([1, 2, 3])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    w1, w2, w3 = as_vector(w, "w")
    return np.array([[0.0, -w3, w2], [w3, 0.0, -w1], [-w2, w1, 0.0]])


def unskew(S: Rotation) -> Vector3:
    """The vector ``w`` with ``skew(w) == S``, for a skew-symmetric ``(3, 3)`` ``S``.

    Raises ``ValueError`` when ``S`` is not skew-symmetric (``S + S.T`` not zero, within 1e-8
    relative to the size of ``S``).

    Examples
    --------
    >>> unskew([[0, -3, 2], [3, 0, -1], [-2, 1, 0]])
    array([1., 2., 3.])
    """
    S = as_array(S, "S", (3, 3))
    scale = max(1.0, float(np.abs(S).max()))
    if np.abs(S + S.T).max() > 1e-8 * scale:
        raise ValueError(f"S: expected a skew-symmetric matrix (S == -S.T), got {S.tolist()}")
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def point_velocity(v_a: Vector3, omega: Vector3, p: Vector3, v_rel: Vector3 | None = None) -> Vector3:
    """Velocity of a point P seen from a frame A that moves: ``v_a + v_rel + omega x p``.

    Parameters
    ----------
    v_a : (3,) array_like
        Linear velocity of A's origin.
    omega : (3,) array_like
        Angular velocity of A.
    p : (3,) array_like
        From A's origin to P.
    v_rel : (3,) array_like, optional
        P's velocity relative to A (as seen by an observer riding on A); zero when ``None``.

    All four vectors are expressed in one and the same frame; so is the result.

    Returns
    -------
    (3,) ndarray

    Examples
    --------
    >>> point_velocity([0, 0, 0], [0, 0, 1], [1, 0, 0])   # spin about z, P on the x axis
    array([0., 1., 0.])
    """
    v_a = as_vector(v_a, "v_a")
    omega = as_vector(omega, "omega")
    p = as_vector(p, "p")
    v_rel = np.zeros(3) if v_rel is None else as_vector(v_rel, "v_rel")
    return v_a + v_rel + np.cross(omega, p)


def point_velocity_in_base(
    R_ba: Rotation, v_a: Vector3, omega: Vector3, p_a: Vector3, v_rel_a: Vector3 | None = None
) -> Vector3:
    """The velocity of ``point_velocity``, when P's data are given in A but the answer is wanted in B.

    ``v_a + R_ba v_rel_a + omega x (R_ba p_a)``.

    Parameters
    ----------
    R_ba : (3, 3) array_like
        Rotation of A in B: maps A-coordinates to B-coordinates.
    v_a, omega : (3,) array_like
        A's linear and angular velocity, expressed in B.
    p_a : (3,) array_like
        From A's origin to P, expressed in A.
    v_rel_a : (3,) array_like, optional
        P's velocity relative to A, expressed in A; zero when ``None``.

    Returns
    -------
    (3,) ndarray
        P's velocity, expressed in B.

    Examples
    --------
    >>> R_ba = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]   # A is B turned 90 degrees about z
    >>> point_velocity_in_base(R_ba, [0, 0, 0], [0, 0, 1], [1, 0, 0])
    array([-1.,  0.,  0.])
    """
    R_ba = as_rotation(R_ba, "R_ba")
    p_a = as_vector(p_a, "p_a")
    v_rel_a = np.zeros(3) if v_rel_a is None else as_vector(v_rel_a, "v_rel_a")
    return point_velocity(v_a, omega, R_ba @ p_a, R_ba @ v_rel_a)
