"""Right answers to notebook 05 (E_p, E_r, the analytic Jacobian, gimbal lock), four styles a task,
as four students who never saw each other's code would write them."""

import numpy as np
import sympy as sp


# --- E_position ------------------------------------------------------------------------------


def E_position__invert_forward(kind, x_p):
    # E_p is the inverse of d(x, y, z)/d(x_p): build that matrix and let numpy invert it
    a, b, c = np.asarray(x_p, dtype=float).flatten()
    if kind == "cartesian":
        forward = np.eye(3)
    elif kind == "cylindrical":
        forward = np.array([[np.cos(b), -a * np.sin(b), 0.0],
                            [np.sin(b), a * np.cos(b), 0.0],
                            [0.0, 0.0, 1.0]])
    elif kind == "spherical":
        forward = np.array([[np.sin(b) * np.cos(c), a * np.cos(b) * np.cos(c), -a * np.sin(b) * np.sin(c)],
                            [np.sin(b) * np.sin(c), a * np.cos(b) * np.sin(c), a * np.sin(b) * np.cos(c)],
                            [np.cos(b), -a * np.sin(b), 0.0]])
    else:
        raise ValueError("unknown kind " + str(kind))
    return np.linalg.inv(forward)


def E_position__scale_factors(kind, x_p):
    # orthogonal coordinates: row i of E_p is the unit vector e_i divided by its scale factor h_i
    u1, u2, u3 = [float(t) for t in np.ravel(x_p)]
    if kind == "cartesian":
        units = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        scale = [1.0, 1.0, 1.0]
    elif kind == "cylindrical":
        e_rho = [np.cos(u2), np.sin(u2), 0.0]
        e_phi = [-np.sin(u2), np.cos(u2), 0.0]
        units = [e_rho, e_phi, [0.0, 0.0, 1.0]]
        scale = [1.0, u1, 1.0]
    elif kind == "spherical":
        e_r = [np.sin(u2) * np.cos(u3), np.sin(u2) * np.sin(u3), np.cos(u2)]
        e_theta = [np.cos(u2) * np.cos(u3), np.cos(u2) * np.sin(u3), -np.sin(u2)]
        e_phi = [-np.sin(u3), np.cos(u3), 0.0]
        units = [e_r, e_theta, e_phi]
        scale = [1.0, u1, u1 * np.sin(u2)]
    else:
        raise ValueError(f"kind {kind!r} not supported")
    return np.array(units, dtype=float) / np.array(scale)[:, None]


def E_position__inverse_map_gradient(kind, x_p):
    # E_p = d(x_p)/d(x, y, z): go to Cartesian, then take the gradients of the inverse map
    coords = np.array(x_p, dtype=float).reshape(3)
    if kind == "cartesian":
        return np.identity(3)
    if kind == "cylindrical":
        rho, phi, height = coords
        x, y = rho * np.cos(phi), rho * np.sin(phi)
        grad_rho = [x / rho, y / rho, 0.0]                   # rho = sqrt(x^2 + y^2)
        grad_phi = [-y / rho**2, x / rho**2, 0.0]            # phi = atan2(y, x)
        grad_z = [0.0, 0.0, 1.0]
        return np.array([grad_rho, grad_phi, grad_z])
    if kind == "spherical":
        r, theta, phi = coords
        x = r * np.sin(theta) * np.cos(phi)
        y = r * np.sin(theta) * np.sin(phi)
        z = r * np.cos(theta)
        w = np.hypot(x, y)                                   # distance from the z axis
        grad_r = [x / r, y / r, z / r]
        grad_theta = [x * z / (w * r**2), y * z / (w * r**2), -w / r**2]   # theta = atan2(w, z)
        grad_phi = [-y / w**2, x / w**2, 0.0]
        return np.array([grad_r, grad_theta, grad_phi])
    raise ValueError("kind must be cartesian, cylindrical or spherical")


def E_position__sympy_jacobian(kind, x_p):
    s1, s2, s3 = sp.symbols("s1 s2 s3")
    maps = {
        "cartesian": sp.Matrix([s1, s2, s3]),
        "cylindrical": sp.Matrix([s1 * sp.cos(s2), s1 * sp.sin(s2), s3]),
        "spherical": sp.Matrix([s1 * sp.sin(s2) * sp.cos(s3), s1 * sp.sin(s2) * sp.sin(s3), s1 * sp.cos(s2)]),
    }
    if kind not in maps:
        raise ValueError(f"unknown position kind: {kind}")
    forward = maps[kind].jacobian([s1, s2, s3])
    values = dict(zip((s1, s2, s3), [float(v) for v in np.ravel(x_p)]))
    E = forward.subs(values).inv()
    return np.array(E.evalf(), dtype=float)


# --- E_rotation ------------------------------------------------------------------------------


def E_rotation__numeric_inverse(kind, x_r):
    x = np.asarray(x_r, dtype=float)

    def rot_z(t):
        return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1.0]])

    def rot_y(t):
        return np.array([[np.cos(t), 0, np.sin(t)], [0, 1.0, 0], [-np.sin(t), 0, np.cos(t)]])

    if kind == "euler_zyz" or kind == "euler_zyx":
        alpha, beta = x.ravel()[0], x.ravel()[1]
        last = [0, 0, 1.0] if kind == "euler_zyz" else [1.0, 0, 0]
        # omega = B @ rates, columns: z0, Rz(a) y, Rz(a) Ry(b) (z or x)
        B = np.column_stack([[0, 0, 1.0], rot_z(alpha) @ [0, 1.0, 0], rot_z(alpha) @ rot_y(beta) @ last])
        return np.linalg.inv(B)
    if kind == "quaternion":
        eta, e1, e2, e3 = x.ravel()
        # [0; w] (x) q = Q @ [0; w], Q the matrix of multiplying by q on the right
        Q = np.array([[eta, -e1, -e2, -e3],
                      [e1, eta, e3, -e2],
                      [e2, -e3, eta, e1],
                      [e3, e2, -e1, eta]])
        return 0.5 * Q[:, 1:]
    if kind == "direction_cosines":
        R = x if x.shape == (3, 3) else x.reshape(3, 3, order="F")
        levi = np.zeros((3, 3, 3))
        for i, j, k in [(0, 1, 2), (1, 2, 0), (2, 0, 1)]:
            levi[i, j, k], levi[i, k, j] = 1.0, -1.0
        # (w x r)_i = eps_ijk w_j r_k
        return np.vstack([np.einsum("ijk,k->ij", levi, R[:, col]) for col in range(3)])
    raise ValueError(f"unknown kind {kind}")


def E_rotation__factored_rz(kind, x_r):
    # B = Rz(alpha) C(beta), so E_r = C(beta)^-1 Rz(alpha)^T with C^-1 worked out by hand
    vals = np.array(x_r, dtype=float).ravel()
    if kind in ("euler_zyz", "euler_zyx"):
        ca, sa = np.cos(vals[0]), np.sin(vals[0])
        cb, sb = np.cos(vals[1]), np.sin(vals[1])
        Rz_T = np.array([[ca, sa, 0.0], [-sa, ca, 0.0], [0.0, 0.0, 1.0]])
        if kind == "euler_zyz":
            C_inv = np.array([[-cb / sb, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0 / sb, 0.0, 0.0]])
        else:
            C_inv = np.array([[sb / cb, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0 / cb, 0.0, 0.0]])
        return C_inv @ Rz_T
    elif kind == "quaternion":
        n, ex, ey, ez = vals
        return 0.5 * np.array([[-ex, -ey, -ez],
                               [n, ez, -ey],
                               [-ez, n, ex],
                               [ey, -ex, n]])
    elif kind == "direction_cosines":
        if vals.size != 9:
            raise ValueError("direction cosines need 9 numbers")

        def hat(r):
            return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])

        blocks = [-hat(vals[3 * k:3 * k + 3]) for k in range(3)]
        return np.concatenate(blocks, axis=0)
    else:
        raise ValueError("kind?")


def E_rotation__sympy_rates(kind, x_r):
    # write the coordinate rates for a symbolic omega, then differentiate with respect to omega
    wx, wy, wz = sp.symbols("w_x w_y w_z")
    w = sp.Matrix([wx, wy, wz])
    x = [float(v) for v in np.ravel(x_r)]
    if kind.startswith("euler"):
        a, b = x[0], x[1]
        Rz = sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])
        Ry = sp.Matrix([[sp.cos(b), 0, sp.sin(b)], [0, 1, 0], [-sp.sin(b), 0, sp.cos(b)]])
        third = sp.Matrix([0, 0, 1]) if kind == "euler_zyz" else sp.Matrix([1, 0, 0])
        B = sp.Matrix.hstack(sp.Matrix([0, 0, 1]), Rz * sp.Matrix([0, 1, 0]), Rz * Ry * third)
        rates = B.LUsolve(w)
    elif kind == "quaternion":
        q = sp.Quaternion(*x)
        dq = sp.Quaternion(0, wx, wy, wz) * q / 2  # omega in frame 0 multiplies on the left
        rates = sp.Matrix([dq.a, dq.b, dq.c, dq.d])
    elif kind == "direction_cosines":
        cols = [sp.Matrix(x[3 * k:3 * k + 3]) for k in range(3)]
        rates = sp.Matrix.vstack(*[w.cross(r) for r in cols])
    else:
        raise ValueError(kind)
    return np.array(rates.jacobian(w), dtype=float)


def E_rotation__basis_columns(kind, x_r):
    # column j of E_r is the rate of x_r when omega is the j-th unit vector
    x_r = np.asarray(x_r, dtype=float)
    if kind == "direction_cosines" and x_r.shape != (3, 3):
        x_r = x_r.reshape(-1)
    E = []
    for w in np.eye(3):
        if kind in ("euler_zyz", "euler_zyx"):
            al, be = x_r[0], x_r[1]
            z0 = np.array([0.0, 0.0, 1.0])
            y1 = np.array([-np.sin(al), np.cos(al), 0.0])
            if kind == "euler_zyz":
                t = np.array([np.cos(al) * np.sin(be), np.sin(al) * np.sin(be), np.cos(be)])
            else:
                t = np.array([np.cos(al) * np.cos(be), np.sin(al) * np.cos(be), -np.sin(be)])
            # inverse of [z0 y1 t] by cross products: its rows are y1 x t, t x z0, z0 x y1 over the det
            det = np.dot(z0, np.cross(y1, t))
            col = np.array([np.dot(np.cross(y1, t), w), np.dot(np.cross(t, z0), w), np.dot(np.cross(z0, y1), w)]) / det
        elif kind == "quaternion":
            eta, eps = x_r[0], x_r[1:]
            # Hamilton product [0; w] (x) [eta; eps], halved
            col = 0.5 * np.concatenate([[-np.dot(w, eps)], eta * w + np.cross(w, eps)])
        elif kind == "direction_cosines":
            R = x_r if x_r.shape == (3, 3) else x_r.reshape(3, 3).T
            col = np.concatenate([np.cross(w, R[:, k]) for k in range(3)])
        else:
            raise ValueError(f"no such kind: {kind}")
        E.append(col)
    return np.array(E).T


# --- analytic_jacobian -----------------------------------------------------------------------


def analytic_jacobian__np_block(J0, E_p, E_r):
    E_p = np.asarray(E_p, dtype=float)
    E_r = np.asarray(E_r, dtype=float)
    k = E_r.shape[0]
    T = np.block([[E_p, np.zeros((3, 3))],
                  [np.zeros((k, 3)), E_r]])
    return T @ np.asarray(J0, dtype=float)


def analytic_jacobian__column_loop(J0, E_p, E_r):
    J0 = np.array(J0, dtype=float)
    if J0.ndim == 1:
        J0 = J0[:, None]
    Ep, Er = np.array(E_p, dtype=float), np.array(E_r, dtype=float)
    columns = []
    for i in range(J0.shape[1]):
        v, omega = J0[0:3, i], J0[3:6, i]
        columns.append(np.concatenate([Ep.dot(v), Er.dot(omega)]))
    return np.column_stack(columns)


def analytic_jacobian__sympy_diag(J0, E_p, E_r):
    blocks = sp.diag(sp.Matrix(E_p), sp.Matrix(E_r))  # the block-diagonal matrix
    Ja = blocks * sp.Matrix(J0)
    return np.array(Ja.tolist(), dtype=np.float64)


def analytic_jacobian__filled_einsum(J0, E_p, E_r):
    J = np.asarray(J0, float).reshape(6, -1)
    P = np.asarray(E_p, float)
    O = np.asarray(E_r, float)
    out = np.empty((3 + len(O), J.shape[1]))
    out[:3, :] = np.einsum("ij,jn->in", P, J[:3, :])   # position rows: only v
    out[3:, :] = np.einsum("ij,jn->in", O, J[3:, :])   # orientation rows: only omega
    return out


# --- representation_singular -----------------------------------------------------------------


def representation_singular__dict_of_tests(kind, x_r):
    # which trig function of beta must vanish; None: the representation is never singular
    vanishing = {"euler_zyz": np.sin, "euler_zyx": np.cos, "quaternion": None, "direction_cosines": None}
    try:
        f = vanishing[kind]
    except KeyError:
        raise ValueError(f"unknown kind {kind!r}") from None
    if f is None:
        return False
    return bool(abs(f(np.ravel(x_r)[1])) < 1e-9)


def representation_singular__nearest_multiple(kind, x_r):
    # how far is beta from the nearest singular angle? ZYZ: k*pi, ZYX: pi/2 + k*pi
    import math
    if kind not in ("euler_zyz", "euler_zyx"):
        if kind in ("quaternion", "direction_cosines"):
            return False  # these have no singularity at all
        raise ValueError("bad kind")
    beta = float(list(np.ravel(x_r))[1])
    if kind == "euler_zyx":
        beta = beta - math.pi / 2
    gap = abs(beta - math.pi * round(beta / math.pi))
    return math.sin(gap) < 1e-9


def representation_singular__det_of_B(kind, x_r):
    # E_r exists iff B (rates -> omega) is invertible: look at det B
    if kind == "quaternion" or kind == "direction_cosines":
        return False
    a, b = np.asarray(x_r, dtype=float).ravel()[:2]
    z0 = [0.0, 0.0, 1.0]
    y1 = [-np.sin(a), np.cos(a), 0.0]
    if kind == "euler_zyz":
        third = [np.cos(a) * np.sin(b), np.sin(a) * np.sin(b), np.cos(b)]
    elif kind == "euler_zyx":
        third = [np.cos(a) * np.cos(b), np.sin(a) * np.cos(b), -np.sin(b)]
    else:
        raise ValueError(kind)
    B = np.array([z0, y1, third]).T
    return bool(abs(np.linalg.det(B)) < 1e-9)


def representation_singular__match_case(kind, x_r):
    angles = np.asarray(x_r, dtype=float).reshape(-1)
    match kind:
        case "euler_zyz":
            value = np.sin(angles[1])
        case "euler_zyx":
            value = np.cos(angles[1])
        case "quaternion" | "direction_cosines":
            value = 1.0  # never singular
        case _:
            raise ValueError(f"kind: {kind}")
    return bool(np.abs(value) < 1e-9)
