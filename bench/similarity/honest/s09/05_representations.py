# s09: MATLAB habits: preallocate with np.zeros and fill by index, 1-based loop counters, np.dot for products
def E_position(kind, x_p):
    x = np.array(x_p, dtype=float).ravel()
    if kind == "cartesian":
        return np.eye(3)
    F = np.zeros((3, 3))   # d(x, y, z) / d(x_p), then inverted
    if kind == "cylindrical":
        F[0, 0] = np.cos(x[1])
        F[0, 1] = -x[0] * np.sin(x[1])
        F[1, 0] = np.sin(x[1])
        F[1, 1] = x[0] * np.cos(x[1])
        F[2, 2] = 1.0
    else:
        r, th, ph = x[0], x[1], x[2]
        F[0, 0] = np.sin(th) * np.cos(ph)
        F[0, 1] = r * np.cos(th) * np.cos(ph)
        F[0, 2] = -r * np.sin(th) * np.sin(ph)
        F[1, 0] = np.sin(th) * np.sin(ph)
        F[1, 1] = r * np.cos(th) * np.sin(ph)
        F[1, 2] = r * np.sin(th) * np.cos(ph)
        F[2, 0] = np.cos(th)
        F[2, 1] = -r * np.sin(th)
    return np.linalg.inv(F)


def E_rotation(kind, x_r):
    x = np.array(x_r, dtype=float).ravel()
    if kind == "euler_zyz" or kind == "euler_zyx":
        ca, sa = np.cos(x[0]), np.sin(x[0])
        cb, sb = np.cos(x[1]), np.sin(x[1])
        B = np.zeros((3, 3))
        B[2, 0] = 1.0
        B[0, 1] = -sa
        B[1, 1] = ca
        if kind == "euler_zyz":
            B[0, 2] = ca * sb
            B[1, 2] = sa * sb
            B[2, 2] = cb
        else:
            B[0, 2] = ca * cb
            B[1, 2] = sa * cb
            B[2, 2] = -sb
        return np.linalg.inv(B)
    if kind == "quaternion":
        E = np.zeros((4, 3))
        E[0, :] = -0.5 * x[1:4]
        for k in range(1, 4):
            E[k, k - 1] = 0.5 * x[0]
        E[1, 1] = 0.5 * x[3]
        E[1, 2] = -0.5 * x[2]
        E[2, 0] = -0.5 * x[3]
        E[2, 2] = 0.5 * x[1]
        E[3, 0] = 0.5 * x[2]
        E[3, 1] = -0.5 * x[1]
        return E
    E = np.zeros((9, 3))
    for k in range(1, 4):
        r = x[3 * (k - 1):3 * k]
        i0 = 3 * (k - 1)
        E[i0, 1] = r[2]
        E[i0, 2] = -r[1]
        E[i0 + 1, 0] = -r[2]
        E[i0 + 1, 2] = r[0]
        E[i0 + 2, 0] = r[1]
        E[i0 + 2, 1] = -r[0]
    return E


def analytic_jacobian(J0, E_p, E_r):
    J = np.array(J0, dtype=float).reshape(6, -1)
    Er = np.array(E_r, dtype=float).reshape(-1, 3)
    k = Er.shape[0]
    E = np.zeros((3 + k, 6))
    E[0:3, 0:3] = np.array(E_p, dtype=float)
    E[3:3 + k, 3:6] = Er
    return np.dot(E, J)


def representation_singular(kind, x_r):
    x = np.array(x_r, dtype=float).ravel()
    if kind == "euler_zyz":
        return bool(np.abs(np.sin(x[1])) < 1e-9)
    elif kind == "euler_zyx":
        return bool(np.abs(np.cos(x[1])) < 1e-9)
    else:
        return False
