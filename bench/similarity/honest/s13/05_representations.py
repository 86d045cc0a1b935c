# s13: structural pattern matching (match/case), guard clauses, annotated locals, closed-form formulas
def E_position(kind, x_p):
    u, v, w = (float(c) for c in np.ravel(x_p))
    match kind:
        case "cartesian":
            return np.eye(3)
        case "cylindrical":
            c, s = np.cos(v), np.sin(v)
            return np.array([[c, s, 0.0], [-s / u, c / u, 0.0], [0.0, 0.0, 1.0]])
        case "spherical":
            st, ct, sp_, cp = np.sin(v), np.cos(v), np.sin(w), np.cos(w)
            return np.array([[st * cp, st * sp_, ct],
                             [ct * cp / u, ct * sp_ / u, -st / u],
                             [-sp_ / (u * st), cp / (u * st), 0.0]])
        case _:
            raise ValueError(f"unknown position kind {kind!r}")


def E_rotation(kind, x_r):
    x: np.ndarray = np.asarray(x_r, dtype=float).ravel()
    match kind:
        case "euler_zyz":
            ca, sa, cb, sb = np.cos(x[0]), np.sin(x[0]), np.cos(x[1]), np.sin(x[1])
            return np.array([[-ca * cb / sb, -sa * cb / sb, 1.0],
                             [-sa, ca, 0.0],
                             [ca / sb, sa / sb, 0.0]])
        case "euler_zyx":
            ca, sa, cb, sb = np.cos(x[0]), np.sin(x[0]), np.cos(x[1]), np.sin(x[1])
            return np.array([[ca * sb / cb, sa * sb / cb, 1.0],
                             [-sa, ca, 0.0],
                             [ca / cb, sa / cb, 0.0]])
        case "quaternion":
            eta, e1, e2, e3 = x
            return 0.5 * np.array([[-e1, -e2, -e3],
                                   [eta, e3, -e2],
                                   [-e3, eta, e1],
                                   [e2, -e1, eta]])
        case "direction_cosines":
            blocks = []
            for k in range(3):
                r1, r2, r3 = x[3 * k:3 * k + 3]
                blocks.append(np.array([[0.0, r3, -r2], [-r3, 0.0, r1], [r2, -r1, 0.0]]))
            return np.vstack(blocks)
        case _:
            raise ValueError(f"unknown orientation kind {kind!r}")


def analytic_jacobian(J0, E_p, E_r):
    J: np.ndarray = np.asarray(J0, dtype=float)
    if J.ndim == 1:
        J = J.reshape(6, 1)
    return np.concatenate([np.asarray(E_p, dtype=float) @ J[:3], np.asarray(E_r, dtype=float) @ J[3:]], axis=0)


def representation_singular(kind, x_r):
    match kind:
        case "euler_zyz":
            return bool(abs(np.sin(float(np.ravel(x_r)[1]))) < 1e-9)
        case "euler_zyx":
            return bool(abs(np.cos(float(np.ravel(x_r)[1]))) < 1e-9)
        case "quaternion" | "direction_cosines":
            return False
        case _:
            raise ValueError(f"unknown orientation kind {kind!r}")
