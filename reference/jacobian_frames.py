"""Notebook 04: Jacobians expressed in other frames, and Jacobians of other points."""

from __future__ import annotations

import numpy as np

from .conventions import (
    DHTable,
    FloatArray,
    Jacobian,
    Rotation,
    Vector3,
    as_array,
    as_jacobian,
    as_rotation,
    as_vector,
)
from .explicit_jacobian import basic_jacobian
from .rigid_motion import skew
from .robot import fk_all

__all__ = ["change_jacobian_frame", "skew_in_frame", "end_effector_jacobian", "tool_jacobian"]


def change_jacobian_frame(J_b: Jacobian, R_ab: Rotation) -> Jacobian:
    """Re-express a Jacobian given in frame b in frame a: ``blockdiag(R_ab, R_ab) @ J_b``.

    Only the coordinates change: the point whose velocity the Jacobian gives stays the same.

    Parameters
    ----------
    J_b : (6, n) array_like
        ``[v; w]`` rows, expressed in frame b.
    R_ab : (3, 3) array_like
        Maps b-coordinates to a-coordinates.

    Returns
    -------
    (6, n) ndarray

    Examples
    --------
    >>> R_ab = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    >>> change_jacobian_frame([[1], [0], [0], [0], [0], [1]], R_ab).ravel()
    array([0., 1., 0., 0., 0., 1.])
    """
    J_b = as_jacobian(J_b, "J_b")
    R_ab = as_rotation(R_ab, "R_ab")
    return np.vstack([R_ab @ J_b[:3], R_ab @ J_b[3:]])


def skew_in_frame(R_ab: Rotation, S_b: Rotation) -> Rotation:
    """Move a cross-product operator from frame b to frame a: ``R_ab S_b R_ab^T``.

    If ``S_b = skew(w_b)`` then the result is ``skew(R_ab w_b)``.

    Examples
    --------
    >>> R_ab = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    >>> S_b = [[0, 0, 0], [0, 0, -1], [0, 1, 0]]   # skew([1, 0, 0])
    >>> skew_in_frame(R_ab, S_b) + 0.0               # skew([0, 1, 0])
    array([[ 0.,  0.,  1.],
           [ 0.,  0.,  0.],
           [-1.,  0.,  0.]])
    """
    R_ab = as_rotation(R_ab, "R_ab")
    S_b = as_array(S_b, "S_b", (3, 3))
    return R_ab @ S_b @ R_ab.T


def end_effector_jacobian(J_n: Jacobian, p_ne: Vector3) -> Jacobian:
    """Move the reference point of a Jacobian: ``J_e = [[I, -skew(p_ne)], [0, I]] @ J_n``.

    A point rigidly attached to link n, ``p_ne`` away from frame n's origin, moves with
    ``v_e = v_n + w x p_ne = v_n - skew(p_ne) w``; the angular velocity is the same.

    Parameters
    ----------
    J_n : (6, n) array_like
        Jacobian of frame n's origin, ``[v; w]``, in frame 0.
    p_ne : (3,) array_like
        From frame n's origin to the end-effector point, in frame 0.

    Returns
    -------
    (6, n) ndarray

    Examples
    --------
    >>> end_effector_jacobian([[0], [0], [0], [0], [0], [1]], [1, 0, 0]).ravel()
    array([0., 1., 0., 0., 0., 1.])
    """
    J_n = as_jacobian(J_n, "J_n")
    p_ne = as_vector(p_ne, "p_ne")
    return np.vstack([J_n[:3] - skew(p_ne) @ J_n[3:], J_n[3:]])


def tool_jacobian(dh: DHTable, joint_types: str, q: FloatArray, p_tool: Vector3) -> Jacobian:
    """Jacobian ``[v; w]`` of a tool point fixed to link n, expressed in frame 0, shape ``(6, n)``.

    Parameters
    ----------
    dh : (n, 4) array_like
        Modified DH rows ``[alpha_{i-1}, a_{i-1}, d_i, theta_i]``.
    joint_types : str
        ``n`` letters, ``'R'`` or ``'P'``.
    q : (n,) array_like
    p_tool : (3,) array_like
        The tool point in **frame n** coordinates (for a robot file's tool, ``tool[:3, 3]``).

    Returns
    -------
    (6, n) ndarray
        ``end_effector_jacobian(J0, R_0n @ p_tool)``.

    Examples
    --------
    >>> tool_jacobian([[0, 0, 0, 0]], "R", [0.0], [1, 0, 0]).ravel()
    array([0., 1., 0., 0., 0., 1.])
    """
    p_tool = as_vector(p_tool, "p_tool")
    R_0n = fk_all(dh, joint_types, q)[-1][:3, :3]
    return end_effector_jacobian(basic_jacobian(dh, joint_types, q), R_0n @ p_tool)

