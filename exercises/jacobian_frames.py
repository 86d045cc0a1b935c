"""Notebook 04 declared: Jacobians in other frames, and of other points."""

from __future__ import annotations

import numpy as np

import reference as ref

from .cases import random_rotation, rotation_zyx
from .common import as_form, pick_form, robot_task_cases
from .spec import Case, Exercise, Mistake, Task

ROTATIONS = ("uniform", "uniform", "half_turn", "uniform", "identity")
PLANAR_2R = [[0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]
R_Z90 = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
#: For the public cases: a rotation about no coordinate axis, and a 3-D arm with mixed joints, a
#: twist that is not a multiple of pi/2 and non-zero a, d and offsets (fixed numbers; the hidden
#: cases draw theirs at random).
R_GENERAL = rotation_zyx(0.5, -0.7, 0.3)
ARM_RPRR = [[0.0, 0.0, 0.3, 0.4], [-np.pi / 2, 0.2, 0.1, 0.0], [0.6, 0.5, -0.15, -0.3], [np.pi / 2, 0.1, 0.25, 0.2]]
Q_RPRR = [0.5, 0.2, -0.7, 1.1]


def _arm_jacobian():
    return ref.basic_jacobian(ARM_RPRR, "RPRR", Q_RPRR)


def _public_change():
    return [Case("90 degrees about z", ([[1.0], [0.0], [0.0], [0.0], [0.0], [1.0]], R_Z90)),
            Case("planar 2R Jacobian, 90 degrees about z",
                 (ref.basic_jacobian(PLANAR_2R, "RR", [0.3, 0.5]).tolist(), R_Z90)),
            Case("a 3-D arm's 6x4 Jacobian, R_ab = Rz(0.5) Ry(-0.7) Rx(0.3)", (_arm_jacobian(), R_GENERAL))]


def _public_skew_in_frame():
    return [Case("skew([1, 0, 0]) turned 90 degrees about z", (R_Z90, ref.skew([1, 0, 0]).tolist())),
            Case("skew([0.3, -1.2, 0.8]), R_ab = Rz(0.5) Ry(-0.7) Rx(0.3), both as ndarrays",
                 (np.array(R_GENERAL, dtype=float), ref.skew([0.3, -1.2, 0.8])))]


def _public_end_effector():
    return [Case("spin about z, point 1 m along x", ([[0.0], [0.0], [0.0], [0.0], [0.0], [1.0]], [1.0, 0.0, 0.0])),
            Case("planar 2R Jacobian, point 0.8 m further",
                 (ref.basic_jacobian(PLANAR_2R, "RR", [0.3, 0.5]).tolist(), [0.8 * np.cos(0.8), 0.8 * np.sin(0.8), 0.0])),
            Case("a 3-D arm's 6x4 Jacobian, p_ne = [0.2, -0.3, 0.15]", (_arm_jacobian(), np.array([0.2, -0.3, 0.15])))]


def _public_tool():
    return [Case("planar 2R at q = [0.3, 0.5], tool 0.8 m along x2", (PLANAR_2R, "RR", [0.3, 0.5], [0.8, 0.0, 0.0])),
            Case("one revolute joint, tool 1 m along x1", ([[0.0, 0.0, 0.0, 0.0]], "R", [0.0], [1.0, 0.0, 0.0])),
            Case("a 3-D RPRR arm with twisted links and offsets, tool at [0.1, 0.05, 0.2] in frame 4, "
                 "dh, q and p_tool as ndarrays",
                 (np.array(ARM_RPRR), "RPRR", np.array(Q_RPRR), np.array([0.1, 0.05, 0.2])))]


def _jacobians(rng, k):
    out = []
    for j in range(k):
        n = int(rng.integers(1, 8))
        J = rng.uniform(-1.0, 1.0, size=(6, n))
        R = random_rotation(rng, ROTATIONS[j % len(ROTATIONS)])
        out.append((J, R, ROTATIONS[j % len(ROTATIONS)]))
    return out


def _change_hidden(rng, k):
    return [Case(f"random 6x{J.shape[1]} Jacobian, {kind} rotation", (as_form(J, pick_form(rng)), as_form(R, pick_form(rng))),
                 shown={"J_b": J.tolist(), "R_ab": R.tolist()}) for J, R, kind in _jacobians(rng, k)]


def _skew_hidden(rng, k):
    out = []
    for j in range(k):
        R = random_rotation(rng, ROTATIONS[j % len(ROTATIONS)])
        S = ref.skew(rng.uniform(-2.0, 2.0, size=3))
        out.append(Case(f"{ROTATIONS[j % len(ROTATIONS)]} rotation", (as_form(R, pick_form(rng)), as_form(S, pick_form(rng))),
                        shown={"R_ab": R.tolist(), "S_b": S.tolist()}))
    return out


def _ee_hidden(rng, k):
    out = []
    for J, _, _ in _jacobians(rng, k):
        p = rng.uniform(-0.5, 0.5, size=3)
        out.append(Case(f"random 6x{J.shape[1]} Jacobian", (as_form(J, pick_form(rng)), as_form(p, pick_form(rng))),
                        shown={"J_n": J.tolist(), "p_ne": p.tolist()}))
    return out


def _rows(J):
    return np.asarray(J, dtype=float).reshape(6, -1)


def _p(p):
    return np.asarray(p, dtype=float).reshape(3)


EXERCISE = Exercise(
    name="04_jacobian_frames",
    title="Jacobians in other frames, and at the end-effector",
    tasks=(
        Task(reference=ref.change_jacobian_frame, points=1, hidden=_change_hidden,
             public=_public_change,
             mistakes=(
            Mistake("R for R^T", "R_ab maps b-coordinates to a: multiply by R_ab, not its transpose",
                    lambda J, R: ref.change_jacobian_frame(J, np.asarray(R, float).T)),
            Mistake("only the linear rows rotated", "both halves, v and w, are vectors: rotate both",
                    lambda J, R: np.vstack([np.asarray(R, float) @ _rows(J)[:3], _rows(J)[3:]])),
        )),
        Task(reference=ref.skew_in_frame, points=1, hidden=_skew_hidden,
             public=_public_skew_in_frame,
             mistakes=(
            Mistake("R for R^T", "the operator moves as R_ab S_b R_ab^T; yours is R_ab^T S_b R_ab",
                    lambda R, S: np.asarray(R, float).T @ np.asarray(S, float) @ np.asarray(R, float)),
            Mistake("skew transposed", "your result is the transpose (the negative) of the operator",
                    lambda R, S: ref.skew_in_frame(R, S).T),
        )),
        Task(reference=ref.end_effector_jacobian, points=1, hidden=_ee_hidden,
             public=_public_end_effector,
             mistakes=(
            Mistake("+p^ for -p^", "v_e = v_n + w x p_ne = v_n - skew(p_ne) w: the sign of the skew block is minus",
                    lambda J, p: np.vstack([_rows(J)[:3] + ref.skew(_p(p)) @ _rows(J)[3:], _rows(J)[3:]])),
        )),
        Task(reference=ref.tool_jacobian, points=2, hidden=lambda rng, k: robot_task_cases(rng, k, with_tool=True),
             public=_public_tool,
             mistakes=(
            Mistake("p_tool not rotated into frame 0", "p_tool is given in frame n: rotate it into frame 0 with R_0n "
                    "before moving the reference point",
                    lambda dh, jt, q, p: ref.end_effector_jacobian(ref.basic_jacobian(dh, jt, q), _p(p))),
            Mistake("+p^ for -p^", "v_e = v_n + w x p_ne: the sign of the skew block is minus",
                    lambda dh, jt, q, p: _tool_plus(dh, jt, q, p)),
            Mistake("[w; v] order", "rows are [v; w]: linear first",
                    lambda dh, jt, q, p: np.vstack([ref.tool_jacobian(dh, jt, q, p)[3:], ref.tool_jacobian(dh, jt, q, p)[:3]])),
        )),
    ),
)


def _tool_plus(dh, jt, q, p):
    J = ref.basic_jacobian(dh, jt, q)
    p_ne = ref.fk_all(dh, jt, q)[-1][:3, :3] @ _p(p)
    return np.vstack([J[:3] + ref.skew(p_ne) @ J[3:], J[3:]])
