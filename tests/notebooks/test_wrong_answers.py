"""Plausible wrong answers must fail the public check a student runs, and lose hidden points.

For every graded task this file holds at least five wrong answers written the way a student who
half-understood the notebook would write them (a sign, the wrong frame, rows for columns, a planar
shortcut, a transpose, a missing term, ``det(J) == 0``, ...), and at least two right answers
written in different styles (loops or vectorised, ``np.cross`` or a skew matrix, lists or arrays).

* Every wrong answer must make the public check print a report that does not start with "✓"
  (the check cell of the notebook, built in-process from ``grader.cells.checks_source``, exactly
  the source a release puts into the notebook), and must lose at least one hidden case for every
  one of several students (seeds), judged as in grading.
* The reference and every right answer must pass every public check ("✓"), so that the public
  cases do not reject an honest style.

Nothing here starts a kernel: the checks run in this process. The wrong answers never change
their inputs in place (that is detected elsewhere).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from in_process import SEEDS, SYMBOLIC, SYMBOLIC_SEEDS, TASKS, dh_transform, fk_all, loses_a_hidden_case, public_report


def _a(x):
    return np.asarray(x, dtype=float)


def _v(x):
    return np.asarray(x, dtype=float).reshape(3)


def _hat(w):
    w1, w2, w3 = np.asarray(w, dtype=float).reshape(3)
    return np.array([[0.0, -w3, w2], [w3, 0.0, -w1], [-w2, w1, 0.0]])


def _rel(v_rel):
    return np.zeros(3) if v_rel is None else _v(v_rel)


# =============================================================================================
# 01 skew, unskew, point_velocity, point_velocity_in_base
# =============================================================================================


def skew_transposed(w):
    """Signs the other way round: computes p x w."""
    w1, w2, w3 = w
    return np.array([[0, w3, -w2], [-w3, 0, w1], [w2, -w1, 0.0]])


def skew_no_minus_signs(w):
    """Forgot the minus signs: a symmetric matrix."""
    w1, w2, w3 = w
    return np.array([[0, w3, w2], [w3, 0, w1], [w2, w1, 0.0]])


def skew_one_sign_wrong(w):
    """The bottom row mirrored without its sign change."""
    w1, w2, w3 = w
    return np.array([[0, -w3, w2], [w3, 0, -w1], [w2, -w1, 0.0]])


def skew_indices_shifted(w):
    """1-based indices read from a 0-based array, wrapped round: w1 -> w[1], w2 -> w[2], w3 -> w[0]."""
    w = np.asarray(w, dtype=float)
    w1, w2, w3 = w[1], w[2], w[0]
    return np.array([[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0.0]])


def skew_cross_rows(w):
    """np.cross with the identity: row i is w x e_i, where column i should be."""
    return np.cross(np.asarray(w, dtype=float), np.eye(3))


def skew_of_unit_vector(w):
    """Normalised w first, as if only the axis mattered."""
    w = np.asarray(w, dtype=float)
    return _hat(w / np.linalg.norm(w))


def skew_right_explicit(w):
    w1, w2, w3 = w
    return np.array([[0.0, -w3, w2], [w3, 0.0, -w1], [-w2, w1, 0.0]])


def skew_right_by_cross(w):
    """Column i is w x e_i."""
    return np.column_stack([np.cross(w, e) for e in np.eye(3)])


def skew_right_as_list(w):
    w = [float(x) for x in w]
    return [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]


def unskew_upper_triangle(S):
    """Read from the upper triangle: the opposite sign."""
    S = np.asarray(S, dtype=float)
    return np.array([S[1, 2], S[2, 0], S[0, 1]])


def unskew_one_entry_wrong(S):
    """w2 read from S[2, 0] instead of S[0, 2]."""
    S = np.asarray(S, dtype=float)
    return np.array([S[2, 1], S[2, 0], S[1, 0]])


def unskew_reading_order(S):
    """The three entries above the diagonal in reading order."""
    S = np.asarray(S, dtype=float)
    return np.array([S[0, 1], S[0, 2], S[1, 2]])


def unskew_first_column(S):
    return np.asarray(S, dtype=float)[:, 0]


def unskew_difference_not_halved(S):
    """(S - S^T) without the 1/2: twice w."""
    S = np.asarray(S, dtype=float)
    D = S - S.T
    return np.array([D[2, 1], D[0, 2], D[1, 0]])


def unskew_reversed(S):
    """(w3, w2, w1): the entries in the order they were found."""
    S = np.asarray(S, dtype=float)
    return np.array([S[1, 0], S[0, 2], S[2, 1]])


def unskew_right_entries(S):
    return np.array([S[2][1], S[0][2], S[1][0]], dtype=float)


def unskew_right_antisymmetric_part(S):
    A = (np.asarray(S, dtype=float) - np.asarray(S, dtype=float).T) / 2
    return [A[2, 1], A[0, 2], A[1, 0]]


def pv_cross_reversed(v_a, omega, p, v_rel=None):
    return _v(v_a) + _rel(v_rel) + np.cross(_v(p), _v(omega))


def pv_no_v_rel(v_a, omega, p, v_rel=None):
    return _v(v_a) + np.cross(_v(omega), _v(p))


def pv_no_v_a(v_a, omega, p, v_rel=None):
    return _rel(v_rel) + np.cross(_v(omega), _v(p))


def pv_if_v_rel(v_a, omega, p, v_rel=None):
    """`if v_rel:` to test for None: an ndarray has no truth value (it raises)."""
    v = np.asarray(v_a, dtype=float) + np.cross(omega, p)
    if v_rel:
        v = v + np.asarray(v_rel, dtype=float)
    return v


def pv_cross_dropped_with_v_rel(v_a, omega, p, v_rel=None):
    """Two branches; the one with v_rel forgot the spin term."""
    if v_rel is None:
        return _v(v_a) + np.cross(_v(omega), _v(p))
    return _v(v_a) + _v(v_rel)


def pv_lists_added(v_a, omega, p, v_rel=None):
    """Inputs not converted: `v_a + v_rel` on two lists joins them into a list of six."""
    if v_rel is None:
        v_rel = [0.0, 0.0, 0.0]
    return v_a + v_rel + np.cross(omega, p)


def pv_right_direct(v_a, omega, p, v_rel=None):
    v = np.asarray(v_a, dtype=float) + np.cross(omega, p)
    if v_rel is not None:
        v = v + np.asarray(v_rel, dtype=float)
    return v


def pv_right_skew(v_a, omega, p, v_rel=None):
    v_rel = np.zeros(3) if v_rel is None else np.asarray(v_rel, dtype=float)
    return list(np.asarray(v_a, dtype=float) + v_rel + _hat(omega) @ np.asarray(p, dtype=float))


def pvb_p_not_rotated(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = _a(R_ba)
    return _v(v_a) + R @ _rel(v_rel_a) + np.cross(_v(omega), _v(p_a))


def pvb_R_transposed(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = _a(R_ba).T
    return _v(v_a) + R @ _rel(v_rel_a) + np.cross(_v(omega), R @ _v(p_a))


def pvb_cross_reversed(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = _a(R_ba)
    return _v(v_a) + R @ _rel(v_rel_a) + np.cross(R @ _v(p_a), _v(omega))


def pvb_v_rel_not_rotated(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = _a(R_ba)
    return _v(v_a) + _rel(v_rel_a) + np.cross(_v(omega), R @ _v(p_a))


def pvb_computed_in_A_then_rotated(R_ba, v_a, omega, p_a, v_rel_a=None):
    """Everything treated as A-coordinates, the result rotated into B at the end."""
    R = _a(R_ba)
    return R @ (_v(v_a) + _rel(v_rel_a) + np.cross(_v(omega), _v(p_a)))


def pvb_omega_rotated_too(R_ba, v_a, omega, p_a, v_rel_a=None):
    """omega rotated with R_ba as well, though it is given in B already."""
    R = _a(R_ba)
    return _v(v_a) + R @ _rel(v_rel_a) + np.cross(R @ _v(omega), R @ _v(p_a))


def pvb_row_vector_times_R(R_ba, v_a, omega, p_a, v_rel_a=None):
    """p_a @ R_ba: a row vector times R is R^T p."""
    R = _a(R_ba)
    return _v(v_a) + _rel(v_rel_a) @ R + np.cross(_v(omega), _v(p_a) @ R)


def pvb_if_v_rel(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = _a(R_ba)
    v = _v(v_a) + np.cross(_v(omega), R @ _v(p_a))
    if v_rel_a:
        v = v + R @ _v(v_rel_a)
    return v


def pvb_right_direct(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    v_rel = np.zeros(3) if v_rel_a is None else R @ np.asarray(v_rel_a, dtype=float)
    return np.asarray(v_a, dtype=float) + v_rel + np.cross(omega, R @ np.asarray(p_a, dtype=float))


def pvb_right_reusing_point_velocity(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.array(R_ba, dtype=float)
    v_rel = None if v_rel_a is None else R.dot(v_rel_a)
    return pv_right_skew(v_a, omega, R.dot(p_a), v_rel)


# =============================================================================================
# 02 propagate_velocities, tip_twist
# =============================================================================================


def _recursion(dh, joint_types, q, qd, *, transpose=True, z_before=False, prismatic=True, revolute=True,
               new_omega_in_cross=False, q_ignored=False, all_revolute_transform=False, carry_after_rotating=False):
    """The outward recursion, written the way a student writes it, with one slip switched on."""
    dh = np.asarray(dh, dtype=float)
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    n = len(joint_types)
    omega, v = np.zeros((n, 3)), np.zeros((n, 3))
    w, u = np.zeros(3), np.zeros(3)
    z = np.array([0.0, 0.0, 1.0])
    for i in range(n):
        alpha, a, d, theta = dh[i]
        if not q_ignored:
            if joint_types[i] == "R" or all_revolute_transform:
                theta = theta + q[i]
            else:
                d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R = T[:3, :3].T if transpose else T[:3, :3]
        P = T[:3, 3]
        rate_z = qd[i] * (T[:3, :3].T @ z if z_before else z)
        w_new = R @ w
        if joint_types[i] == "R" and revolute:
            w_new = w_new + rate_z
        if new_omega_in_cross:  # link i+1's spin (already in frame i+1) used for the carry
            u_new = R @ (u + np.cross(w_new, P))
        elif carry_after_rotating:  # omega rotated into frame i+1, P left in frame i
            u_new = R @ u + np.cross(R @ w, P)
        else:
            u_new = R @ (u + np.cross(w, P))
        if joint_types[i] == "P" and prismatic:
            u_new = u_new + rate_z
        w, u = w_new, u_new
        omega[i], v[i] = w, u
    return omega, v


def prop_R_not_transposed(dh, joint_types, q, qd):
    return _recursion(dh, joint_types, q, qd, transpose=False)


def prop_z_added_before_converting(dh, joint_types, q, qd):
    return _recursion(dh, joint_types, q, qd, z_before=True)


def prop_no_prismatic_term(dh, joint_types, q, qd):
    return _recursion(dh, joint_types, q, qd, prismatic=False)


def prop_no_revolute_term(dh, joint_types, q, qd):
    return _recursion(dh, joint_types, q, qd, revolute=False)


def prop_new_omega_in_cross(dh, joint_types, q, qd):
    return _recursion(dh, joint_types, q, qd, new_omega_in_cross=True)


def prop_cross_with_frames_mixed(dh, joint_types, q, qd):
    """R v + (R omega) x P: the spin converted into frame i+1 before the carry, P still in frame i."""
    return _recursion(dh, joint_types, q, qd, carry_after_rotating=True)


def prop_q_not_added(dh, joint_types, q, qd):
    """The DH row used as it stands: the joint values never enter the transforms."""
    return _recursion(dh, joint_types, q, qd, q_ignored=True)


def prop_q_always_on_theta(dh, joint_types, q, qd):
    """Every joint value added to theta, prismatic ones too."""
    return _recursion(dh, joint_types, q, qd, all_revolute_transform=True)


def prop_v_and_omega_swapped(dh, joint_types, q, qd):
    omega, v = _recursion(dh, joint_types, q, qd)
    return v, omega


def prop_rows_off_by_one(dh, joint_types, q, qd):
    """Row i holds frame i (the base's zeros first) instead of frame i+1."""
    omega, v = _recursion(dh, joint_types, q, qd)
    return np.vstack([np.zeros(3), omega[:-1]]), np.vstack([np.zeros(3), v[:-1]])


def prop_right_loop(dh, joint_types, q, qd):
    return _recursion(dh, joint_types, q, qd)


def prop_right_from_the_base_frame(dh, joint_types, q, qd):
    """Velocities in frame 0 from the Jacobian-like sums, then rotated into each frame."""
    T = fk_all(dh, joint_types, q)
    qd = np.asarray(qd, dtype=float)
    n = len(joint_types)
    omega, v = [], []
    for i in range(n):
        w0, v0 = np.zeros(3), np.zeros(3)
        for j in range(i + 1):
            z, p = T[j][:3, 2], T[j][:3, 3]
            if joint_types[j] == "R":
                w0 = w0 + qd[j] * z
                v0 = v0 + qd[j] * np.cross(z, T[i][:3, 3] - p)
            else:
                v0 = v0 + qd[j] * z
        R = T[i][:3, :3]
        omega.append(R.T @ w0)
        v.append(R.T @ v0)
    return np.array(omega), np.array(v)


def _tip(dh, joint_types, q, qd, *, R_kind="R_0n", omega_first=False, omega_unrotated=False):
    omega, v = _recursion(dh, joint_types, q, qd)
    T = fk_all(dh, joint_types, q)
    if R_kind == "R_0n":
        R = T[-1][:3, :3]
    elif R_kind == "identity":
        R = np.eye(3)
    elif R_kind == "R_0n^T":
        R = T[-1][:3, :3].T
    elif R_kind == "R_0,n-1":
        R = T[-2][:3, :3]
    else:  # the last link's own rotation
        alpha, a, d, theta = np.asarray(dh, dtype=float)[-1]
        if joint_types[-1] == "R":
            theta += np.asarray(q, dtype=float)[-1]
        else:
            d += np.asarray(q, dtype=float)[-1]
        R = dh_transform(alpha, a, d, theta)[:3, :3]
    v0 = R @ v[-1]
    w0 = omega[-1] if omega_unrotated else R @ omega[-1]
    return np.concatenate([w0, v0] if omega_first else [v0, w0])


def tip_left_in_frame_n(dh, joint_types, q, qd):
    return _tip(dh, joint_types, q, qd, R_kind="identity")


def tip_omega_first(dh, joint_types, q, qd):
    return _tip(dh, joint_types, q, qd, omega_first=True)


def tip_rotated_with_R_transposed(dh, joint_types, q, qd):
    return _tip(dh, joint_types, q, qd, R_kind="R_0n^T")


def tip_omega_left_in_frame_n(dh, joint_types, q, qd):
    return _tip(dh, joint_types, q, qd, omega_unrotated=True)


def tip_previous_frame_rotation(dh, joint_types, q, qd):
    """fk_all(...)[-2]: the rotation of frame n-1."""
    return _tip(dh, joint_types, q, qd, R_kind="R_0,n-1")


def tip_last_link_rotation_only(dh, joint_types, q, qd):
    """The rotation of the last DH row alone, ^{n-1}_nR, for ^0_nR."""
    return _tip(dh, joint_types, q, qd, R_kind="last link")


def tip_right_rotated(dh, joint_types, q, qd):
    omega, v = prop_right_from_the_base_frame(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.hstack([R @ v[-1], R @ omega[-1]])


def tip_right_by_jacobian(dh, joint_types, q, qd):
    return jac_right_loop(dh, joint_types, q) @ np.asarray(qd, dtype=float)


# =============================================================================================
# 03 jacobian_by_differentiation, p_in_vectors, basic_jacobian
# =============================================================================================


def diff_transposed(x, q):
    return sp.Matrix(x).jacobian(q).T


def diff_sorted_q(x, q):
    return sp.Matrix(x).jacobian(sorted(q, key=str))


def diff_own_symbols(x, q):
    """Makes its own q1..qn, in name order, instead of using the q it was given."""
    return sp.Matrix(x).jacobian(sp.symbols(f"q1:{len(q) + 1}"))


def diff_every_free_symbol(x, q):
    """Differentiates by every symbol of x, the link lengths too, in name order."""
    x = sp.Matrix(x)
    return x.jacobian(sorted(x.free_symbols, key=str))


def diff_columns_are_rows(x, q):
    """One row per joint: [d x / d q_j for each j] (the transpose, built by hand)."""
    return sp.Matrix([[sp.diff(xi, qj) for xi in x] for qj in q])


def diff_only_first_row(x, q):
    """x treated as one expression: only its first entry differentiated."""
    return sp.Matrix([[sp.diff(x[0], qj) for qj in q]])


def diff_right_jacobian(x, q):
    return sp.Matrix(x).jacobian(q)


def diff_right_loops(x, q):
    x = sp.Matrix(x)
    J = sp.zeros(x.rows, len(q))
    for r in range(x.rows):
        for c, qc in enumerate(q):
            J[r, c] = sp.diff(x[r], qc)
    return J


def _frames(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    return T[:, :3, 3], T[:, :3, 2], T


def pin_p_0i(dh, joint_types, q):
    return _frames(dh, joint_types, q)[0]


def pin_reversed(dh, joint_types, q):
    p = _frames(dh, joint_types, q)[0]
    return p - p[-1]


def pin_from_previous_frame(dh, joint_types, q):
    """The standard-DH habit: joint i at frame i-1's origin (the base for joint 1)."""
    p = _frames(dh, joint_types, q)[0]
    return p[-1] - np.vstack([np.zeros(3), p[:-1]])


def pin_in_frame_i(dh, joint_types, q):
    """x_p - p_0i written in frame i's coordinates, not frame 0's."""
    p, _, T = _frames(dh, joint_types, q)
    return np.array([T[i][:3, :3].T @ (p[-1] - p[i]) for i in range(len(p))])


def pin_consecutive_links(dh, joint_types, q):
    """From each origin to the next one (the link vectors), not to the tip."""
    p = _frames(dh, joint_types, q)[0]
    return np.vstack([p[1:] - p[:-1], np.zeros(3)])


def pin_transposed(dh, joint_types, q):
    """One column per joint: shape (3, n)."""
    p = _frames(dh, joint_types, q)[0]
    return (p[-1] - p).T


def pin_right_broadcast(dh, joint_types, q):
    p = fk_all(dh, joint_types, q)[:, :3, 3]
    return p[-1] - p


def pin_right_loop(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    return [list(T[-1][:3, 3] - T[i][:3, 3]) for i in range(len(T))]


def _jac(dh, joint_types, q, *, z_kind="column", p_kind="p_in", cross_reversed=False, prismatic="z",
         omega_first=False):
    p, z, T = _frames(dh, joint_types, q)
    if z_kind == "row":
        z = T[:, 2, :3]
    elif z_kind == "previous":
        z = np.vstack([[0.0, 0.0, 1.0], z[:-1]])
    lever = {"p_in": p[-1] - p, "p_0i": p, "previous": p[-1] - np.vstack([np.zeros(3), p[:-1]])}[p_kind]
    J = np.zeros((6, len(joint_types)))
    for i, kind in enumerate(joint_types):
        if kind == "R" or prismatic == "as revolute":
            J[:3, i] = np.cross(lever[i], z[i]) if cross_reversed else np.cross(z[i], lever[i])
            J[3:, i] = z[i]
        elif prismatic == "z":
            J[:3, i] = z[i]
        elif prismatic == "z and omega":
            J[:3, i] = J[3:, i] = z[i]
    return np.vstack([J[3:], J[:3]]) if omega_first else J


def jac_omega_first(dh, joint_types, q):
    return _jac(dh, joint_types, q, omega_first=True)


def jac_p_0i(dh, joint_types, q):
    return _jac(dh, joint_types, q, p_kind="p_0i")


def jac_z_previous(dh, joint_types, q):
    return _jac(dh, joint_types, q, z_kind="previous")


def jac_cross_reversed(dh, joint_types, q):
    return _jac(dh, joint_types, q, cross_reversed=True)


def jac_prismatic_dropped(dh, joint_types, q):
    return _jac(dh, joint_types, q, prismatic="none")


def jac_z_from_third_row(dh, joint_types, q):
    """z_i read as T[i][2, :3], the third row of R, instead of its third column."""
    return _jac(dh, joint_types, q, z_kind="row")


def jac_prismatic_spins(dh, joint_types, q):
    """A prismatic column [z_i; z_i]: its angular part should be zero."""
    return _jac(dh, joint_types, q, prismatic="z and omega")


def jac_every_joint_revolute(dh, joint_types, q):
    """z_i x p_in for every joint, prismatic ones too."""
    return _jac(dh, joint_types, q, prismatic="as revolute")


def jac_lever_from_previous_frame(dh, joint_types, q):
    return _jac(dh, joint_types, q, p_kind="previous")


def jac_right_loop(dh, joint_types, q):
    return _jac(dh, joint_types, q)


def jac_right_vectorised(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    z, p = T[:, :3, 2], T[:, :3, 3]
    revolute = np.array([t == "R" for t in joint_types], dtype=float)[:, None]
    top = revolute * np.cross(z, p[-1] - p) + (1 - revolute) * z
    return np.vstack([top.T, (revolute * z).T])


# =============================================================================================
# 04 change_jacobian_frame, skew_in_frame, end_effector_jacobian, tool_jacobian
# =============================================================================================


def _J6(J):
    return np.asarray(J, dtype=float).reshape(6, -1)


def cjf_R_transposed(J_b, R_ab):
    R = _a(R_ab).T
    J = _J6(J_b)
    return np.vstack([R @ J[:3], R @ J[3:]])


def cjf_linear_rows_only(J_b, R_ab):
    J = _J6(J_b)
    return np.vstack([_a(R_ab) @ J[:3], J[3:]])


def cjf_angular_rows_only(J_b, R_ab):
    J = _J6(J_b)
    return np.vstack([J[:3], _a(R_ab) @ J[3:]])


def cjf_kron_the_wrong_way(J_b, R_ab):
    """np.kron(R, I2) for np.kron(I2, R): the blocks interleaved."""
    return np.kron(_a(R_ab), np.eye(2)) @ _J6(J_b)


def cjf_halves_swapped(J_b, R_ab):
    J = _J6(J_b)
    return np.vstack([_a(R_ab) @ J[3:], _a(R_ab) @ J[:3]])


def cjf_R_and_R_transposed(J_b, R_ab):
    """blockdiag(R, R^T): the angular half turned the other way."""
    J = _J6(J_b)
    return np.vstack([_a(R_ab) @ J[:3], _a(R_ab).T @ J[3:]])


def cjf_right_blocks(J_b, R_ab):
    R = np.asarray(R_ab, dtype=float)
    J = np.asarray(J_b, dtype=float)
    return np.vstack([R @ J[:3], R @ J[3:]])


def cjf_right_kron(J_b, R_ab):
    return np.kron(np.eye(2), np.asarray(R_ab, dtype=float)) @ np.asarray(J_b, dtype=float)


def sif_other_way(R_ab, S_b):
    R, S = _a(R_ab), _a(S_b)
    return R.T @ S @ R


def sif_transposed(R_ab, S_b):
    R, S = _a(R_ab), _a(S_b)
    return R @ S.T @ R.T


def sif_transposed_other_way(R_ab, S_b):
    """R^T S^T R: the operator moved the other way, and transposed."""
    R, S = _a(R_ab), _a(S_b)
    return R.T @ S.T @ R


def sif_one_side(R_ab, S_b):
    return _a(R_ab) @ _a(S_b)


def sif_no_transpose(R_ab, S_b):
    R, S = _a(R_ab), _a(S_b)
    return R @ S @ R


def sif_elementwise(R_ab, S_b):
    """`*` for `@`."""
    R, S = _a(R_ab), _a(S_b)
    return R * S * R.T


def sif_right_product(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    return R @ np.asarray(S_b, dtype=float) @ R.T


def sif_right_via_vector(R_ab, S_b):
    S = np.asarray(S_b, dtype=float)
    w = np.array([S[2, 1], S[0, 2], S[1, 0]])
    return _hat(np.asarray(R_ab, dtype=float) @ w).tolist()


def eej_plus_sign(J_n, p_ne):
    J = _J6(J_n)
    return np.vstack([J[:3] + _hat(p_ne) @ J[3:], J[3:]])


def eej_hat_on_linear_rows(J_n, p_ne):
    """-p^ times the linear rows instead of the angular ones."""
    J = _J6(J_n)
    return np.vstack([J[:3] - _hat(p_ne) @ J[:3], J[3:]])


def eej_block_in_lower_corner(J_n, p_ne):
    """[[I, 0], [-p^, I]]: the block changes the angular rows."""
    J = _J6(J_n)
    return np.vstack([J[:3], J[3:] - _hat(p_ne) @ J[:3]])


def eej_angular_rows_dropped(J_n, p_ne):
    J = _J6(J_n)
    return J[:3] - _hat(p_ne) @ J[3:]


def eej_planar_shortcut(J_n, p_ne):
    """omega x p as if omega were along z: wz * (-py, px, 0)."""
    J = _J6(J_n)
    px, py, _ = _v(p_ne)
    return np.vstack([J[:3] + np.outer([-py, px, 0.0], J[5]), J[3:]])


def eej_cross_arguments_swapped(J_n, p_ne):
    """np.cross(p, omega) column by column."""
    J = _J6(J_n)
    extra = np.array([np.cross(_v(p_ne), J[3:, i]) for i in range(J.shape[1])]).T.reshape(3, -1)
    return np.vstack([J[:3] + extra, J[3:]])


def eej_right_block(J_n, p_ne):
    J = np.asarray(J_n, dtype=float)
    M = np.eye(6)
    M[:3, 3:] = -_hat(p_ne)
    return M @ J


def eej_right_columns(J_n, p_ne):
    J = np.array(J_n, dtype=float)
    for i in range(J.shape[1]):
        J[:3, i] = J[:3, i] + np.cross(J[3:, i], p_ne)
    return J


def _tool(dh, joint_types, q, p_tool, *, rotate="R", sign=-1.0, omega_first=False, absolute=False, frame=-1):
    J = jac_right_loop(dh, joint_types, q)
    T = fk_all(dh, joint_types, q)
    R = T[frame][:3, :3]
    p = {"R": R @ _v(p_tool), "RT": R.T @ _v(p_tool), "none": _v(p_tool)}[rotate]
    if absolute:
        p = T[-1][:3, 3] + p
    J = np.vstack([J[:3] + sign * _hat(p) @ J[3:], J[3:]])
    return np.vstack([J[3:], J[:3]]) if omega_first else J


def tool_not_rotated(dh, joint_types, q, p_tool):
    return _tool(dh, joint_types, q, p_tool, rotate="none")


def tool_plus_sign(dh, joint_types, q, p_tool):
    return _tool(dh, joint_types, q, p_tool, sign=1.0)


def tool_omega_first(dh, joint_types, q, p_tool):
    return _tool(dh, joint_types, q, p_tool, omega_first=True)


def tool_rotated_with_R_transposed(dh, joint_types, q, p_tool):
    return _tool(dh, joint_types, q, p_tool, rotate="RT")


def tool_rotated_with_frame_n_minus_1(dh, joint_types, q, p_tool):
    return _tool(dh, joint_types, q, p_tool, frame=-2)


def tool_point_position_as_lever(dh, joint_types, q, p_tool):
    """The tool point's position in frame 0 (x_p + R p_tool) used as the lever arm."""
    return _tool(dh, joint_types, q, p_tool, absolute=True)


def tool_right_composed(dh, joint_types, q, p_tool):
    R = fk_all(dh, joint_types, q)[-1][:3, :3]
    return eej_right_block(jac_right_vectorised(dh, joint_types, q), R @ np.asarray(p_tool, dtype=float))


def tool_right_columns(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    tip = T[-1][:3, 3] + T[-1][:3, :3] @ np.asarray(p_tool, dtype=float)
    cols = []
    for i, kind in enumerate(joint_types):
        z, p = T[i][:3, 2], T[i][:3, 3]
        cols.append(np.r_[np.cross(z, tip - p), z] if kind == "R" else np.r_[z, 0, 0, 0])
    return np.array(cols).T


# =============================================================================================
# 05 E_position, E_rotation, analytic_jacobian, representation_singular
# =============================================================================================


def _E_p_right(kind, x_p):
    a, b, c = _v(x_p)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        return np.array([[math.cos(b), math.sin(b), 0], [-math.sin(b) / a, math.cos(b) / a, 0], [0, 0, 1.0]])
    r, th, ph = a, b, c
    st, ct, sp_, cp = math.sin(th), math.cos(th), math.sin(ph), math.cos(ph)
    return np.array([[st * cp, st * sp_, ct], [ct * cp / r, ct * sp_ / r, -st / r], [-sp_ / (r * st), cp / (r * st), 0.0]])


def _dp_dx(kind, x_p):
    a, b, c = _v(x_p)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        return np.array([[math.cos(b), -a * math.sin(b), 0], [math.sin(b), a * math.cos(b), 0], [0, 0, 1.0]])
    r, th, ph = a, b, c
    return np.array([[math.sin(th) * math.cos(ph), r * math.cos(th) * math.cos(ph), -r * math.sin(th) * math.sin(ph)],
                     [math.sin(th) * math.sin(ph), r * math.cos(th) * math.sin(ph), r * math.sin(th) * math.cos(ph)],
                     [math.cos(th), -r * math.sin(th), 0.0]])


def ep_forward_matrix(kind, x_p):
    """d(x, y, z)/d(x_p) itself, not its inverse."""
    return _dp_dx(kind, x_p)


def ep_transposed(kind, x_p):
    return _E_p_right(kind, x_p).T


def ep_elevation_angle(kind, x_p):
    """Spherical theta taken from the x-y plane (latitude), not from the z axis."""
    if kind != "spherical":
        return _E_p_right(kind, x_p)
    r, th, ph = _v(x_p)
    return np.linalg.inv(np.array([[math.cos(th) * math.cos(ph), -r * math.sin(th) * math.cos(ph), -r * math.cos(th) * math.sin(ph)],
                                   [math.cos(th) * math.sin(ph), -r * math.sin(th) * math.sin(ph), r * math.cos(th) * math.cos(ph)],
                                   [math.sin(th), r * math.cos(th), 0.0]]))


def ep_cylindrical_without_one_over_rho(kind, x_p):
    """The phi row not divided by rho."""
    E = _E_p_right(kind, x_p)
    if kind == "cylindrical":
        E[1] = E[1] * _v(x_p)[0]
    return E


def ep_spherical_phi_row_without_sin(kind, x_p):
    """The phi row divided by r only, the sin(theta) forgotten."""
    E = _E_p_right(kind, x_p)
    if kind == "spherical":
        E[2] = E[2] * math.sin(_v(x_p)[1])
    return E


def ep_spherical_rows_in_r_phi_theta_order(kind, x_p):
    E = _E_p_right(kind, x_p)
    return E[[0, 2, 1]] if kind == "spherical" else E


def ep_right_formulas(kind, x_p):
    return _E_p_right(kind, x_p)


def ep_right_inverse(kind, x_p):
    return np.linalg.inv(_dp_dx(kind, x_p)).tolist()


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _B(kind, x_r, *, forget_alpha=False):
    al, be, _ = _v(x_r)
    first = np.eye(3) if forget_alpha else _rz(al)
    last = np.array([0.0, 0.0, 1.0]) if kind == "euler_zyz" else np.array([1.0, 0.0, 0.0])
    return np.column_stack([[0, 0, 1.0], _rz(al) @ [0, 1.0, 0], first @ _ry(be) @ last])


def _E_r_right(kind, x_r):
    if kind in ("euler_zyz", "euler_zyx"):
        return np.linalg.inv(_B(kind, x_r))
    if kind == "quaternion":
        x = np.asarray(x_r, dtype=float).reshape(4)
        eta, eps = x[0], x[1:]
        return 0.5 * np.vstack([-eps, eta * np.eye(3) - _hat(eps)])
    x = np.asarray(x_r, dtype=float).reshape(9)
    return -np.vstack([_hat(x[0:3]), _hat(x[3:6]), _hat(x[6:9])])


def er_B_not_inverted(kind, x_r):
    if kind in ("euler_zyz", "euler_zyx"):
        return _B(kind, x_r)
    return _E_r_right(kind, x_r)


def er_transposed(kind, x_r):
    E = _E_r_right(kind, x_r)
    return E.T if E.shape == (3, 3) else E


def er_body_frame_quaternion(kind, x_r):
    if kind != "quaternion":
        return _E_r_right(kind, x_r)
    x = np.asarray(x_r, dtype=float).reshape(4)
    return 0.5 * np.vstack([-x[1:], x[0] * np.eye(3) + _hat(x[1:])])


def er_direction_cosines_by_rows(kind, x_r):
    """R = x_r.reshape(3, 3) (row-major: the columns of R laid out as rows), then its columns used."""
    if kind != "direction_cosines":
        return _E_r_right(kind, x_r)
    R = np.asarray(x_r, dtype=float).reshape(3, 3)
    return -np.vstack([_hat(R[:, 0]), _hat(R[:, 1]), _hat(R[:, 2])])


def er_direction_cosines_sign(kind, x_r):
    """r_dot = r x omega: the blocks +skew(r_k)."""
    E = _E_r_right(kind, x_r)
    return -E if kind == "direction_cosines" else E


def er_quaternion_scalar_last(kind, x_r):
    """(eps1, eps2, eps3, eta): the scalar read from the end."""
    if kind != "quaternion":
        return _E_r_right(kind, x_r)
    x = np.asarray(x_r, dtype=float).reshape(4)
    eta, eps = x[3], x[:3]
    return 0.5 * np.vstack([-eps, eta * np.eye(3) - _hat(eps)])


def er_quaternion_no_half(kind, x_r):
    E = _E_r_right(kind, x_r)
    return 2 * E if kind == "quaternion" else E


def er_zyx_with_zyz_formula(kind, x_r):
    return _E_r_right("euler_zyz" if kind == "euler_zyx" else kind, x_r)


def er_current_axis_forgets_alpha(kind, x_r):
    """The third axis as Ry(beta) e, without the first turn Rz(alpha)."""
    if kind in ("euler_zyz", "euler_zyx"):
        return np.linalg.inv(_B(kind, x_r, forget_alpha=True))
    return _E_r_right(kind, x_r)


def er_quaternion_eta_sign(kind, x_r):
    """eta_dot = +eps . omega / 2."""
    E = _E_r_right(kind, x_r)
    if kind == "quaternion":
        E[0] = -E[0]
    return E


def er_right_inverse_of_B(kind, x_r):
    return _E_r_right(kind, x_r)


def er_right_closed_form(kind, x_r):
    if kind in ("euler_zyz", "euler_zyx"):
        a, b, _ = x_r
        ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
        if kind == "euler_zyz":
            return [[-ca * cb / sb, -sa * cb / sb, 1.0], [-sa, ca, 0.0], [ca / sb, sa / sb, 0.0]]
        return [[ca * sb / cb, sa * sb / cb, 1.0], [-sa, ca, 0.0], [ca / cb, sa / cb, 0.0]]
    if kind == "quaternion":
        eta, e1, e2, e3 = x_r
        return 0.5 * np.array([[-e1, -e2, -e3], [eta, e3, -e2], [-e3, eta, e1], [e2, -e1, eta]])
    R = np.asarray(x_r, dtype=float).reshape(3, 3).T  # x_r holds the columns
    return np.vstack([np.cross(R[:, k], np.eye(3)) for k in range(3)])  # row j: r_k x e_j


def _split(J0):
    J = np.asarray(J0, dtype=float).reshape(6, -1)
    return J[:3], J[3:]


def aj_halves_swapped(J0, E_p, E_r):
    top, bottom = _split(J0)
    return np.vstack([_a(E_p) @ bottom, _a(E_r) @ top])


def aj_E_transposed(J0, E_p, E_r):
    top, bottom = _split(J0)
    return np.vstack([_a(E_p).T @ top, _a(E_r).T @ bottom])


def aj_orientation_dropped(J0, E_p, E_r):
    return _a(E_p) @ _split(J0)[0]


def aj_inverse_of_E_p(J0, E_p, E_r):
    """Solved with E_p instead of multiplied by it."""
    top, bottom = _split(J0)
    return np.vstack([np.linalg.solve(_a(E_p), top), _a(E_r) @ bottom])


def aj_assumes_3x3_blocks(J0, E_p, E_r):
    """A 6 x 6 block matrix with 3 x 3 zero blocks: only works when E_r is 3 x 3."""
    Z = np.zeros((3, 3))
    return np.block([[_a(E_p), Z], [Z, _a(E_r)]]) @ np.asarray(J0, dtype=float)


def aj_elementwise(J0, E_p, E_r):
    """`*` for `@`."""
    top, bottom = _split(J0)
    return np.vstack([_a(E_p) * top, _a(E_r) * bottom])


def aj_right_blocks(J0, E_p, E_r):
    J0 = np.asarray(J0, dtype=float)
    return np.vstack([np.asarray(E_p, dtype=float) @ J0[:3], np.asarray(E_r, dtype=float) @ J0[3:]])


def aj_right_blockdiag(J0, E_p, E_r):
    E_p, E_r = np.asarray(E_p, dtype=float), np.asarray(E_r, dtype=float)
    k = E_r.shape[0]
    M = np.zeros((3 + k, 6))
    M[:3, :3], M[3:, 3:] = E_p, E_r
    return M @ np.asarray(J0, dtype=float)


def _beta(x_r):
    return float(np.asarray(x_r, dtype=float).reshape(-1)[1])


def rs_swapped(kind, x_r):
    if kind == "euler_zyz":
        return bool(abs(math.cos(_beta(x_r))) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(math.sin(_beta(x_r))) < 1e-9)
    return False


def rs_exactly_zero(kind, x_r):
    if kind == "euler_zyz":
        return bool(math.sin(_beta(x_r)) == 0)
    if kind == "euler_zyx":
        return bool(math.cos(_beta(x_r)) == 0)
    return False


def rs_isclose(kind, x_r):
    """np.isclose(..., 0): an absolute tolerance of 1e-8, not 1e-9."""
    if kind == "euler_zyz":
        return bool(np.isclose(np.sin(_beta(x_r)), 0))
    if kind == "euler_zyx":
        return bool(np.isclose(np.cos(_beta(x_r)), 0))
    return False


def rs_loose_tolerance(kind, x_r):
    if kind == "euler_zyz":
        return bool(abs(math.sin(_beta(x_r))) < 1e-6)
    if kind == "euler_zyx":
        return bool(abs(math.cos(_beta(x_r))) < 1e-6)
    return False


def rs_listed_angles(kind, x_r):
    """beta compared with the angles the text lists (0, pi; +-pi/2), not sin or cos: 3 pi/2 is missed."""
    beta = _beta(x_r)
    if kind == "euler_zyz":
        return bool(min(abs(beta), abs(abs(beta) - math.pi)) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(abs(beta) - math.pi / 2) < 1e-9)
    return False


def rs_one_branch_only(kind, x_r):
    """beta = 0 for ZYZ and beta = +pi/2 for ZYX only."""
    if kind == "euler_zyz":
        return bool(abs(_beta(x_r)) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(_beta(x_r) - math.pi / 2) < 1e-9)
    return False


def rs_quaternion_eta_zero(kind, x_r):
    """A quaternion called singular where eta = 0."""
    if kind == "quaternion":
        return bool(abs(float(np.asarray(x_r, dtype=float).reshape(-1)[0])) < 1e-9)
    return rs_right(kind, x_r)


def rs_beta_from_first_entry(kind, x_r):
    """x_r[0] read as beta."""
    b = float(np.asarray(x_r, dtype=float).reshape(-1)[0])
    if kind == "euler_zyz":
        return bool(abs(math.sin(b)) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(math.cos(b)) < 1e-9)
    return False


def rs_tight_tolerance(kind, x_r):
    """1e-12 for 1e-9."""
    if kind == "euler_zyz":
        return bool(abs(math.sin(_beta(x_r))) < 1e-12)
    if kind == "euler_zyx":
        return bool(abs(math.cos(_beta(x_r))) < 1e-12)
    return False


def rs_right(kind, x_r):
    if kind == "euler_zyz":
        return bool(abs(math.sin(_beta(x_r))) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(math.cos(_beta(x_r))) < 1e-9)
    return False


def rs_right_numpy_bool(kind, x_r):
    alpha, beta, gamma = np.asarray(x_r, dtype=float)[:3]
    f = {"euler_zyz": np.sin, "euler_zyx": np.cos}.get(kind)
    return np.abs(f(beta)) < 1e-9 if f is not None else np.False_


# =============================================================================================
# 06 jacobian_determinant, singular_conditions, is_singular, lost_direction, manipulability
# =============================================================================================


def det_diagonal_product(J):
    J = sp.Matrix(J)
    return sp.prod([J[i, i] for i in range(J.rows)])


def det_two_by_two_formula(J):
    """ad - bc, whatever the size."""
    J = sp.Matrix(J)
    return J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]


def det_laplace_all_plus(J):
    """Expansion along the first row without the alternating signs."""
    J = sp.Matrix(J)
    if J.rows == 1:
        return J[0, 0]
    return sum(J[0, c] * det_laplace_all_plus(J.minor_submatrix(0, c)) for c in range(J.cols))


def det_constants_dropped(J):
    """Only the factors in q kept (the singular condition, not the determinant)."""
    _, factors = sp.factor_list(sp.expand_trig(sp.Matrix(J).det()))
    return sp.Mul(*[f**k for f, k in factors])


def det_absolute_value(J):
    return sp.Abs(sp.Matrix(J).det())


def det_right_method(J):
    return sp.Matrix(J).det()


def det_right_laplace(J):
    J = sp.Matrix(J)
    if J.rows == 1:
        return J[0, 0]
    return sum((-1) ** c * J[0, c] * det_right_laplace(J.minor_submatrix(0, c)) for c in range(J.cols))


def _factors_in_q(J, q):
    det = sp.expand_trig(sp.Matrix(J).det())
    if det == 0:
        return None
    _, factors = sp.factor_list(det)
    return [f for f, _ in factors if f.free_symbols & set(q)]


def sc_missing_set(J, q):
    """Only the first factor in q."""
    found = _factors_in_q(J, q)
    return [sp.Integer(0)] if found is None else found[:1]


def sc_zero_det_empty(J, q):
    """An identically zero determinant has no factor in q: an empty list."""
    return _factors_in_q(J, q) or []


def sc_constant_det_everywhere(J, q):
    """No factor in q read as 'singular everywhere'."""
    return _factors_in_q(J, q) or [sp.Integer(0)]


def sc_solutions_for_q(J, q):
    """The joint values that zero a one-joint factor (sin(q2) = 0 gives [0, pi]) returned as 'conditions'."""
    factors = _factors_in_q(J, q)
    if factors is None:
        return [sp.Integer(0)]
    found = []
    for f in factors:
        joints = sorted(f.free_symbols & set(q), key=str)
        found += [sp.sympify(v) for v in sp.solve(f, joints[0])] if len(joints) == 1 else [f]
    return found


def sc_hard_coded_2r(J, q):
    """The 2R answer, [sin(q2)], for every arm."""
    return [sp.sin(q[1])]


def sc_leading_minor(J, q):
    """The determinant of the top-left 2 x 2 block."""
    J = sp.Matrix(J)
    det = sp.simplify(J[:2, :2].det())
    return [sp.Integer(0)] if det == 0 else ([] if not det.free_symbols else [det])


def sc_right_reference_style(J, q):
    found = _factors_in_q(J, q)
    return [sp.Integer(0)] if found is None else found


def sc_factor_args(J, q):
    """The arguments of the factored determinant, as if it were always a product with a constant
    in front: det = sin(q2) alone gives [q2], and the set q2 = pi is lost."""
    det = sp.factor(sp.simplify(sp.Matrix(J).det()))
    if det == 0:
        return [sp.Integer(0)]
    return [a for a in det.args if a.free_symbols & set(q)]


def sc_right_plain_zero(J, q):
    """As the text says it, with a plain Python 0 for an identically-zero determinant."""
    det = sp.simplify(sp.Matrix(J).det())
    if det == 0:
        return [0]
    _, factors = sp.factor_list(sp.factor(det))
    return [f for f, _ in factors if f.free_symbols & set(q)]


def sc_right_whole_determinant(J, q):
    """The determinant itself (constant factors and all): the same zero set."""
    det = sp.expand(sp.expand_trig(sp.Matrix(J).det()))
    if det == 0:
        return [sp.Integer(0)]
    if not det.free_symbols:
        return []
    return [det]


def _svals(J):
    return np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)


def sing_det_exactly_zero(J, tol=1e-9):
    return bool(np.linalg.det(np.asarray(J, dtype=float)) == 0)


def sing_abs_det(J, tol=1e-9):
    return bool(abs(np.linalg.det(np.asarray(J, dtype=float))) < tol)


def sing_matrix_rank(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.matrix_rank(J) < min(J.shape))


def sing_tol_ignored(J, tol=1e-9):
    return bool(_svals(J)[-1] < 1e-9)


def sing_det_JJt(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.det(J @ J.T) < tol)


def sing_largest_singular_value(J, tol=1e-9):
    return bool(_svals(J)[0] < tol)


def sing_relative(J, tol=1e-9):
    s = _svals(J)
    return bool(s[-1] < tol * s[0])


def sing_condition_number(J, tol=1e-9):
    return bool(np.linalg.cond(np.asarray(J, dtype=float)) > 1 / tol)


def sing_eigenvalues(J, tol=1e-9):
    """Eigenvalues for singular values."""
    return bool(np.abs(np.linalg.eigvals(np.asarray(J, dtype=float))).min() < tol)


def sing_JtJ(J, tol=1e-9):
    """The singular values of J^T J (n x n): a wide J always has zeros there."""
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.svd(J.T @ J, compute_uv=False)[-1] < tol)


def sing_returns_the_number(J, tol=1e-9):
    return float(_svals(J)[-1])


def sing_abs_det_when_square(J, tol=1e-9):
    """|det J| < tol for a square J, the singular values only for a wide one."""
    J = np.asarray(J, dtype=float)
    if J.shape[0] == J.shape[1]:
        return bool(abs(np.linalg.det(J)) < tol)
    return bool(np.linalg.svd(J, compute_uv=False)[-1] < tol)


def sing_smallest_eigenvalue(J, tol=1e-9):
    """The smallest |eigenvalue| of a square J for its smallest singular value."""
    J = np.asarray(J, dtype=float)
    if J.shape[0] == J.shape[1]:
        return bool(np.abs(np.linalg.eigvals(J)).min() < tol)
    return bool(np.linalg.svd(J, compute_uv=False)[-1] < tol)


def sing_right_svd(J, tol=1e-9):
    return bool(np.linalg.svd(J, compute_uv=False).min() < tol)


def sing_right_numpy_bool(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    _, s, _ = np.linalg.svd(J)
    return s[min(J.shape) - 1] < tol


def ld_right_singular_vector(J):
    return np.linalg.svd(np.asarray(J, dtype=float))[2][-1]


def ld_row_of_U(J):
    return np.linalg.svd(np.asarray(J, dtype=float))[0][-1]


def ld_largest_singular_value(J):
    return np.linalg.svd(np.asarray(J, dtype=float))[0][:, 0]


def ld_perpendicular_to_first_column(J):
    """The planar shortcut: (-J[1, 0], J[0, 0]), not normalised."""
    J = np.asarray(J, dtype=float)
    return np.array([-J[1, 0], J[0, 0]])


def ld_svd_of_transpose(J):
    """svd(J.T)'s U: that is J's V."""
    return np.linalg.svd(np.asarray(J, dtype=float).T)[0][:, -1]


def ld_column_n_of_U(J):
    """U[:, n-1] with n the number of joints (columns of J), not m."""
    J = np.asarray(J, dtype=float)
    return np.linalg.svd(J)[0][:, J.shape[1] - 1]


def ld_right_U(J):
    U, _, _ = np.linalg.svd(np.asarray(J, dtype=float))
    return U[:, -1]


def ld_right_eigh(J):
    J = np.asarray(J, dtype=float)
    _, vectors = np.linalg.eigh(J @ J.T)
    return list(-vectors[:, 0])


def man_literal_sqrt(J):
    J = np.asarray(J, dtype=float)
    with np.errstate(invalid="ignore"):
        return float(np.sqrt(np.linalg.det(J @ J.T)))


def man_sqrt_abs(J):
    """abs() to keep the square root real: sqrt(|rounding|) is far from 0."""
    J = np.asarray(J, dtype=float)
    return float(np.sqrt(abs(np.linalg.det(J @ J.T))))


def man_abs_det(J):
    return float(abs(np.linalg.det(np.asarray(J, dtype=float))))


def man_signed_det(J):
    J = np.asarray(J, dtype=float)
    if J.shape[0] == J.shape[1]:
        return float(np.linalg.det(J))
    return float(np.prod(_svals(J)))


def man_no_square_root(J):
    J = np.asarray(J, dtype=float)
    return float(np.prod(_svals(J) ** 2))


def man_smallest_singular_value(J):
    return float(_svals(J)[-1])


def man_JtJ(J):
    """sqrt(det(J^T J)): n x n, zero for every wide J."""
    J = np.asarray(J, dtype=float)
    return float(np.sqrt(max(np.linalg.det(J.T @ J), 0.0)))


def man_eigenvalues_clipped(J):
    """The eigenvalues of J J^T, negative rounding clipped to 0: sqrt(positive rounding) is far from 0."""
    J = np.asarray(J, dtype=float)
    return float(np.sqrt(np.prod(np.clip(np.linalg.eigvalsh(J @ J.T), 0.0, None))))


def man_right_product(J):
    return float(np.prod(np.linalg.svd(J, compute_uv=False)))


def man_right_qr(J):
    """J^T = Q R: det(J J^T) = det(R^T R), so the manipulability is |product of R's diagonal|."""
    R = np.linalg.qr(np.asarray(J, dtype=float).T)[1]
    return np.abs(np.prod(np.diag(R)))


# =============================================================================================

WRONG = {
    "skew": [skew_transposed, skew_no_minus_signs, skew_one_sign_wrong, skew_indices_shifted, skew_cross_rows,
             skew_of_unit_vector],
    "unskew": [unskew_upper_triangle, unskew_one_entry_wrong, unskew_reading_order, unskew_first_column,
               unskew_difference_not_halved, unskew_reversed],
    "point_velocity": [pv_cross_reversed, pv_no_v_rel, pv_no_v_a, pv_if_v_rel, pv_cross_dropped_with_v_rel,
                       pv_lists_added],
    "point_velocity_in_base": [pvb_p_not_rotated, pvb_R_transposed, pvb_cross_reversed, pvb_v_rel_not_rotated,
                               pvb_computed_in_A_then_rotated, pvb_row_vector_times_R, pvb_if_v_rel,
                               pvb_omega_rotated_too],
    "propagate_velocities": [prop_R_not_transposed, prop_z_added_before_converting, prop_no_prismatic_term,
                             prop_no_revolute_term, prop_new_omega_in_cross, prop_cross_with_frames_mixed,
                             prop_q_not_added,
                             prop_q_always_on_theta, prop_v_and_omega_swapped, prop_rows_off_by_one],
    "tip_twist": [tip_left_in_frame_n, tip_omega_first, tip_rotated_with_R_transposed, tip_omega_left_in_frame_n,
                  tip_previous_frame_rotation, tip_last_link_rotation_only],
    "jacobian_by_differentiation": [diff_transposed, diff_sorted_q, diff_own_symbols, diff_every_free_symbol,
                                    diff_columns_are_rows, diff_only_first_row],
    "p_in_vectors": [pin_p_0i, pin_reversed, pin_from_previous_frame, pin_in_frame_i, pin_consecutive_links,
                     pin_transposed],
    "basic_jacobian": [jac_omega_first, jac_p_0i, jac_z_previous, jac_cross_reversed, jac_prismatic_dropped,
                       jac_z_from_third_row, jac_prismatic_spins, jac_every_joint_revolute,
                       jac_lever_from_previous_frame],
    "change_jacobian_frame": [cjf_R_transposed, cjf_linear_rows_only, cjf_angular_rows_only, cjf_kron_the_wrong_way,
                              cjf_halves_swapped, cjf_R_and_R_transposed],
    "skew_in_frame": [sif_other_way, sif_transposed, sif_transposed_other_way, sif_one_side, sif_no_transpose,
                      sif_elementwise],
    "end_effector_jacobian": [eej_plus_sign, eej_hat_on_linear_rows, eej_block_in_lower_corner,
                              eej_angular_rows_dropped, eej_planar_shortcut, eej_cross_arguments_swapped],
    "tool_jacobian": [tool_not_rotated, tool_plus_sign, tool_omega_first, tool_rotated_with_R_transposed,
                      tool_rotated_with_frame_n_minus_1, tool_point_position_as_lever],
    "E_position": [ep_forward_matrix, ep_transposed, ep_elevation_angle, ep_cylindrical_without_one_over_rho,
                   ep_spherical_phi_row_without_sin, ep_spherical_rows_in_r_phi_theta_order],
    "E_rotation": [er_B_not_inverted, er_transposed, er_body_frame_quaternion, er_direction_cosines_by_rows,
                   er_direction_cosines_sign, er_quaternion_scalar_last, er_quaternion_no_half,
                   er_zyx_with_zyz_formula, er_current_axis_forgets_alpha, er_quaternion_eta_sign],
    "analytic_jacobian": [aj_halves_swapped, aj_E_transposed, aj_orientation_dropped, aj_inverse_of_E_p,
                          aj_assumes_3x3_blocks, aj_elementwise],
    "representation_singular": [rs_swapped, rs_listed_angles, rs_exactly_zero, rs_isclose, rs_loose_tolerance, rs_one_branch_only,
                                rs_quaternion_eta_zero, rs_beta_from_first_entry, rs_tight_tolerance],
    "jacobian_determinant": [det_diagonal_product, det_two_by_two_formula, det_laplace_all_plus,
                             det_constants_dropped, det_absolute_value],
    "singular_conditions": [sc_missing_set, sc_zero_det_empty, sc_constant_det_everywhere, sc_solutions_for_q,
                            sc_hard_coded_2r, sc_leading_minor, sc_factor_args],
    "is_singular": [sing_det_exactly_zero, sing_abs_det, sing_matrix_rank, sing_tol_ignored, sing_det_JJt,
                    sing_largest_singular_value, sing_relative, sing_condition_number, sing_eigenvalues, sing_JtJ,
                    sing_returns_the_number, sing_abs_det_when_square, sing_smallest_eigenvalue],
    "lost_direction": [ld_right_singular_vector, ld_row_of_U, ld_largest_singular_value,
                       ld_perpendicular_to_first_column, ld_svd_of_transpose, ld_column_n_of_U],
    "manipulability": [man_literal_sqrt, man_sqrt_abs, man_abs_det, man_signed_det, man_no_square_root,
                       man_smallest_singular_value, man_JtJ, man_eigenvalues_clipped],
}

RIGHT = {
    "skew": [skew_right_explicit, skew_right_by_cross, skew_right_as_list],
    "unskew": [unskew_right_entries, unskew_right_antisymmetric_part],
    "point_velocity": [pv_right_direct, pv_right_skew],
    "point_velocity_in_base": [pvb_right_direct, pvb_right_reusing_point_velocity],
    "propagate_velocities": [prop_right_loop, prop_right_from_the_base_frame],
    "tip_twist": [tip_right_rotated, tip_right_by_jacobian],
    "jacobian_by_differentiation": [diff_right_jacobian, diff_right_loops],
    "p_in_vectors": [pin_right_broadcast, pin_right_loop],
    "basic_jacobian": [jac_right_loop, jac_right_vectorised],
    "change_jacobian_frame": [cjf_right_blocks, cjf_right_kron],
    "skew_in_frame": [sif_right_product, sif_right_via_vector],
    "end_effector_jacobian": [eej_right_block, eej_right_columns],
    "tool_jacobian": [tool_right_composed, tool_right_columns],
    "E_position": [ep_right_formulas, ep_right_inverse],
    "E_rotation": [er_right_inverse_of_B, er_right_closed_form],
    "analytic_jacobian": [aj_right_blocks, aj_right_blockdiag],
    "representation_singular": [rs_right, rs_right_numpy_bool],
    "jacobian_determinant": [det_right_method, det_right_laplace],
    "singular_conditions": [sc_right_reference_style, sc_right_whole_determinant, sc_right_plain_zero],
    "is_singular": [sing_right_svd, sing_right_numpy_bool],
    "lost_direction": [ld_right_U, ld_right_eigh],
    "manipulability": [man_right_product, man_right_qr],
}

WRONG_CASES = [(t, f) for t, fs in WRONG.items() for f in fs]
RIGHT_CASES = [(t, f) for t, fs in RIGHT.items() for f in fs]


def test_every_graded_task_has_five_wrong_answers_and_two_right_ones():
    assert sorted(WRONG) == sorted(TASKS) == sorted(RIGHT)
    for name in TASKS:
        assert len(WRONG[name]) >= 5, name
        assert len(RIGHT[name]) >= 2, name


@pytest.mark.parametrize("task_name", sorted(TASKS))
def test_the_reference_passes_its_public_check(task_name):
    report = public_report(task_name, TASKS[task_name].reference)
    assert report.startswith("✓"), report


@pytest.mark.parametrize("task_name,func", RIGHT_CASES, ids=[f"{t}-{f.__name__}" for t, f in RIGHT_CASES])
def test_a_right_answer_in_another_style_passes_the_public_check(task_name, func):
    report = public_report(task_name, func)
    assert report.startswith("✓"), report


@pytest.mark.parametrize("task_name,func", WRONG_CASES, ids=[f"{t}-{f.__name__}" for t, f in WRONG_CASES])
def test_a_wrong_answer_fails_the_public_check(task_name, func):
    report = public_report(task_name, func)
    assert not report.startswith("✓") and report.startswith("✗"), report


@pytest.mark.parametrize("task_name,func", WRONG_CASES, ids=[f"{t}-{f.__name__}" for t, f in WRONG_CASES])
def test_a_wrong_answer_loses_hidden_points_for_every_student(task_name, func):
    seeds = SYMBOLIC_SEEDS if task_name in SYMBOLIC else SEEDS
    full_marks = [seed for seed in seeds if not loses_a_hidden_case(task_name, seed, func)]
    assert not full_marks, f"{func.__name__} gets full marks on {task_name} for seeds {full_marks}"


@pytest.mark.parametrize("task_name,func", RIGHT_CASES, ids=[f"{t}-{f.__name__}" for t, f in RIGHT_CASES])
def test_a_right_answer_in_another_style_passes_hidden_grading(task_name, func):
    """The right answers above are right: they keep every hidden point of a student."""
    assert not loses_a_hidden_case(task_name, 0, func)


def test_the_public_boundary_cases_are_what_their_labels_say():
    """The numbers the notebook text promises: a square singular J whose determinant is tiny but
    not 0.0, a 3-row J whose U is not symmetric (a row of U is not a lost direction), a singular J
    whose det(J J^T) is far enough from 0 that its square root is beyond atol."""
    singular_square = np.asarray(TASKS["is_singular"].public()[0].args[0], dtype=float)
    assert singular_square.shape == (2, 2) and 0 < abs(np.linalg.det(singular_square)) < 1e-15
    for case in TASKS["lost_direction"].public()[1:]:
        J = np.asarray(case.args[0], dtype=float)
        U = np.linalg.svd(J)[0]
        assert J.shape[0] == 3 and np.linalg.norm(J.T @ U[-1]) > 1e-3, case.label
    large = np.asarray(TASKS["manipulability"].public()[-1].args[0], dtype=float)
    assert np.linalg.svd(large, compute_uv=False)[-1] < 1e-14
    assert np.sqrt(abs(np.linalg.det(large @ large.T))) > 1e-8
    tol_case = TASKS["is_singular"].public()[-1]
    sigma = np.linalg.svd(np.asarray(tol_case.args[0], dtype=float), compute_uv=False)
    assert sigma[-1] < tol_case.kwargs["tol"] < sigma[0] / sigma[-1] * tol_case.kwargs["tol"]
