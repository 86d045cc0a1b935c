# s16: screw-theory thinker: twists, 4x4 homogeneous matrices and 6x6 adjoint/shift matrices for every step
def E_position(kind, x_p):
    u = np.asarray(x_p, dtype=float).ravel()
    if kind == "cartesian":
        F = np.eye(3)
    elif kind == "cylindrical":
        F = np.array([[np.cos(u[1]), -u[0] * np.sin(u[1]), 0.0],
                      [np.sin(u[1]), u[0] * np.cos(u[1]), 0.0],
                      [0.0, 0.0, 1.0]])
    elif kind == "spherical":
        r, t, f = u
        F = np.array([[np.sin(t) * np.cos(f), r * np.cos(t) * np.cos(f), -r * np.sin(t) * np.sin(f)],
                      [np.sin(t) * np.sin(f), r * np.cos(t) * np.sin(f), r * np.sin(t) * np.cos(f)],
                      [np.cos(t), -r * np.sin(t), 0.0]])
    else:
        raise ValueError(f"unknown kind {kind!r}")
    return np.linalg.solve(F, np.eye(3))


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).ravel()

    def exp_so3(axis, angle):
        K = np.cross(np.eye(3), axis)
        return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K

    basis = np.eye(3)
    if kind in ("euler_zyz", "euler_zyx"):
        R1 = exp_so3(basis[2], x[0])
        R2 = R1 @ exp_so3(basis[1], x[1])
        B = np.column_stack([basis[2], R1 @ basis[1], R2 @ (basis[2] if kind == "euler_zyz" else basis[0])])
        return np.linalg.solve(B, np.eye(3))
    # the other two are linear in omega: probe them with the unit angular velocities
    if kind == "quaternion":
        eta, eps = x[0], x[1:]
        rate = lambda w: 0.5 * np.concatenate([[-eps @ w], eta * w - np.cross(eps, w)])
    elif kind == "direction_cosines":
        R = x.reshape(3, 3).T                        # columns r1, r2, r3
        rate = lambda w: (np.cross(np.eye(3), w) @ R).T.ravel()   # R_dot = hat(w) R, stacked by columns
    else:
        raise ValueError(f"unknown kind {kind!r}")
    return np.column_stack([rate(w) for w in basis])


def analytic_jacobian(J0, E_p, E_r):
    E_p = np.asarray(E_p, dtype=float)
    E_r = np.asarray(E_r, dtype=float)
    E = np.block([[E_p, np.zeros((3, 3))], [np.zeros((E_r.shape[0], 3)), E_r]])
    return E @ np.asarray(J0, dtype=float).reshape(6, -1)


def representation_singular(kind, x_r):
    if kind not in ("euler_zyz", "euler_zyx"):
        return False
    beta = float(np.asarray(x_r, dtype=float).ravel()[1])
    trig = np.sin if kind == "euler_zyz" else np.cos
    return bool(abs(trig(beta)) < 1e-9)
