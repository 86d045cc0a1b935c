"""Jacobians and velocity propagation against finite differences of the forward kinematics.

Independence: the expected values never come from the function under test. They come from
(a) 6th-order central differences of ``fk_all`` (the FK the curriculum hands out), with the angular
part taken from the skew part of Rdot R^T, (b) a local forward kinematics written as the literal
modified-DH product of 4x4 matrices, or (c) SymPy differentiation of a symbolic DH product that is
built in this file. With h = 1e-3 the finite-difference error (truncation ~h^6, round-off ~1e-16/h)
measures at most ~1e-12 on these robots (links of size <= 1), so the tolerances below (rtol 1e-7,
atol 1e-9) leave a wide margin, yet any convention mistake (a wrong sign, frame, row order or joint
index) is O(1) and fails.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from refcheck_helpers import (
    PI,
    SPECIAL_ALPHAS,
    case_id,
    central_diff,
    fd_jacobian,
    fd_twist,
    modified_dh_fk,
    random_q,
    random_robot,
    robot_cases,
    standard_dh_fk,
)
from reference import (
    basic_jacobian,
    fk_all,
    jacobian_by_differentiation,
    p_in_vectors,
    propagate_velocities,
    tip_twist,
    tool_jacobian,
)

RTOL, ATOL = 1e-7, 1e-9
CASES = robot_cases(seed=1, count=72)  # every (n, family) pair for n = 2..7, four times


def test_fd_helper_is_accurate_on_a_hand_derived_case():
    """The FD machinery itself: planar 2R, l1 = 1, l2 = 1 at q = (0, pi/2), qd = (1, 0).

    Frame 2 sits at (1, 0, 0) whatever q2 is, so joint 1 turning at 1 rad/s moves it at
    v = z x p = (0, 1, 0); omega = (0, 0, 1).
    """
    dh = [[0, 0, 0, 0], [0, 1, 0, 0]]
    twist = fd_twist(dh, "RR", [0.0, PI / 2], [1.0, 0.0])
    np.testing.assert_allclose(twist, [0, 1, 0, 0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("case", CASES[:36], ids=case_id)
def test_fk_all_is_the_modified_dh_product(case):
    """fk_all equals the product RotX(alpha) TransX(a) RotZ(theta) TransZ(d) written out here."""
    dh, jt, q = case
    np.testing.assert_allclose(fk_all(dh, jt, q), modified_dh_fk(dh, jt, q), rtol=0, atol=1e-12)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_basic_jacobian_matches_finite_differences(case):
    dh, jt, q = case
    J = basic_jacobian(dh, jt, q)
    assert J.shape == (6, len(q)) and J.dtype == np.float64
    for i in range(len(q)):  # column by column, so a failure names the joint
        e_i = np.eye(len(q))[i]
        np.testing.assert_allclose(J @ e_i, fd_twist(dh, jt, q, e_i), rtol=RTOL, atol=ATOL,
                                   err_msg=f"column {i} (joint {i + 1}, type {jt[i]})")


@settings(max_examples=40, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.integers(2, 7),
    seed=st.integers(0, 2**32 - 1),
    alpha_kind=st.sampled_from(["special", "general", "mixed"]),
)
def test_basic_jacobian_fd_hypothesis(n, seed, alpha_kind):
    """The same check with hypothesis choosing sizes and seeds (derandomized: deterministic)."""
    rng = np.random.default_rng(seed)
    dh, jt = random_robot(rng, n=n)
    if alpha_kind == "special":
        dh[:, 0] = rng.choice(SPECIAL_ALPHAS, size=n)
    elif alpha_kind == "general":
        dh[:, 0] = rng.uniform(-PI, PI, size=n)
    q = random_q(rng, jt)
    np.testing.assert_allclose(basic_jacobian(dh, jt, q), fd_jacobian(dh, jt, q), rtol=RTOL, atol=ATOL)


def test_basic_jacobian_hand_derived_planar_2r():
    """l1 = 1, l2 = 0.5 at q = (pi/2, 0): frame 2 at (0, 1, 0), both axes along z_0."""
    dh = [[0, 0, 0, 0], [0, 1.0, 0, 0]]
    J = basic_jacobian(dh, "RR", [PI / 2, 0.0])
    expected = np.array([[-1, 0], [0, 0], [0, 0], [0, 0], [0, 0], [1, 1]], dtype=float)
    np.testing.assert_allclose(J, expected, atol=1e-12)


def test_basic_jacobian_prismatic_column_is_the_axis():
    """A P joint whose axis is tipped by alpha = -pi/2 moves frame n along z_1 = (0, 1, 0)."""
    dh = [[-PI / 2, 0.2, 0.0, 0.0], [0.0, 0.5, 0.0, 0.3]]
    J = basic_jacobian(dh, "PR", [0.7, 0.4])
    np.testing.assert_allclose(J[:, 0], [0, 1, 0, 0, 0, 0], atol=1e-12)


@pytest.mark.parametrize("k", range(0, len(CASES), 2), ids=lambda k: f"{k}-{case_id(CASES[k])}")
def test_tool_jacobian_matches_finite_differences(k):
    """The tool point p_0n + R_0n p_tool (p_tool fixed in frame n), differentiated along each joint."""
    dh, jt, q = CASES[k]
    p_tool = np.random.default_rng(k).uniform(-1.0, 1.0, 3)
    n = len(q)

    def tool_point(t, qd):
        T = fk_all(dh, jt, q + t * qd)[-1]
        return T[:3, 3] + T[:3, :3] @ p_tool

    J = tool_jacobian(dh, jt, q, p_tool)
    assert J.shape == (6, n)
    for i in range(n):
        e_i = np.eye(n)[i]
        v_fd = central_diff(lambda t: tool_point(t, e_i))
        omega_fd = fd_twist(dh, jt, q, e_i)[3:]
        np.testing.assert_allclose(J[:3, i], v_fd, rtol=RTOL, atol=ATOL, err_msg=f"v, column {i}")
        np.testing.assert_allclose(J[3:, i], omega_fd, rtol=RTOL, atol=ATOL, err_msg=f"omega, column {i}")


def test_tool_jacobian_hand_derived():
    """One revolute joint, tool 1 m along x_1 turned by q = pi/2: the tool point is at (0, 1, 0)
    and joint velocity 1 moves it along -x."""
    J = tool_jacobian([[0, 0, 0, 0]], "R", [PI / 2], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(J[:, 0], [-1, 0, 0, 0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("case", CASES[::3], ids=case_id)
def test_p_in_vectors_from_local_forward_kinematics(case):
    """Row i is p_0n - p_0i with the origins from the local modified-DH product; last row zero."""
    dh, jt, q = case
    origins = modified_dh_fk(dh, jt, q)[:, :3, 3]
    P = p_in_vectors(dh, jt, q)
    assert P.shape == (len(q), 3)
    np.testing.assert_allclose(P, origins[-1] - origins, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(P[-1], np.zeros(3))


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_tip_twist_is_the_fd_twist(case):
    """tip_twist(q, qd) is d/dt of frame n's pose along q + t qd (a random qd, all joints moving)."""
    dh, jt, q = case
    qd = np.random.default_rng(len(q)).uniform(-1.0, 1.0, len(q))
    twist = tip_twist(dh, jt, q, qd)
    assert twist.shape == (6,)
    np.testing.assert_allclose(twist, fd_twist(dh, jt, q, qd), rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(twist, basic_jacobian(dh, jt, q) @ qd, rtol=RTOL, atol=ATOL)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_propagate_velocities_rows_are_frame_i_twists(case):
    """Row i-1 is ^i omega_i and ^i v_i: the twist of frame i's origin, obtained by finite
    differences of the sub-chain of the first i joints, re-expressed in frame i (R_0i^T)."""
    dh, jt, q = case
    n = len(q)
    qd = np.random.default_rng(n + 100).uniform(-1.0, 1.0, n)
    omega, v = propagate_velocities(dh, jt, q, qd)
    assert omega.shape == (n, 3) and v.shape == (n, 3)
    T = modified_dh_fk(dh, jt, q)
    for i in range(1, n + 1):
        twist_0 = fd_twist(dh[:i], jt[:i], q[:i], qd[:i])
        R_0i = T[i - 1][:3, :3]
        np.testing.assert_allclose(v[i - 1], R_0i.T @ twist_0[:3], rtol=RTOL, atol=ATOL, err_msg=f"v of frame {i}")
        np.testing.assert_allclose(omega[i - 1], R_0i.T @ twist_0[3:], rtol=RTOL, atol=ATOL,
                                   err_msg=f"omega of frame {i}")


def test_propagate_velocities_base_case():
    """One revolute joint at the origin turning at 1 rad/s: omega = z, its origin does not move."""
    omega, v = propagate_velocities([[0, 0, 0, 0]], "R", [0.3], [1.0])
    np.testing.assert_allclose(omega, [[0, 0, 1]], atol=1e-15)
    np.testing.assert_allclose(v, [[0, 0, 0]], atol=1e-15)


def test_propagate_velocities_prismatic_base_case():
    """One prismatic joint at 1 m/s: v = z in its own frame, no rotation, whatever theta is."""
    omega, v = propagate_velocities([[0.4, 0.2, 0.1, 1.0]], "P", [0.5], [1.0])
    np.testing.assert_allclose(omega, [[0, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(v, [[0, 0, 1]], atol=1e-15)


def test_propagate_velocities_base_is_at_rest():
    """qd = 0: every link is still."""
    dh, jt = random_robot(np.random.default_rng(5), n=5, family="mixed")
    omega, v = propagate_velocities(dh, jt, random_q(np.random.default_rng(6), jt), np.zeros(5))
    np.testing.assert_array_equal(omega, 0.0)
    np.testing.assert_array_equal(v, 0.0)


# --- the symbolic route ----------------------------------------------------------------------


def sym_rot_x(a):
    return sp.Matrix([[1, 0, 0, 0], [0, sp.cos(a), -sp.sin(a), 0], [0, sp.sin(a), sp.cos(a), 0], [0, 0, 0, 1]])


def sym_rot_z(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0, 0], [sp.sin(a), sp.cos(a), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def sym_trans(x, y, z):
    return sp.Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


def sym_fk_origin(dh_sym, jt, qs):
    """Symbolic p_0n: the modified-DH product with q added to theta (R) or d (P)."""
    T = sp.eye(4)
    for (alpha, a, d, theta), kind, qi in zip(dh_sym, jt, qs):
        if kind == "R":
            theta = theta + qi
        else:
            d = d + qi
        T = T * sym_rot_x(alpha) * sym_trans(a, 0, 0) * sym_rot_z(theta) * sym_trans(0, 0, d)
    return T[:3, 3]


R = sp.Rational
SYMBOLIC_ROBOTS = {
    "planar-2r": ([[0, 0, 0, 0], [0, R(7, 10), 0, 0]], "RR"),
    "elbow-3r": ([[0, 0, R(1, 2), 0], [sp.pi / 2, 0, 0, 0], [0, R(2, 5), 0, 0]], "RRR"),
    "rp": ([[0, 0, 0, 0], [-sp.pi / 2, R(3, 10), R(1, 5), sp.pi / 2]], "RP"),
    "prr-general": ([[R(1, 3), R(1, 4), 0, R(1, 7)], [R(-2, 3), R(1, 2), R(1, 5), 0], [sp.pi / 2, R(3, 5), 0, 0]], "PRR"),
}


@pytest.mark.parametrize("name", SYMBOLIC_ROBOTS)
def test_jacobian_by_differentiation_matches_basic_jacobian(name):
    """d(p_0n)/dq by SymPy (through the function under test) against the p_in construction."""
    dh_sym, jt = SYMBOLIC_ROBOTS[name]
    qs = list(sp.symbols(f"q1:{len(jt) + 1}"))
    x = sym_fk_origin(dh_sym, jt, qs)
    Jx = jacobian_by_differentiation(x, qs)
    assert isinstance(Jx, sp.MatrixBase) and Jx.shape == (3, len(jt))
    f = sp.lambdify(qs, Jx, "numpy")
    dh_num = np.array([[float(v) for v in row] for row in dh_sym])
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = random_q(rng, jt)
        np.testing.assert_allclose(np.array(f(*q), dtype=float), basic_jacobian(dh_num, jt, q)[:3],
                                   rtol=1e-9, atol=1e-12)


def test_jacobian_by_differentiation_shape_and_constants():
    """A non-square case (m = 2, n = 3) with a symbol that is not a joint (a constant)."""
    q1, q2, q3, L = sp.symbols("q1 q2 q3 L")
    x = sp.Matrix([L * sp.cos(q1) + q3 * sp.sin(q2), q1 * q2])
    Jx = jacobian_by_differentiation(x, [q1, q2, q3])
    assert Jx.shape == (2, 3)
    expected = sp.Matrix([[-L * sp.sin(q1), q3 * sp.cos(q2), sp.sin(q2)], [q2, q1, 0]])
    assert sp.simplify(Jx - expected) == sp.zeros(2, 3)


# --- the modified vs standard DH trap --------------------------------------------------------


def test_fk_all_is_not_standard_dh():
    """The same 2-row table read as standard DH places frame 2 elsewhere: fk_all is modified DH."""
    dh = [[PI / 2, 0.4, 0.3, 0.2], [0.0, 0.7, 0.1, -0.3]]
    q = [0.5, 0.9]
    p_fk = fk_all(dh, "RR", q)[-1][:3, 3]
    np.testing.assert_allclose(p_fk, modified_dh_fk(dh, "RR", q)[-1][:3, 3], atol=1e-12)
    assert np.linalg.norm(p_fk - standard_dh_fk(dh, "RR", q)[-1][:3, 3]) > 0.1


def test_planar_2r_second_row_a_is_link_1():
    """[[0,0,0,0],[0,1,0,0]] at q = (pi/2, 0): a_1 = 1 is measured along x_1, which q1 turned to y_0."""
    T = fk_all([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [PI / 2, 0.0])
    np.testing.assert_allclose(T[1][:3, 3], [0, 1, 0], atol=1e-12)
    # and q2 does not move frame 2's origin (it turns about its own z axis)
    T2 = fk_all([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [PI / 2, 1.2])
    np.testing.assert_allclose(T2[1][:3, 3], [0, 1, 0], atol=1e-12)


def test_prismatic_joint_keeps_its_theta():
    """A P joint with theta = pi/2: q moves the frame along z, and x_1 is turned onto y_0."""
    T = fk_all([[0, 0, 0, PI / 2]], "P", [0.7])[0]
    np.testing.assert_allclose(T[:3, 3], [0, 0, 0.7], atol=1e-12)
    np.testing.assert_allclose(T[:3, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [0, 0, 1], atol=1e-12)
    # so a link 1 m along x_1 after it ends at (0, 1, q1)
    T2 = fk_all([[0, 0, 0, PI / 2], [0, 1, 0, 0]], "PR", [0.7, 0.3])
    np.testing.assert_allclose(T2[1][:3, 3], [0, 1, 0.7], atol=1e-12)


def test_revolute_joint_keeps_its_d():
    """An R joint with d = 0.4: q turns the frame about z, the origin stays at d along z."""
    T = fk_all([[0, 0, 0.4, 0.0]], "R", [PI / 2])[0]
    np.testing.assert_allclose(T[:3, 3], [0, 0, 0.4], atol=1e-12)
    np.testing.assert_allclose(T[:3, 0], [0, 1, 0], atol=1e-12)
