# s04: writes every matrix as an np.array([[...]]) literal, vectors as explicit columns
def E_position(kind, x_p):
    a, b, c = np.asarray(x_p, dtype=float).flatten()
    if kind == "cartesian":
        return np.array([[1.0, 0.0, 0.0],
                         [0.0, 1.0, 0.0],
                         [0.0, 0.0, 1.0]])
    if kind == "cylindrical":
        return np.array([[np.cos(b), np.sin(b), 0.0],
                         [-np.sin(b) / a, np.cos(b) / a, 0.0],
                         [0.0, 0.0, 1.0]])
    forward = np.array([[np.sin(b) * np.cos(c), a * np.cos(b) * np.cos(c), -a * np.sin(b) * np.sin(c)],
                        [np.sin(b) * np.sin(c), a * np.cos(b) * np.sin(c), a * np.sin(b) * np.cos(c)],
                        [np.cos(b), -a * np.sin(b), 0.0]])
    return np.linalg.solve(forward, np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]))


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).flatten()
    if kind == "euler_zyz":
        ca, sa, cb, sb = np.cos(x[0]), np.sin(x[0]), np.cos(x[1]), np.sin(x[1])
        return np.array([[-ca * cb, -sa * cb, sb],
                         [-sa * sb, ca * sb, 0.0],
                         [ca, sa, 0.0]]) / sb
    if kind == "euler_zyx":
        ca, sa, cb, sb = np.cos(x[0]), np.sin(x[0]), np.cos(x[1]), np.sin(x[1])
        return np.array([[ca * sb, sa * sb, cb],
                         [-sa * cb, ca * cb, 0.0],
                         [ca, sa, 0.0]]) / cb
    if kind == "quaternion":
        n, e1, e2, e3 = x
        return 0.5 * np.array([[-e1, -e2, -e3],
                               [n, e3, -e2],
                               [-e3, n, e1],
                               [e2, -e1, n]])
    r1x, r1y, r1z, r2x, r2y, r2z, r3x, r3y, r3z = x
    return np.array([[0.0, r1z, -r1y],
                     [-r1z, 0.0, r1x],
                     [r1y, -r1x, 0.0],
                     [0.0, r2z, -r2y],
                     [-r2z, 0.0, r2x],
                     [r2y, -r2x, 0.0],
                     [0.0, r3z, -r3y],
                     [-r3z, 0.0, r3x],
                     [r3y, -r3x, 0.0]])


def analytic_jacobian(J0, E_p, E_r):
    Ep = np.asarray(E_p, dtype=float).reshape(3, 3)
    Er = np.asarray(E_r, dtype=float).reshape(-1, 3)
    top = np.hstack([Ep, np.zeros((3, 3))])
    bottom = np.hstack([np.zeros((Er.shape[0], 3)), Er])
    return np.vstack([top, bottom]) @ np.asarray(J0, dtype=float).reshape(6, -1)


def representation_singular(kind, x_r):
    beta = np.asarray(x_r, dtype=float).flatten()[1]
    if kind in ("euler_zyz",):
        return bool(np.abs(np.sin(beta)) < 1e-9)
    if kind in ("euler_zyx",):
        return bool(np.abs(np.cos(beta)) < 1e-9)
    return False
