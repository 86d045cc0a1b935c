"""Notebook 02: velocities propagated outward along the chain, link by link."""

from __future__ import annotations

import numpy as np

from .conventions import DHTable, FloatArray, as_chain, as_vector
from .robot import fk_all, link_transform

__all__ = ["propagate_velocities", "tip_twist"]


def propagate_velocities(
    dh: DHTable, joint_types: str, q: FloatArray, qd: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Angular and linear velocity of every link, each in its own frame, from the base outward.

    With the base at rest, for i = 0..n-1::

        ^{i+1}w_{i+1} = ^{i+1}_iR ^iw_i + thetadot_{i+1} ^{i+1}z                    (revolute)
        ^{i+1}v_{i+1} = ^{i+1}_iR (^iv_i + ^iw_i x ^iP_{i+1}) + ddot_{i+1} ^{i+1}z  (prismatic)

    where ``^iP_{i+1}`` is frame i+1's origin in frame i and ``^{i+1}z = [0, 0, 1]``.

    Parameters
    ----------
    dh : (n, 4) array_like
        Modified DH rows ``[alpha_{i-1}, a_{i-1}, d_i, theta_i]``.
    joint_types : str
        ``n`` letters, ``'R'`` or ``'P'``.
    q, qd : (n,) array_like
        Joint positions and velocities.

    Returns
    -------
    omega, v : (n, 3) ndarray
        Row ``i - 1`` holds ``^iw_i`` and ``^iv_i``: link i's angular velocity and the linear
        velocity of frame i's origin, both expressed in frame i.

    Examples
    --------
    >>> omega, v = propagate_velocities([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0, 0], [1, 0])
    >>> omega[1], v[1]
    (array([0., 0., 1.]), array([0., 1., 0.]))
    """
    dh, joint_types, q = as_chain(dh, joint_types, q)
    qd = as_vector(qd, "qd", len(q))
    n = len(q)
    omega = np.zeros((n, 3))
    v = np.zeros((n, 3))
    z = np.array([0.0, 0.0, 1.0])
    omega_i = np.zeros(3)  # the base is at rest
    v_i = np.zeros(3)
    for i, (kind, (alpha, a, d, theta)) in enumerate(zip(joint_types, dh)):
        if kind == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = link_transform(alpha, a, d, theta)  # ^{i}_{i+1}T in 0-based naming: frame i -> i+1
        R_next_i = T[:3, :3].T  # ^{i+1}_iR
        P_next = T[:3, 3]  # ^iP_{i+1}
        omega_next = R_next_i @ omega_i
        v_next = R_next_i @ (v_i + np.cross(omega_i, P_next))
        if kind == "R":
            omega_next = omega_next + qd[i] * z
        else:
            v_next = v_next + qd[i] * z
        omega[i], v[i] = omega_next, v_next
        omega_i, v_i = omega_next, v_next
    return omega, v


def tip_twist(dh: DHTable, joint_types: str, q: FloatArray, qd: FloatArray) -> FloatArray:
    """The twist ``[v; w]`` of frame n's origin, expressed in frame 0, shape ``(6,)``.

    It equals ``basic_jacobian(dh, joint_types, q) @ qd``; here it comes from
    ``propagate_velocities`` rotated back to the base: ``v_0 = R_0n ^nv_n``, ``w_0 = R_0n ^nw_n``.

    Examples
    --------
    >>> tip_twist([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0, 0], [1, 0])
    array([0., 1., 0., 0., 0., 1.])
    """
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R_0n = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.concatenate([R_0n @ v[-1], R_0n @ omega[-1]])
