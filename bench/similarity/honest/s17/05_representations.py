# s17: linear-algebra person: np.dot, np.linalg.solve/lstsq instead of inverses and transposes, QR and eigh, Kronecker products
def E_position(kind, x_p):
    c1, c2, c3 = np.asarray(x_p, dtype=float).reshape(-1)
    if kind == "cartesian":
        F = np.eye(3)
    elif kind == "cylindrical":
        F = np.array([[np.cos(c2), -c1 * np.sin(c2), 0], [np.sin(c2), c1 * np.cos(c2), 0], [0, 0, 1]], dtype=float)
    elif kind == "spherical":
        F = np.array([[np.sin(c2) * np.cos(c3), c1 * np.cos(c2) * np.cos(c3), -c1 * np.sin(c2) * np.sin(c3)],
                      [np.sin(c2) * np.sin(c3), c1 * np.cos(c2) * np.sin(c3), c1 * np.sin(c2) * np.cos(c3)],
                      [np.cos(c2), -c1 * np.sin(c2), 0.0]])
    else:
        raise ValueError("unknown kind " + repr(kind))
    return np.linalg.pinv(F)


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).reshape(-1)

    def hat(u):
        M = np.zeros((3, 3))
        M[[2, 0, 1], [1, 2, 0]] = u
        return M - M.T

    def rot(axis, t):
        K = hat(np.eye(3)[axis])
        return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * np.dot(K, K)

    if kind in ("euler_zyz", "euler_zyx"):
        last = 2 if kind == "euler_zyz" else 0
        factors = [rot(2, x[0]), rot(1, x[1]), rot(last, x[2])]
        axes = [2, 1, last]
        R = np.linalg.multi_dot(factors)
        B = np.zeros((3, 3))
        for k in range(3):
            # dR/dx_k: the k-th factor differentiated, d/dt rot(a, t) = rot(a, t) hat(e_a)
            d = [f if j != k else np.dot(f, hat(np.eye(3)[axes[k]])) for j, f in enumerate(factors)]
            W = np.dot(np.linalg.multi_dot(d), R.T)            # hat of the angular velocity per unit rate
            B[:, k] = [W[2, 1], W[0, 2], W[1, 0]]
        return np.linalg.solve(B, np.eye(3))
    if kind == "quaternion":
        return 0.5 * np.vstack([-x[1:], x[0] * np.eye(3) - hat(x[1:])])
    if kind == "direction_cosines":
        R = x.reshape(3, 3).T
        # vec(hat(w) R) = (R^T kron I) vec(hat(w)) and vec(hat(w)) = G w   (vec stacks columns)
        G = np.column_stack([hat(e).ravel(order="F") for e in np.eye(3)])
        return np.dot(np.kron(R.T, np.eye(3)), G)
    raise ValueError("unknown kind " + repr(kind))


def analytic_jacobian(J0, E_p, E_r):
    E_p = np.asarray(E_p, dtype=float)
    E_r = np.asarray(E_r, dtype=float)
    k = E_r.shape[0]
    E = np.zeros((3 + k, 6))
    E[:3, :3] = E_p
    E[3:, 3:] = E_r
    return np.dot(E, np.asarray(J0, dtype=float).reshape(6, -1))


def representation_singular(kind, x_r):
    import math
    beta = float(np.asarray(x_r, dtype=float).reshape(-1)[1])
    trig = {"euler_zyz": math.sin, "euler_zyx": math.cos}.get(kind)
    return trig is not None and math.isclose(trig(beta), 0.0, rel_tol=0.0, abs_tol=1e-9)
