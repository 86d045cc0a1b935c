# s05: math-textbook style, single-letter names as on the blackboard, the Levi-Civita symbol where it fits
def E_position(kind, x_p):
    # E_p = diag(1/h_1, 1/h_2, 1/h_3) [e_1; e_2; e_3]: unit vectors of the coordinates, over the scale factors
    a, b, c = np.asarray(x_p, dtype=float).ravel()
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        U = np.array([[np.cos(b), np.sin(b), 0.0], [-np.sin(b), np.cos(b), 0.0], [0.0, 0.0, 1.0]])
        h = np.array([1.0, a, 1.0])
    else:
        U = np.array([[np.sin(b) * np.cos(c), np.sin(b) * np.sin(c), np.cos(b)],
                      [np.cos(b) * np.cos(c), np.cos(b) * np.sin(c), -np.sin(b)],
                      [-np.sin(c), np.cos(c), 0.0]])
        h = np.array([1.0, a, a * np.sin(b)])
    return np.diag(1.0 / h) @ U


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).ravel()

    def H(u):
        return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])

    if kind in ("euler_zyz", "euler_zyx"):
        a, b = x[0], x[1]
        Z = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
        Y = np.array([[np.cos(b), 0.0, np.sin(b)], [0.0, 1.0, 0.0], [-np.sin(b), 0.0, np.cos(b)]])
        k = 2 if kind == "euler_zyz" else 0
        B = np.column_stack((np.eye(3)[:, 2], Z[:, 1], (Z @ Y)[:, k]))
        return np.linalg.solve(B, np.eye(3))
    if kind == "quaternion":
        h, e = x[0], x[1:]
        return 0.5 * np.vstack((-e, h * np.eye(3) - H(e)))
    return np.vstack([-H(x[3 * k:3 * k + 3]) for k in range(3)])


def analytic_jacobian(J0, E_p, E_r):
    P = np.asarray(E_p, dtype=float)
    Q = np.atleast_2d(np.asarray(E_r, dtype=float))
    k = Q.shape[0]
    E = np.zeros((3 + k, 6))
    E[:3, :3], E[3:, 3:] = P, Q
    return E @ np.asarray(J0, dtype=float).reshape(6, -1)


def representation_singular(kind, x_r):
    b = np.asarray(x_r, dtype=float).ravel()[1]
    if kind == "euler_zyz":
        return abs(np.sin(b)) < 1e-9
    if kind == "euler_zyx":
        return abs(np.cos(b)) < 1e-9
    return False
