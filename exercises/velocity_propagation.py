"""Notebook 02 declared: velocities propagated outward along the chain."""

from __future__ import annotations

import numpy as np

import reference as ref
from reference.robot import link_transform

from .common import robot_task_cases
from .spec import Case, Exercise, Mistake, Task

PLANAR_2R = [[0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]
RPR = [[0.0, 0.0, 0.3, 0.0], [-np.pi / 2, 0.2, 0.0, 0.0], [np.pi / 2, 0.0, 0.1, 0.5]]
#: A 3-D arm for the public cases: mixed joints, a twist that is not a multiple of pi/2, non-zero
#: a, d and offsets on every row (fixed numbers; the hidden robots are drawn at random).
ARM_RPRR = [[0.0, 0.0, 0.3, 0.4], [-np.pi / 2, 0.2, 0.1, 0.0], [0.6, 0.5, -0.15, -0.3], [np.pi / 2, 0.1, 0.25, 0.2]]


def _propagate(dh, joint_types, q, qd, *, transpose=True, z_prev=False, prismatic=True, revolute=True):
    """The outward recursion with one of its common mistakes switched on (for the known-wrong answers)."""
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    n = len(q)
    omega, v = np.zeros((n, 3)), np.zeros((n, 3))
    w_i, v_i = np.zeros(3), np.zeros(3)
    z = np.array([0.0, 0.0, 1.0])
    for i, (kind, (alpha, a, d, theta)) in enumerate(zip(joint_types, dh)):
        if kind == "R":
            theta += q[i]
        else:
            d += q[i]
        T = link_transform(alpha, a, d, theta)
        R = T[:3, :3].T if transpose else T[:3, :3]
        axis = R @ z if z_prev else z  # z_i of the previous frame, carried over, instead of the new z
        w_next = R @ w_i
        v_next = R @ (v_i + np.cross(w_i, T[:3, 3]))
        if kind == "R" and revolute:
            w_next = w_next + qd[i] * axis
        if kind == "P" and prismatic:
            v_next = v_next + qd[i] * axis
        omega[i], v[i] = w_next, v_next
        w_i, v_i = w_next, v_next
    return omega, v


def _tip_wrong(dh, joint_types, q, qd, *, frame_n=False, omega_first=False):
    omega, v = ref.propagate_velocities(dh, joint_types, q, qd)
    R_0n = np.eye(3) if frame_n else ref.fk_all(dh, joint_types, q)[-1][:3, :3]
    v0, w0 = R_0n @ v[-1], R_0n @ omega[-1]
    return np.concatenate([w0, v0] if omega_first else [v0, w0])


def _public_propagate():
    return [
        Case("planar 2R at q = 0, qd = [1, 0]", (PLANAR_2R, "RR", [0.0, 0.0], [1.0, 0.0])),
        Case("planar 2R at q = [0.3, 0.5], qd = [0.2, -0.4]", (PLANAR_2R, "RR", [0.3, 0.5], [0.2, -0.4])),
        Case("RPR arm", (RPR, "RPR", [0.4, 0.25, -0.7], [0.5, 0.3, 1.0])),
        Case("a 3-D RPRR arm with twisted links and offsets, q and qd as ndarrays",
             (np.array(ARM_RPRR), "RPRR", np.array([0.5, 0.2, -0.7, 1.1]), np.array([0.4, -0.3, 0.8, 0.6]))),
    ]


def _public_tip():
    return [
        Case("planar 2R at q = 0, qd = [1, 0]", (PLANAR_2R, "RR", [0.0, 0.0], [1.0, 0.0])),
        Case("RPR arm", (RPR, "RPR", [0.4, 0.25, -0.7], [0.5, 0.3, 1.0])),
        Case("a 3-D RPRR arm with twisted links and offsets, dh, q and qd as ndarrays",
             (np.array(ARM_RPRR), "RPRR", np.array([0.5, 0.2, -0.7, 1.1]), np.array([0.4, -0.3, 0.8, 0.6]))),
    ]


EXERCISE = Exercise(
    name="02_velocity_propagation",
    title="Velocity propagation",
    tasks=(
        Task(reference=ref.propagate_velocities, points=2,
             hidden=lambda rng, k: robot_task_cases(rng, k, with_qd=True), public=_public_propagate, mistakes=(
            Mistake("R for R^T", "to go from frame i to frame i+1 use ^{i+1}_iR, the transpose of the rotation "
                    "block of T_{i,i+1}", lambda *a: _propagate(*a, transpose=False)),
            Mistake("z_{i-1} for z_i", "joint i+1's rate is about (or along) the z axis of the new frame i+1, "
                    "[0, 0, 1] in its own coordinates", lambda *a: _propagate(*a, z_prev=True)),
            Mistake("missing prismatic term", "a prismatic joint adds ddot_{i+1} z to the linear velocity",
                    lambda *a: _propagate(*a, prismatic=False)),
            Mistake("missing revolute term", "a revolute joint adds thetadot_{i+1} z to the angular velocity",
                    lambda *a: _propagate(*a, revolute=False)),
        )),
        Task(reference=ref.tip_twist, points=1, hidden=lambda rng, k: robot_task_cases(rng, k, with_qd=True),
             public=_public_tip, mistakes=(
            Mistake("twist left in frame n", "propagate_velocities gives frame n's coordinates; rotate "
                    "both parts into frame 0 with R_0n", lambda *a: _tip_wrong(*a, frame_n=True)),
            Mistake("[w; v] order", "the twist is [v; w]: linear velocity first, then angular",
                    lambda *a: _tip_wrong(*a, omega_first=True)),
        )),
    ),
)
