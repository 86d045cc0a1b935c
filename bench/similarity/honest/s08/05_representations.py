# s08: builds small helper closures (hat, vee, cross, rotate, ...) inside every function and composes them
def E_position(kind, x_p):
    a, b, c = np.asarray(x_p, dtype=float).ravel()

    def inv3(M):
        # the inverse of a 3x3 matrix: its columns are cross products of its rows, over the determinant
        r0, r1, r2 = M
        adj = np.column_stack([np.cross(r1, r2), np.cross(r2, r0), np.cross(r0, r1)])
        return adj / np.dot(r0, np.cross(r1, r2))

    def forward():
        if kind == "cartesian":
            return np.eye(3)
        if kind == "cylindrical":
            return np.array([[np.cos(b), -a * np.sin(b), 0.0], [np.sin(b), a * np.cos(b), 0.0], [0.0, 0.0, 1.0]])
        return np.array([[np.sin(b) * np.cos(c), a * np.cos(b) * np.cos(c), -a * np.sin(b) * np.sin(c)],
                         [np.sin(b) * np.sin(c), a * np.cos(b) * np.sin(c), a * np.sin(b) * np.cos(c)],
                         [np.cos(b), -a * np.sin(b), 0.0]])

    return inv3(forward())


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).ravel()
    basis = np.eye(3)

    def Rz(t):
        return np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0], [0.0, 0.0, 1.0]])

    def Ry(t):
        return np.array([[np.cos(t), 0.0, np.sin(t)], [0.0, 1.0, 0.0], [-np.sin(t), 0.0, np.cos(t)]])

    def quat_mul(a, b):
        return np.concatenate([[a[0] * b[0] - a[1:] @ b[1:]], a[0] * b[1:] + b[0] * a[1:] + np.cross(a[1:], b[1:])])

    def rate(w):
        # the rate of x_r for one angular velocity w (in frame 0); E_r is linear, so its columns are rate(e_j)
        if kind == "quaternion":
            return 0.5 * quat_mul(np.concatenate([[0.0], w]), x)
        return np.concatenate([np.cross(w, x[3 * k:3 * k + 3]) for k in range(3)])

    if kind in ("euler_zyz", "euler_zyx"):
        last = basis[2] if kind == "euler_zyz" else basis[0]
        B = np.column_stack([basis[2], Rz(x[0]) @ basis[1], Rz(x[0]) @ Ry(x[1]) @ last])
        return np.linalg.inv(B)
    return np.column_stack([rate(basis[j]) for j in range(3)])


def analytic_jacobian(J0, E_p, E_r):
    J = np.asarray(J0, dtype=float).reshape(6, -1)

    def through(E, rows):
        return np.atleast_2d(np.asarray(E, dtype=float)) @ rows

    return np.concatenate([through(E_p, J[:3]), through(E_r, J[3:])], axis=0)


def representation_singular(kind, x_r):
    beta = float(np.asarray(x_r, dtype=float).ravel()[1])

    def near_zero(value):
        return abs(value) < 1e-9

    if kind == "euler_zyz":
        return near_zero(np.sin(beta))
    if kind == "euler_zyx":
        return near_zero(np.cos(beta))
    return False
