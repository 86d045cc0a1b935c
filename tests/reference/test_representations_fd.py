"""E_p, E_r and the analytic Jacobian against finite differences of each representation.

Independence: for every representation this file writes its own forward map (coordinates ->
Cartesian point or rotation matrix, straight from the curriculum's formulas) and its own inverse
(atan2 formulas, Shepperd's quaternion extraction, column stacking), keeps the inverse on the
branch of the starting value, and differentiates the coordinates along a known motion:
``p(t) = p + t v`` for positions, ``R(t) = exp(t skew(omega)) R0`` (Rodrigues, omega in frame 0) for
rotations, and ``q(t) = q + t qd`` of a random robot (through fk_all) for the analytic Jacobian.
The derivative must equal ``E(x) v`` / ``E(x) omega``. The inverse maps are checked separately by
round trips, so a bug in them cannot cancel one in the reference.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from refcheck_helpers import PI, central_diff, random_q, random_robot, random_rotation, rodrigues, rot_x, rot_y, rot_z
from reference import E_position, E_rotation, analytic_jacobian, basic_jacobian, fk_all, representation_singular

TWO_PI = 2 * PI
FD_TOL = dict(rtol=1e-7, atol=1e-8)
POSITION_KINDS = ("cartesian", "cylindrical", "spherical")
ROTATION_KINDS = ("euler_zyz", "euler_zyx", "quaternion", "direction_cosines")
ROTATION_ROWS = {"euler_zyz": 3, "euler_zyx": 3, "quaternion": 4, "direction_cosines": 9}


def near(angle: float, ref: float | None) -> float:
    """``angle`` shifted by a multiple of 2 pi to lie within pi of ``ref`` (branch continuity)."""
    if ref is None:
        return angle
    return angle + TWO_PI * round((ref - angle) / TWO_PI)


# --- positions ------------------------------------------------------------------------------


def position_from(kind: str, x) -> np.ndarray:
    if kind == "cartesian":
        return np.asarray(x, float)
    if kind == "cylindrical":
        rho, phi, z = x
        return np.array([rho * math.cos(phi), rho * math.sin(phi), z])
    r, th, ph = x  # spherical, theta from the z axis
    return np.array([r * math.sin(th) * math.cos(ph), r * math.sin(th) * math.sin(ph), r * math.cos(th)])


def position_to(kind: str, p, ref=None) -> np.ndarray:
    """The inverse map; with ``ref`` on the branch of ``ref`` (sign of sin(theta), angles unwrapped)."""
    x, y, z = p
    if kind == "cartesian":
        return np.array([x, y, z], float)
    if kind == "cylindrical":
        return np.array([math.hypot(x, y), near(math.atan2(y, x), None if ref is None else ref[1]), z])
    s = 1.0 if ref is None or math.sin(ref[1]) > 0 else -1.0
    r = math.sqrt(x * x + y * y + z * z)
    th = math.atan2(s * math.hypot(x, y), z)
    ph = math.atan2(s * y, s * x)
    if ref is not None:
        th, ph = near(th, ref[1]), near(ph, ref[2])
    return np.array([r, th, ph])


def random_position_coords(rng, kind: str) -> np.ndarray:
    if kind == "cartesian":
        return rng.uniform(-2, 2, 3)
    if kind == "cylindrical":
        return np.array([rng.uniform(0.1, 2.0), rng.uniform(-2 * PI, 2 * PI), rng.uniform(-2, 2)])
    while True:  # theta anywhere with |sin theta| >= 0.1, including negative and beyond pi
        th = rng.uniform(-2 * PI, 2 * PI)
        if abs(math.sin(th)) >= 0.1:
            return np.array([rng.uniform(0.1, 2.0), th, rng.uniform(-2 * PI, 2 * PI)])


# --- rotations ------------------------------------------------------------------------------


def rotation_from(kind: str, x) -> np.ndarray:
    if kind == "euler_zyz":
        return rot_z(x[0]) @ rot_y(x[1]) @ rot_z(x[2])
    if kind == "euler_zyx":
        return rot_z(x[0]) @ rot_y(x[1]) @ rot_x(x[2])
    if kind == "quaternion":
        eta, eps = x[0], np.asarray(x[1:], float)
        E = np.array([[0, -eps[2], eps[1]], [eps[2], 0, -eps[0]], [-eps[1], eps[0], 0]])
        return (eta * eta - eps @ eps) * np.eye(3) + 2 * np.outer(eps, eps) + 2 * eta * E
    return np.reshape(x, (3, 3), order="F")  # direction cosines: columns r1, r2, r3


def quaternion_of(R) -> np.ndarray:
    """Shepperd's method: divide by the largest of 4 eta^2, 4 eps_k^2 (well conditioned)."""
    tr = np.trace(R)
    k = int(np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        eta = math.sqrt(1 + tr) / 2
        return np.array([eta, (R[2, 1] - R[1, 2]) / (4 * eta), (R[0, 2] - R[2, 0]) / (4 * eta), (R[1, 0] - R[0, 1]) / (4 * eta)])
    if k == 1:
        e1 = math.sqrt(1 + R[0, 0] - R[1, 1] - R[2, 2]) / 2
        return np.array([(R[2, 1] - R[1, 2]) / (4 * e1), e1, (R[0, 1] + R[1, 0]) / (4 * e1), (R[0, 2] + R[2, 0]) / (4 * e1)])
    if k == 2:
        e2 = math.sqrt(1 - R[0, 0] + R[1, 1] - R[2, 2]) / 2
        return np.array([(R[0, 2] - R[2, 0]) / (4 * e2), (R[0, 1] + R[1, 0]) / (4 * e2), e2, (R[1, 2] + R[2, 1]) / (4 * e2)])
    e3 = math.sqrt(1 - R[0, 0] - R[1, 1] + R[2, 2]) / 2
    return np.array([(R[1, 0] - R[0, 1]) / (4 * e3), (R[0, 2] + R[2, 0]) / (4 * e3), (R[1, 2] + R[2, 1]) / (4 * e3), e3])


def rotation_to(kind: str, R, ref=None) -> np.ndarray:
    """Coordinates of R; with ``ref`` on ref's branch (sign of sin/cos beta, angles unwrapped,
    quaternion sign). Without ``ref``: sin beta > 0 (ZYZ), cos beta > 0 (ZYX), eta >= 0."""
    R = np.asarray(R, float)
    if kind == "euler_zyz":
        s = 1.0 if ref is None or math.sin(ref[1]) > 0 else -1.0
        b = math.atan2(s * math.hypot(R[0, 2], R[1, 2]), R[2, 2])
        a = math.atan2(s * R[1, 2], s * R[0, 2])
        g = math.atan2(s * R[2, 1], -s * R[2, 0])
    elif kind == "euler_zyx":
        c = 1.0 if ref is None or math.cos(ref[1]) > 0 else -1.0
        b = math.atan2(-R[2, 0], c * math.hypot(R[2, 1], R[2, 2]))
        a = math.atan2(c * R[1, 0], c * R[0, 0])
        g = math.atan2(c * R[2, 1], c * R[2, 2])
    elif kind == "quaternion":
        qv = quaternion_of(R)
        if (ref is None and qv[0] < 0) or (ref is not None and qv @ np.asarray(ref) < 0):
            qv = -qv
        return qv
    else:
        return R.ravel(order="F")
    if ref is not None:
        a, b, g = near(a, ref[0]), near(b, ref[1]), near(g, ref[2])
    return np.array([a, b, g])


def random_rotation_coords(rng, kind: str) -> np.ndarray:
    if kind == "quaternion":
        v = rng.standard_normal(4)
        return v / np.linalg.norm(v)
    if kind == "direction_cosines":
        return random_rotation(rng).ravel(order="F")
    far = (lambda b: abs(math.sin(b)) >= 0.2) if kind == "euler_zyz" else (lambda b: abs(math.cos(b)) >= 0.2)
    while True:
        b = rng.uniform(-PI, PI)
        if far(b):
            return np.array([rng.uniform(-PI, PI), b, rng.uniform(-PI, PI)])


def blockdiag(A, B) -> np.ndarray:
    out = np.zeros((A.shape[0] + B.shape[0], A.shape[1] + B.shape[1]))
    out[: A.shape[0], : A.shape[1]] = A
    out[A.shape[0]:, A.shape[1]:] = B
    return out


# --- the local maps are right (so they can judge) --------------------------------------------


@pytest.mark.parametrize("kind", POSITION_KINDS)
def test_local_position_maps_round_trip(kind):
    rng = np.random.default_rng(1)
    for _ in range(50):
        x = random_position_coords(rng, kind)
        np.testing.assert_allclose(position_to(kind, position_from(kind, x), ref=x), x, atol=1e-12)


@pytest.mark.parametrize("kind", ROTATION_KINDS)
def test_local_rotation_maps_round_trip(kind):
    rng = np.random.default_rng(2)
    for _ in range(50):
        x = random_rotation_coords(rng, kind)
        R = rotation_from(kind, x)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(rotation_to(kind, R, ref=x), x, atol=1e-10)


def test_local_euler_conventions_hand_derived():
    """Rz(a) Ry(b) Rz(g) with b = pi/2, a = g = 0 takes z to x; ZYX with g = pi/2 takes y to z."""
    np.testing.assert_allclose(rotation_from("euler_zyz", [0, PI / 2, 0]) @ [0, 0, 1], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(rotation_from("euler_zyx", [0, 0, PI / 2]) @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(rotation_from("quaternion", [math.cos(0.3), 0, 0, math.sin(0.3)]), rot_z(0.6), atol=1e-15)


# --- E_position -----------------------------------------------------------------------------


@pytest.mark.parametrize("kind", POSITION_KINDS)
@pytest.mark.parametrize("seed", range(8))
def test_E_position_matches_fd_of_the_coordinates(kind, seed):
    rng = np.random.default_rng(10 * seed + POSITION_KINDS.index(kind))
    x0 = random_position_coords(rng, kind)
    if seed == 0 and kind != "cartesian":  # the edge of the allowed domain
        x0[0] = 0.1
        if kind == "spherical":
            x0[1] = math.asin(0.1)
    p0 = position_from(kind, x0)
    E = E_position(kind, x0)
    assert E.shape == (3, 3) and E.dtype == np.float64
    for v in rng.uniform(-1, 1, (3, 3)):
        rate = central_diff(lambda t: position_to(kind, p0 + t * v, ref=x0), h=1e-4)
        np.testing.assert_allclose(E @ v, rate, **FD_TOL)


def test_E_position_hand_derived():
    np.testing.assert_array_equal(E_position("cartesian", [3.0, -1.0, 2.0]), np.eye(3))
    # cylindrical at phi = 0: rho grows with vx, phi with vy / rho
    np.testing.assert_allclose(E_position("cylindrical", [2.0, 0.0, 5.0]), [[1, 0, 0], [0, 0.5, 0], [0, 0, 1]], atol=1e-15)
    # spherical on the x axis (theta = pi/2, phi = 0): r with vx, theta with -vz / r, phi with vy / r
    np.testing.assert_allclose(E_position("spherical", [2.0, PI / 2, 0.0]), [[1, 0, 0], [0, 0, -0.5], [0, 0.5, 0]],
                               atol=1e-15)


def test_E_position_raises_where_it_does_not_exist():
    with pytest.raises(ValueError):
        E_position("cylindrical", [0.0, 0.3, 1.0])
    with pytest.raises(ValueError):
        E_position("spherical", [1.0, 0.0, 0.3])
    with pytest.raises(ValueError, match="kind"):
        E_position("polar", [1.0, 0.0, 0.3])


# --- E_rotation -----------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ROTATION_KINDS)
@pytest.mark.parametrize("seed", range(8))
def test_E_rotation_matches_fd_of_the_coordinates(kind, seed):
    rng = np.random.default_rng(100 + 10 * seed + ROTATION_KINDS.index(kind))
    x0 = random_rotation_coords(rng, kind)
    R0 = rotation_from(kind, x0)
    E = E_rotation(kind, x0)
    assert E.shape == (ROTATION_ROWS[kind], 3) and E.dtype == np.float64
    for omega in rng.uniform(-1, 1, (3, 3)):
        rate = central_diff(lambda t: rotation_to(kind, rodrigues(t * omega) @ R0, ref=x0), h=1e-4)
        np.testing.assert_allclose(E @ omega, rate, **FD_TOL)


def test_E_rotation_at_identity_hand_derived():
    """At R = I: quaternion rate is (0, omega / 2); direction cosines r_k' = omega x e_k."""
    omega = np.array([0.3, -0.2, 0.7])
    np.testing.assert_allclose(E_rotation("quaternion", [1, 0, 0, 0]) @ omega, np.concatenate([[0], omega / 2]),
                               atol=1e-15)
    rates = E_rotation("direction_cosines", np.eye(3).ravel(order="F")) @ omega
    np.testing.assert_allclose(rates, np.concatenate([np.cross(omega, e) for e in np.eye(3)]), atol=1e-15)
    # ZYX at zero: alpha' = omega_z, beta' = omega_y, gamma' = omega_x
    np.testing.assert_allclose(E_rotation("euler_zyx", [0, 0, 0]) @ omega, omega[::-1], atol=1e-15)


def test_E_rotation_direction_cosines_accepts_a_matrix():
    R = random_rotation(np.random.default_rng(4))
    np.testing.assert_array_equal(E_rotation("direction_cosines", R), E_rotation("direction_cosines", R.ravel(order="F")))


@pytest.mark.parametrize("kind", ROTATION_KINDS)
def test_E_rotation_shapes(kind):
    x = {"euler_zyz": [0.1, 0.5, 0.2], "euler_zyx": [0.1, 0.5, 0.2], "quaternion": [1.0, 0, 0, 0],
         "direction_cosines": np.eye(3).ravel()}[kind]
    assert E_rotation(kind, x).shape == (ROTATION_ROWS[kind], 3)


def test_quaternion_must_be_unit():
    with pytest.raises(ValueError, match="x_r"):
        E_rotation("quaternion", [1.0, 1.0, 0.0, 0.0])


# --- representation singularities -----------------------------------------------------------


@pytest.mark.parametrize("beta", [0.0, PI, -PI, 1e-10])
def test_zyz_singular_at_sin_beta_zero(beta):
    x = [0.7, beta, -1.1]
    assert representation_singular("euler_zyz", x) is True
    with pytest.raises(ValueError):
        E_rotation("euler_zyz", x)


@pytest.mark.parametrize("beta", [PI / 2, -PI / 2, 3 * PI / 2, PI / 2 + 1e-10])
def test_zyx_singular_at_cos_beta_zero(beta):
    x = [0.7, beta, -1.1]
    assert representation_singular("euler_zyx", x) is True
    with pytest.raises(ValueError):
        E_rotation("euler_zyx", x)


def test_euler_not_singular_elsewhere():
    rng = np.random.default_rng(5)
    for _ in range(50):
        x = rng.uniform(-PI, PI, 3)
        assert representation_singular("euler_zyz", x) is (abs(math.sin(x[1])) < 1e-9)
        assert representation_singular("euler_zyx", x) is (abs(math.cos(x[1])) < 1e-9)
    # where the other convention is singular, this one is not
    assert representation_singular("euler_zyz", [0, PI / 2, 0]) is False
    assert representation_singular("euler_zyx", [0, 0.0, 0]) is False
    assert representation_singular("euler_zyz", [0, 1e-8, 0]) is False  # |sin| = 1e-8 > 1e-9


def test_quaternion_and_direction_cosines_never_singular():
    rng = np.random.default_rng(6)
    for x in [random_rotation_coords(rng, "quaternion") for _ in range(10)] + [np.array([1.0, 0, 0, 0])]:
        assert representation_singular("quaternion", x) is False
    for R in [np.eye(3), np.diag([1.0, -1, -1])] + [random_rotation(rng) for _ in range(10)]:
        assert representation_singular("direction_cosines", R.ravel(order="F")) is False


# --- the analytic Jacobian end to end --------------------------------------------------------


def test_analytic_jacobian_is_the_block_product():
    rng = np.random.default_rng(7)
    J0 = rng.standard_normal((6, 5))
    E_p, E_r = rng.standard_normal((3, 3)), rng.standard_normal((4, 3))
    out = analytic_jacobian(J0, E_p, E_r)
    assert out.shape == (7, 5)
    np.testing.assert_allclose(out, blockdiag(E_p, E_r) @ J0, rtol=1e-12, atol=1e-12)


def _robot_away_from_singularities(rng, pos_kind, rot_kind):
    """A random robot and q whose frame-n pose keeps clear of E_p's and E_r's singular sets."""
    while True:
        dh, jt = random_robot(rng, n=int(rng.integers(3, 8)), family=("R", "mixed")[int(rng.integers(0, 2))])
        q = random_q(rng, jt)
        T = fk_all(dh, jt, q)[-1]
        x_p = position_to(pos_kind, T[:3, 3])
        x_r = rotation_to(rot_kind, T[:3, :3])
        if pos_kind == "cylindrical" and x_p[0] < 0.2:
            continue
        if pos_kind == "spherical" and (x_p[0] < 0.2 or abs(math.sin(x_p[1])) < 0.2):
            continue
        if rot_kind == "euler_zyz" and abs(math.sin(x_r[1])) < 0.2:
            continue
        if rot_kind == "euler_zyx" and abs(math.cos(x_r[1])) < 0.2:
            continue
        return dh, jt, q, x_p, x_r


@pytest.mark.parametrize("rot_kind", ROTATION_KINDS)
@pytest.mark.parametrize("pos_kind", POSITION_KINDS)
def test_analytic_jacobian_matches_fd_along_a_robot_motion(pos_kind, rot_kind):
    """analytic_jacobian(J0, E_p, E_r) @ qd == d/dt [x_p; x_r] of frame n along q + t qd."""
    rng = np.random.default_rng(1000 + 10 * POSITION_KINDS.index(pos_kind) + ROTATION_KINDS.index(rot_kind))
    dh, jt, q, x_p, x_r = _robot_away_from_singularities(rng, pos_kind, rot_kind)
    J_A = analytic_jacobian(basic_jacobian(dh, jt, q), E_position(pos_kind, x_p), E_rotation(rot_kind, x_r))
    assert J_A.shape == (3 + ROTATION_ROWS[rot_kind], len(q))

    def coords(t, qd):
        T = fk_all(dh, jt, q + t * qd)[-1]
        return np.concatenate([position_to(pos_kind, T[:3, 3], ref=x_p), rotation_to(rot_kind, T[:3, :3], ref=x_r)])

    for qd in rng.uniform(-1, 1, (2, len(q))):
        np.testing.assert_allclose(J_A @ qd, central_diff(lambda t: coords(t, qd)), **FD_TOL)
