# s20: vectorizer: masks, lookup tables, broadcasting over stacks, cumulative sums; no per-element Python arithmetic
def E_position(kind, x_p):
    u = np.asarray(x_p, dtype=float).ravel()
    c, s = np.cos(u), np.sin(u)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        F = np.array([[c[1], -u[0] * s[1], 0.0], [s[1], u[0] * c[1], 0.0], [0.0, 0.0, 1.0]])
    elif kind == "spherical":
        F = np.array([[s[1] * c[2], u[0] * c[1] * c[2], -u[0] * s[1] * s[2]],
                      [s[1] * s[2], u[0] * c[1] * s[2], u[0] * s[1] * c[2]],
                      [c[1], -u[0] * s[1], 0.0]])
    else:
        raise ValueError(f"unknown kind {kind!r}")
    return np.linalg.inv(F)


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).ravel()
    eye = np.eye(3)
    if kind == "quaternion":
        eta, eps = x[0], x[1:]
        eps_hat = np.cross(eye, eps)
        return 0.5 * np.vstack([-eps[None], eta * eye - eps_hat])
    if kind == "direction_cosines":
        cols = x.reshape(3, 3)                                  # row k holds r_k
        # block k, column j: e_j x r_k
        blocks = np.cross(eye[None, :, :], cols[:, None, :])    # [k, j, :]
        return blocks.transpose(0, 2, 1).reshape(9, 3)
    a, b = x[0], x[1]
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    # B = [z0, y', last axis], with y' = Rz(a) y and the last axis Rz(a) Ry(b) z or Rz(a) Ry(b) x
    last = {"euler_zyz": [ca * sb, sa * sb, cb], "euler_zyx": [ca * cb, sa * cb, -sb]}[kind]
    B = np.column_stack([[0.0, 0.0, 1.0], [-sa, ca, 0.0], last])
    return np.linalg.inv(B)


def analytic_jacobian(J0, E_p, E_r):
    E_p, E_r = np.asarray(E_p, dtype=float), np.asarray(E_r, dtype=float)
    E = np.vstack([np.pad(E_p, ((0, 0), (0, 3))), np.pad(E_r, ((0, 0), (3, 0)))])
    return E @ np.asarray(J0, dtype=float).reshape(6, -1)


def representation_singular(kind, x_r):
    which = {"euler_zyz": 0, "euler_zyx": 1}
    if kind not in which:
        return False
    beta = np.asarray(x_r, dtype=float).ravel()[1]
    return bool(np.abs([np.sin(beta), np.cos(beta)])[which[kind]] < 1e-9)
