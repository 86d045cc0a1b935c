"""Skew matrices, frame changes, moved reference points and point velocities.

Independence: every expected value is either an identity that holds for *any* correct
implementation (skew(w) p = w x p via np.cross, R skew(a) R^T = skew(R a), det and singular values
invariant under rotations), a finite difference of a motion built here (Rodrigues' formula, the
local FD helpers on fk_all), or a hand-derivable number.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from refcheck_helpers import (
    PI,
    central_diff,
    fd_twist,
    random_q,
    random_robot,
    random_rotation,
    robot_cases,
    rodrigues,
    skew_local,
    some_rotations,
)
from reference import (
    E_position,
    E_rotation,
    analytic_jacobian,
    basic_jacobian,
    lost_direction,
    p_in_vectors,
    tip_twist,
    tool_jacobian,
    change_jacobian_frame,
    end_effector_jacobian,
    fk_all,
    point_velocity,
    point_velocity_in_base,
    propagate_velocities,
    skew,
    skew_in_frame,
    unskew,
)

RNG_SEED = 3
TOL = dict(rtol=1e-12, atol=1e-12)  # pure algebra: only round-off separates the two sides


def vectors(seed: int, count: int, scale: float = 2.0):
    rng = np.random.default_rng(seed)
    special = [np.zeros(3), np.array([1.0, 0, 0]), np.array([0, -1.0, 0]), np.array([0, 0, 3.0])]
    return special + [rng.uniform(-scale, scale, 3) for _ in range(count)]


# --- skew / unskew ---------------------------------------------------------------------------


@pytest.mark.parametrize("k", range(10))
def test_skew_is_the_cross_product(k):
    rng = np.random.default_rng(k)
    w = vectors(k, 10)[k]
    S = skew(w)
    assert S.shape == (3, 3) and S.dtype == np.float64
    np.testing.assert_array_equal(S, -S.T)
    for p in rng.uniform(-3, 3, (5, 3)):
        np.testing.assert_allclose(S @ p, np.cross(w, p), **TOL)


def test_skew_hand_derived():
    np.testing.assert_array_equal(skew([1, 2, 3]), [[0, -3, 2], [3, 0, -1], [-2, 1, 0]])


@pytest.mark.parametrize("w", vectors(11, 8))
def test_unskew_inverts_skew(w):
    out = unskew(skew(w))
    assert out.shape == (3,) and out.dtype == np.float64
    np.testing.assert_allclose(out, w, **TOL)
    np.testing.assert_allclose(skew(unskew(skew_local(w))), skew_local(w), **TOL)


@pytest.mark.parametrize("S", [np.eye(3), np.ones((3, 3)), skew_local([1, 2, 3]) + np.diag([0, 0, 1e-3]),
                               [[0, 1, 0], [1, 0, 0], [0, 0, 0]]], ids=["I", "ones", "diag", "symmetric"])
def test_unskew_rejects_non_skew(S):
    with pytest.raises(ValueError, match=r"\bS\b"):
        unskew(S)


# --- rotations and skew matrices -------------------------------------------------------------


@pytest.mark.parametrize("k", range(12))
def test_rotated_skew_is_skew_of_rotated_vector(k):
    """R skew(a) R^T = skew(R a) for rotations (uniform ones, the identity and half turns)."""
    rng = np.random.default_rng(100 + k)
    R = some_rotations(rng, 8)[k]
    a = rng.uniform(-2, 2, 3)
    np.testing.assert_allclose(R @ skew(a) @ R.T, skew(R @ a), **TOL)
    np.testing.assert_allclose(skew_in_frame(R, skew(a)), skew(R @ a), **TOL)
    np.testing.assert_allclose(skew_in_frame(R, skew_local(a)), skew_local(R @ a), **TOL)


def test_skew_in_frame_hand_derived():
    """Turn 90 degrees about z: skew(x) becomes skew(y)."""
    Rz = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    np.testing.assert_allclose(skew_in_frame(Rz, skew([1, 0, 0])), skew_local([0, 1, 0]), atol=1e-15)


def test_skew_in_frame_is_a_similarity_for_non_skew_input_too():
    """The curriculum's formula R S R^T, checked on a general matrix (it is not skew-only algebra)."""
    rng = np.random.default_rng(8)
    R, S = random_rotation(rng), rng.standard_normal((3, 3))
    out = skew_in_frame(R, S)
    np.testing.assert_allclose(out @ R, R @ S, **TOL)  # same map, in frame a


# --- Jacobians in other frames / of other points ---------------------------------------------


@pytest.mark.parametrize("seed", range(8))
def test_change_jacobian_frame_preserves_det_of_square_jacobian(seed):
    rng = np.random.default_rng(seed)
    dh, jt = random_robot(rng, n=6, family="R" if seed % 2 else "mixed")
    J = basic_jacobian(dh, jt, random_q(rng, jt))
    R = random_rotation(rng)
    J_a = change_jacobian_frame(J, R)
    assert J_a.shape == (6, 6)
    np.testing.assert_allclose(np.linalg.det(J_a), np.linalg.det(J), rtol=1e-9, atol=1e-12)
    # and it is not the identity map: the columns really were rotated
    np.testing.assert_allclose(J_a[:3], R @ J[:3], **TOL)
    np.testing.assert_allclose(J_a[3:], R @ J[3:], **TOL)


@pytest.mark.parametrize("case", robot_cases(seed=21, count=18), ids=lambda c: c[1])
def test_change_jacobian_frame_preserves_singular_values(case):
    dh, jt, q = case
    J = basic_jacobian(dh, jt, q)
    R = random_rotation(np.random.default_rng(len(q)))
    np.testing.assert_allclose(np.linalg.svd(change_jacobian_frame(J, R), compute_uv=False),
                               np.linalg.svd(J, compute_uv=False), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("case", robot_cases(seed=22, count=18), ids=lambda c: c[1])
def test_change_jacobian_frame_to_frame_n_matches_fd(case):
    """^nJ qd = [R_n0 v; R_n0 omega] with [v; omega] by finite differences of fk_all."""
    dh, jt, q = case
    qd = np.random.default_rng(len(q) + 7).uniform(-1, 1, len(q))
    R_0n = fk_all(dh, jt, q)[-1][:3, :3]
    twist = fd_twist(dh, jt, q, qd)
    J_n = change_jacobian_frame(basic_jacobian(dh, jt, q), R_0n.T)
    np.testing.assert_allclose(J_n @ qd, np.concatenate([R_0n.T @ twist[:3], R_0n.T @ twist[3:]]),
                               rtol=1e-7, atol=1e-9)
    # which is also what velocity propagation gives for the last link, in its own frame
    omega, v = propagate_velocities(dh, jt, q, qd)
    np.testing.assert_allclose(J_n @ qd, np.concatenate([v[-1], omega[-1]]), rtol=1e-7, atol=1e-9)


def test_change_jacobian_frame_hand_derived():
    Rz = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    out = change_jacobian_frame([[1], [0], [0], [0], [1], [0]], Rz)
    np.testing.assert_allclose(out[:, 0], [0, 1, 0, -1, 0, 0], atol=1e-15)


@pytest.mark.parametrize("seed", range(8))
def test_end_effector_jacobian_preserves_det(seed):
    """Moving the reference point is a unimodular (block-triangular) map: det unchanged."""
    rng = np.random.default_rng(50 + seed)
    dh, jt = random_robot(rng, n=6, family="R" if seed % 2 else "mixed")
    J = basic_jacobian(dh, jt, random_q(rng, jt))
    J_e = end_effector_jacobian(J, rng.uniform(-1, 1, 3))
    np.testing.assert_allclose(np.linalg.det(J_e), np.linalg.det(J), rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(J_e[3:], J[3:])  # the angular rows do not change


@pytest.mark.parametrize("case", robot_cases(seed=23, count=18), ids=lambda c: c[1])
def test_end_effector_jacobian_matches_fd_of_the_moved_point(case):
    """The point p_0n + p_ne, p_ne fixed to link n (so it turns with it), differentiated."""
    dh, jt, q = case
    n = len(q)
    rng = np.random.default_rng(n + 30)
    p_ne = rng.uniform(-1, 1, 3)  # in frame 0, at q
    T0 = fk_all(dh, jt, q)[-1]
    p_body = T0[:3, :3].T @ p_ne  # the same point in frame n

    J_e = end_effector_jacobian(basic_jacobian(dh, jt, q), p_ne)
    for i in range(n):
        e_i = np.eye(n)[i]

        def point(t):
            T = fk_all(dh, jt, q + t * e_i)[-1]
            return T[:3, 3] + T[:3, :3] @ p_body

        np.testing.assert_allclose(J_e[:3, i], central_diff(point), rtol=1e-7, atol=1e-9, err_msg=f"column {i}")
        np.testing.assert_allclose(J_e[3:, i], fd_twist(dh, jt, q, e_i)[3:], rtol=1e-7, atol=1e-9)


def test_end_effector_jacobian_hand_derived():
    """Pure spin about z, point 1 m along x: it moves along +y."""
    out = end_effector_jacobian([[0], [0], [0], [0], [0], [1]], [1, 0, 0])
    np.testing.assert_allclose(out[:, 0], [0, 1, 0, 0, 0, 1], atol=1e-15)


# --- point velocities ------------------------------------------------------------------------


def moving_point(v_a, omega, p_a0, R0, p_body0, u):
    """P(t) = p_a(t) + R(t) p_body(t): frame A translating at v_a and spinning at omega (spatial),
    R(t) = exp(t skew(omega)) R0, and P moving in A at u (A-coordinates)."""

    def P(t):
        return p_a0 + t * v_a + rodrigues(t * omega) @ R0 @ (p_body0 + t * u)

    return P


@pytest.mark.parametrize("k", range(16))
def test_point_velocity_against_fd_of_a_rigid_motion(k):
    rng = np.random.default_rng(200 + k)
    v_a, omega, p_a0, p_body0, u = (rng.uniform(-1, 1, 3) for _ in range(5))
    R0 = some_rotations(rng, 12)[k]
    with_rel = k % 2 == 0
    if not with_rel:
        u = np.zeros(3)
    expected = central_diff(moving_point(v_a, omega, p_a0, R0, p_body0, u))
    p0 = R0 @ p_body0  # from A's origin to P, in the base
    got = point_velocity(v_a, omega, p0, R0 @ u if with_rel else None)
    assert got.shape == (3,) and got.dtype == np.float64
    np.testing.assert_allclose(got, expected, rtol=1e-8, atol=1e-10)
    got_b = point_velocity_in_base(R0, v_a, omega, p_body0, u if with_rel else None)
    np.testing.assert_allclose(got_b, expected, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("k", range(12))
def test_point_velocity_in_base_is_point_velocity_of_rotated_data(k):
    rng = np.random.default_rng(300 + k)
    R = some_rotations(rng, 8)[k]
    v_a, omega, p_a, v_rel = (rng.uniform(-2, 2, 3) for _ in range(4))
    np.testing.assert_allclose(point_velocity_in_base(R, v_a, omega, p_a, v_rel),
                               point_velocity(v_a, omega, R @ p_a, R @ v_rel), **TOL)
    np.testing.assert_allclose(point_velocity_in_base(R, v_a, omega, p_a),
                               point_velocity(v_a, omega, R @ p_a, np.zeros(3)), **TOL)


def test_point_velocity_literal_formula_and_none():
    v_a, omega, p, v_rel = [0.1, -0.2, 0.3], [0.0, 0.0, 2.0], [1.0, 0.0, 0.0], [0.0, 0.0, 5.0]
    np.testing.assert_allclose(point_velocity(v_a, omega, p, v_rel), [0.1, 1.8, 5.3], atol=1e-15)
    np.testing.assert_array_equal(point_velocity(v_a, omega, p), point_velocity(v_a, omega, p, [0, 0, 0]))
    np.testing.assert_allclose(point_velocity(v_a, omega, p), [0.1, 1.8, 0.3], atol=1e-15)


def test_point_velocity_in_base_hand_derived():
    """A is B turned 90 degrees about z; P is 1 m along x_A = y_B; spin about z moves it along -x_B;
    P sliding along x_A at 1 m/s adds +y_B."""
    R_ba = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    np.testing.assert_allclose(point_velocity_in_base(R_ba, [0, 0, 0], [0, 0, 1], [1, 0, 0]), [-1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(point_velocity_in_base(R_ba, [0, 0, 0], [0, 0, 1], [1, 0, 0], [1, 0, 0]),
                               [-1, 1, 0], atol=1e-15)


# --- array-likes in, float64 out; bad shapes named -------------------------------------------


def test_numeric_functions_accept_lists_and_tuples():
    R_list = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    outs = [
        skew((1, 2, 3)),
        unskew([[0, -3, 2], [3, 0, -1], [-2, 1, 0]]),
        point_velocity((0, 0, 0), [0, 0, 1], (1, 0, 0)),
        point_velocity_in_base(R_list, (0, 0, 0), (0, 0, 1), [1, 0, 0], (0, 0, 0)),
        skew_in_frame(tuple(map(tuple, R_list)), [[0, 0, 0], [0, 0, -1], [0, 1, 0]]),
        change_jacobian_frame([[1, 0], [0, 0], [0, 0], [0, 0], [0, 0], [1, 1]], R_list),
        end_effector_jacobian([[0], [0], [0], [0], [0], [1]], (1, 0, 0)),
        basic_jacobian(((0, 0, 0, 0), (0, 1, 0, 0)), "RR", (0, 0)),
        basic_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], ["R", "R"], [0, 0]),
    ]
    dh, jt, q = ((0, 0, 0, 0), (PI / 2, 0.5, 0, 0), (0, 1, 0, 0)), ("R", "P", "R"), (0.1, 0.2, 0.3)
    omega, v = propagate_velocities(dh, jt, q, [1, 0, 1])
    outs += [
        omega, v,
        tip_twist(dh, jt, q, (1, 0, 1)),
        p_in_vectors(list(dh), "RPR", list(q)),
        tool_jacobian(dh, "RPR", q, (0, 0, 1)),
        fk_all(dh, "RPR", q),
        E_position("spherical", (1, 1, 1)),
        E_rotation("euler_zyz", (0.1, 0.5, 0.2)),
        E_rotation("quaternion", (1, 0, 0, 0)),
        analytic_jacobian(np.eye(6).tolist(), np.eye(3).tolist(), ((1, 0, 0), (0, 1, 0), (0, 0, 1))),
        lost_direction([[1, 1], [0, 0]]),
    ]
    for out in outs:
        assert isinstance(out, np.ndarray) and out.dtype == np.float64
    np.testing.assert_array_equal(outs[7], outs[8])
    # integer input, float output, same numbers
    np.testing.assert_array_equal(skew([1, 2, 3]), skew(np.array([1.0, 2.0, 3.0])))


def test_column_vectors_count_as_vectors():
    """(3, 1) and (1, 3) are (3,) once axes of length 1 are dropped."""
    w = [1.0, -2.0, 0.5]
    np.testing.assert_array_equal(skew(np.reshape(w, (3, 1))), skew(w))
    np.testing.assert_array_equal(skew(np.reshape(w, (1, 3))), skew(w))
    np.testing.assert_array_equal(point_velocity(np.reshape(w, (3, 1)), w, [[1], [0], [0]]),
                                  point_velocity(w, w, [1, 0, 0]))


def test_column_joint_vectors_are_accepted():
    """q and qd given as (n, 1) columns give the same answers as flat (n,) vectors."""
    dh, jt = random_robot(np.random.default_rng(9), n=3, family="mixed")
    q, qd = np.array([0.1, -0.4, 0.7]), np.array([1.0, 0.5, -0.2])
    np.testing.assert_array_equal(basic_jacobian(dh, jt, q[:, None]), basic_jacobian(dh, jt, q))
    np.testing.assert_array_equal(tip_twist(dh, jt, q[:, None], qd[:, None]), tip_twist(dh, jt, q, qd))


def test_column_joint_vectors_are_accepted_for_one_joint():
    np.testing.assert_array_equal(basic_jacobian([[0, 0, 0, 0]], "R", [[0.3]]), basic_jacobian([[0, 0, 0, 0]], "R", [0.3]))
    omega, v = propagate_velocities([[0, 0, 0, 0]], "R", [0.3], [[1.0]])
    np.testing.assert_allclose(omega, [[0, 0, 1]])


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: skew([1, 2]), "w"),
        (lambda: skew([1, 2, 3, 4]), "w"),
        (lambda: skew([1, 2, math.nan]), "w"),
        (lambda: unskew([[0, 1], [-1, 0]]), "S"),
        (lambda: point_velocity([0, 0], [0, 0, 1], [1, 0, 0]), "v_a"),
        (lambda: point_velocity([0, 0, 0], [0, 0, 1, 0], [1, 0, 0]), "omega"),
        (lambda: point_velocity([0, 0, 0], [0, 0, 1], [1, 0]), "p"),
        (lambda: point_velocity([0, 0, 0], [0, 0, 1], [1, 0, 0], [1]), "v_rel"),
        (lambda: point_velocity_in_base(2 * np.eye(3), [0, 0, 0], [0, 0, 1], [1, 0, 0]), "R_ba"),
        (lambda: point_velocity_in_base(np.diag([1.0, 1, -1]), [0, 0, 0], [0, 0, 1], [1, 0, 0]), "R_ba"),
        (lambda: point_velocity_in_base(np.eye(3), [0, 0, 0], [0, 0, 1], [1, 0, 0, 0]), "p_a"),
        (lambda: change_jacobian_frame(np.zeros((5, 2)), np.eye(3)), "J_b"),
        (lambda: change_jacobian_frame(np.zeros((6, 2)), np.ones((3, 3))), "R_ab"),
        (lambda: skew_in_frame(np.eye(2), np.zeros((3, 3))), "R_ab"),
        (lambda: skew_in_frame(np.eye(3), np.zeros(3)), "S_b"),
        (lambda: end_effector_jacobian(np.zeros((6, 2)), [1, 0]), "p_ne"),
        (lambda: end_effector_jacobian(np.zeros((3, 2)), [1, 0, 0]), "J_n"),
        (lambda: basic_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0.0]), "q"),
        (lambda: basic_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0.0, 0.0, 0.0]), "q"),
        (lambda: basic_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RX", [0.0, 0.0]), "joint_types"),
        (lambda: basic_jacobian([[0, 0, 0, 0], [0, 1, 0, 0]], "RRR", [0.0, 0.0]), "joint_types"),
        (lambda: basic_jacobian([[0, 0, 0], [0, 1, 0]], "RR", [0.0, 0.0]), "dh"),
        (lambda: fk_all([[0, 0, 0, 0]], "R", [math.inf]), "q"),
        (lambda: propagate_velocities([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0, 0], [1.0]), "qd"),
    ],
    ids=lambda x: x if isinstance(x, str) else "",
)
def test_bad_arguments_raise_value_error_naming_them(call, name):
    with pytest.raises(ValueError) as info:
        call()
    msg = str(info.value)
    assert re.search(rf"(?<![\w.]){re.escape(name)}(?!\w)", msg), f"message {msg!r} should name {name!r}"
