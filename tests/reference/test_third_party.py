"""The reference against two libraries it shares nothing with.

- Modern Robotics' code library (``modern_robotics``, the companion of Lynch and Park's book)
  moves a robot by the product of exponentials: it sees the DH table only once, to find each
  joint's screw axis and the tip's frame at q = 0, and from then on multiplies exponentials of
  those screws. Its twists are ordered ``[omega; v]`` and its Jacobians come in two kinds: in
  the space frame, where ``v`` is the velocity of the point at the base's origin, and in the
  body frame. Moved to the tip and reordered, both must be the curriculum's ``J0``.
- ``transforms3d`` turns rotation matrices into Euler angles (its ``'rzyz'`` and ``'rzyx'`` are
  the curriculum's Rz Ry Rz and Rz Ry Rx) and quaternions (scalar first). Turning a rotation a
  little about omega and reading the angles back gives, by central differences, the rate
  ``E_r`` must give.

A wrong sign, frame, row order or joint index in the reference is O(1) here, far above the
tolerances; the finite differences (``central_diff``, sixth order) are good to about 1e-12.
"""

from __future__ import annotations

import math

import modern_robotics as mr
import numpy as np
import pytest
from transforms3d import euler, quaternions

from refcheck_helpers import case_id, central_diff, random_q, random_robot, robot_cases
from reference import (
    E_position,
    E_rotation,
    analytic_jacobian,
    basic_jacobian,
    change_jacobian_frame,
    end_effector_jacobian,
    fk_all,
    p_in_vectors,
    propagate_velocities,
    skew,
    skew_in_frame,
    tip_twist,
    tool_jacobian,
    unskew,
)

CASES = robot_cases(seed=20261214, count=72)  # n = 2..7, all-R, all-P and mixed, every 4th at q = 0
EXACT = {"rtol": 1e-9, "atol": 1e-10}
BY_DIFFERENCES = {"rtol": 1e-7, "atol": 1e-8}


def _rotation(axis: int, angle: float) -> np.ndarray:
    w = np.zeros(3)
    w[axis] = angle
    return mr.MatrixExp3(mr.VecToso3(w))


def _home_frames(dh, jt) -> list[np.ndarray]:
    """``0_iT`` at q = 0 for i = 1..n, from the modified DH rows (the only use of the table)."""
    frames, T = [], np.eye(4)
    for alpha, a, d, theta in np.asarray(dh, float):
        T = (T @ mr.RpToTrans(_rotation(0, alpha), [a, 0, 0]) @ mr.RpToTrans(_rotation(2, theta), [0, 0, 0])
             @ mr.RpToTrans(np.eye(3), [0, 0, d]))
        frames.append(T)
    return frames


def _screw_axes(dh, jt) -> np.ndarray:
    """``(6, n)`` space-frame screw axes ``[omega; v]``: joint i turns about, or slides along, z_i at q = 0."""
    axes = []
    for T, kind in zip(_home_frames(dh, jt), jt):
        z, p = T[:3, 2], T[:3, 3]
        axes.append(mr.ScrewToAxis(p, z, 0) if kind == "R" else np.r_[np.zeros(3), z])
    return np.array(axes).T


def _body(M: np.ndarray, S: np.ndarray) -> np.ndarray:
    return mr.Adjoint(mr.TransInv(M)) @ S


def _v_omega(J_omega_v: np.ndarray) -> np.ndarray:
    """Rows ``[omega; v]`` (Modern Robotics) reordered to the curriculum's ``[v; omega]``."""
    return np.vstack([J_omega_v[3:], J_omega_v[:3]])


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_every_frame_is_the_product_of_exponentials(case):
    dh, jt, q = case
    S, home = _screw_axes(dh, jt), _home_frames(dh, jt)
    frames = fk_all(dh, jt, q)
    for i in range(len(jt)):
        np.testing.assert_allclose(frames[i], mr.FKinSpace(home[i], S[:, :i + 1], q[:i + 1]), **EXACT)
    tip = mr.FKinSpace(home[-1], S, q)[:3, 3]
    expected = np.array([tip - mr.FKinSpace(home[i], S[:, :i + 1], q[:i + 1])[:3, 3] for i in range(len(jt))])
    np.testing.assert_allclose(p_in_vectors(dh, jt, q), expected, **EXACT)


def _space_jacobian_at_the_tip(dh, jt, q) -> np.ndarray:
    """Modern Robotics' space Jacobian, whose v is the velocity of the point at the base's origin,
    moved to frame n's origin (v_tip = v_origin + omega x p) and reordered to ``[v; omega]``."""
    S = _screw_axes(dh, jt)
    p = mr.FKinSpace(_home_frames(dh, jt)[-1], S, q)[:3, 3]
    J_s = mr.JacobianSpace(S, q)
    return np.vstack([J_s[3:] - mr.VecToso3(p) @ J_s[:3], J_s[:3]])


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_basic_jacobian_is_the_space_jacobian_moved_to_the_tip(case):
    dh, jt, q = case
    np.testing.assert_allclose(basic_jacobian(dh, jt, q), _space_jacobian_at_the_tip(dh, jt, q), **EXACT)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_the_body_jacobian_turned_into_frame_0_is_the_basic_jacobian(case):
    dh, jt, q = case
    M, S = _home_frames(dh, jt)[-1], _screw_axes(dh, jt)
    J_n = _v_omega(mr.JacobianBody(_body(M, S), q))  # in frame n, at its origin
    R_0n = mr.FKinSpace(M, S, q)[:3, :3]
    np.testing.assert_allclose(change_jacobian_frame(J_n, R_0n), basic_jacobian(dh, jt, q), **EXACT)
    np.testing.assert_allclose(basic_jacobian(dh, jt, q), np.kron(np.eye(2), R_0n) @ J_n, **EXACT)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_velocities_of_every_link_are_body_twists_of_the_chain_up_to_it(case):
    dh, jt, q = case
    rng = np.random.default_rng(len(jt))
    qd = rng.uniform(-1, 1, len(jt))
    S, home = _screw_axes(dh, jt), _home_frames(dh, jt)
    omega, v = propagate_velocities(dh, jt, q, qd)
    for i in range(len(jt)):
        twist = mr.JacobianBody(_body(home[i], S[:, :i + 1]), q[:i + 1]) @ qd[:i + 1]  # in frame i+1
        np.testing.assert_allclose(omega[i], twist[:3], **EXACT)
        np.testing.assert_allclose(v[i], twist[3:], **EXACT)
    np.testing.assert_allclose(tip_twist(dh, jt, q, qd), _space_jacobian_at_the_tip(dh, jt, q) @ qd, **EXACT)


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_a_tools_jacobian_is_the_body_jacobian_of_a_frame_carried_to_the_tool(case):
    dh, jt, q = case
    p_tool = np.random.default_rng(7 * len(jt)).uniform(-0.5, 0.5, 3)  # in frame n
    M, S = _home_frames(dh, jt)[-1], _screw_axes(dh, jt)
    M_tool = M @ mr.RpToTrans(np.eye(3), p_tool)
    R_0n = mr.FKinSpace(M, S, q)[:3, :3]
    expected = np.kron(np.eye(2), R_0n) @ _v_omega(mr.JacobianBody(_body(M_tool, S), q))
    np.testing.assert_allclose(tool_jacobian(dh, jt, q, p_tool), expected, **EXACT)
    J_n = basic_jacobian(dh, jt, q)
    np.testing.assert_allclose(end_effector_jacobian(J_n, R_0n @ p_tool), expected, **EXACT)


def test_skew_matrices_are_modern_roboticss_so3():
    rng = np.random.default_rng(3)
    for _ in range(20):
        w, R = rng.normal(size=3), mr.MatrixExp3(mr.VecToso3(rng.normal(size=3)))
        np.testing.assert_allclose(skew(w), mr.VecToso3(w), **EXACT)
        np.testing.assert_allclose(unskew(mr.VecToso3(w)), mr.so3ToVec(mr.VecToso3(w)), **EXACT)
        np.testing.assert_allclose(skew_in_frame(R, mr.VecToso3(w)), mr.VecToso3(R @ w), **EXACT)


# --- representations: rates read back from transforms3d -------------------------------------

def _rate(read, R: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """d/dt read(exp(t omega^) R) at t = 0 (omega in frame 0), by central differences."""
    return central_diff(lambda t: read(mr.MatrixExp3(mr.VecToso3(omega * t)) @ R))


def _euler_cases(kind: str, count: int):
    """Angles away from the singularity and from where an angle wraps around."""
    rng = np.random.default_rng(11 if kind == "euler_zyz" else 12)
    return [np.array([rng.uniform(-3.0, 3.0), rng.uniform(0.15, math.pi - 0.15) if kind == "euler_zyz"
                      else rng.uniform(-1.42, 1.42), rng.uniform(-3.0, 3.0)]) for _ in range(count)]


def _branch_near(kind: str, angles, near: np.ndarray) -> np.ndarray:
    """Of the two sets of angles that give one rotation, the one nearest ``near``: transforms3d
    returns either. ZYZ: (a, b, c) and (a + pi, -b, c + pi); ZYX: (a + pi, pi - b, c + pi)."""
    a, b, c = angles
    other = np.array([a + math.pi, -b if kind == "euler_zyz" else math.pi - b, c + math.pi])
    both = [np.asarray(angles, float), other]
    wrapped = [near + (x - near + math.pi) % (2 * math.pi) - math.pi for x in both]
    return min(wrapped, key=lambda x: np.abs(x - near).max())


@pytest.mark.parametrize("kind, axes", [("euler_zyz", "rzyz"), ("euler_zyx", "rzyx")])
def test_euler_rates_are_what_transforms3d_reads_back_from_a_turning_rotation(kind, axes):
    rng = np.random.default_rng(5)
    for x_r in _euler_cases(kind, 25):
        R = euler.euler2mat(*x_r, axes=axes)  # the curriculum's R = Rz(a) Ry(b) Rz(c), or Rz Ry Rx
        read = lambda M: _branch_near(kind, euler.mat2euler(M, axes=axes), x_r)  # noqa: E731
        np.testing.assert_allclose(read(R), x_r, atol=1e-12)
        omega = rng.normal(size=3)
        np.testing.assert_allclose(E_rotation(kind, x_r) @ omega, _rate(read, R, omega), **BY_DIFFERENCES)


def test_quaternion_rates_are_what_transforms3d_reads_back_from_a_turning_rotation():
    rng = np.random.default_rng(6)
    for _ in range(25):
        x_r = rng.normal(size=4)
        x_r /= np.linalg.norm(x_r)
        R = quaternions.quat2mat(x_r)  # scalar first, as the curriculum's (eta, eps1, eps2, eps3)
        same_sign = lambda M: (lambda u: u if u @ x_r > 0 else -u)(quaternions.mat2quat(M))  # noqa: E731
        np.testing.assert_allclose(same_sign(R), x_r, atol=1e-12)
        omega = rng.normal(size=3)
        np.testing.assert_allclose(E_rotation("quaternion", x_r) @ omega, _rate(same_sign, R, omega), **BY_DIFFERENCES)


def test_the_analytic_jacobian_gives_the_rates_of_the_tips_position_and_zyz_angles():
    """End to end: the tip's position from Modern Robotics, its ZYZ angles from transforms3d,
    both differentiated along a joint motion, against ``analytic_jacobian`` of ``J0``."""
    rng = np.random.default_rng(8)
    tested = 0
    for _ in range(200):
        dh, jt = random_robot(rng)
        q, qd = random_q(rng, jt), rng.uniform(-1, 1, len(jt))
        M, S = _home_frames(dh, jt)[-1], _screw_axes(dh, jt)
        T = mr.FKinSpace(M, S, q)
        x_r = _branch_near("euler_zyz", euler.mat2euler(T[:3, :3], axes="rzyz"), np.array([0.0, math.pi / 2, 0.0]))
        if not (0.15 < x_r[1] < math.pi - 0.15 and max(abs(x_r[0]), abs(x_r[2])) < 3.0):
            continue  # near the singularity or where an angle wraps around: not a fair difference
        pose = lambda t: (lambda T: np.r_[T[:3, 3], _branch_near(  # noqa: E731
            "euler_zyz", euler.mat2euler(T[:3, :3], axes="rzyz"), x_r)])(mr.FKinSpace(M, S, q + qd * t))
        rate = central_diff(pose)
        J_a = analytic_jacobian(basic_jacobian(dh, jt, q), E_position("cartesian", T[:3, 3]),
                                E_rotation("euler_zyz", x_r))
        np.testing.assert_allclose(J_a @ qd, rate, **BY_DIFFERENCES)
        tested += 1
    assert tested >= 50, tested  # most random robots' tips are fair cases
