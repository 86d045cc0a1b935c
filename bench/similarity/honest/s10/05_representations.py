# s10: functional style: comprehensions, map/zip/reduce, np.stack, and the .dot method instead of @
def E_position(kind, x_p):
    a, b, c = np.asarray(x_p, dtype=float).ravel()
    s, co = np.sin, np.cos
    forward = {
        "cartesian": lambda: np.eye(3),
        "cylindrical": lambda: np.array([[co(b), -a * s(b), 0.0], [s(b), a * co(b), 0.0], [0.0, 0.0, 1.0]]),
        "spherical": lambda: np.array([[s(b) * co(c), a * co(b) * co(c), -a * s(b) * s(c)],
                                       [s(b) * s(c), a * co(b) * s(c), a * s(b) * co(c)],
                                       [co(b), -a * s(b), 0.0]]),
    }
    return np.linalg.pinv(forward[kind]())


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).ravel()
    cross_cols = lambda u: np.stack([np.cross(e, u) for e in np.eye(3)], axis=1)  # = -skew(u)
    if kind == "euler_zyz":
        ca, sa, b = np.cos(x[0]), np.sin(x[0]), x[1]
        return np.array([[-ca / np.tan(b), -sa / np.tan(b), 1.0], [-sa, ca, 0.0], [ca / np.sin(b), sa / np.sin(b), 0.0]])
    if kind == "euler_zyx":
        ca, sa, b = np.cos(x[0]), np.sin(x[0]), x[1]
        return np.array([[ca * np.tan(b), sa * np.tan(b), 1.0], [-sa, ca, 0.0], [ca / np.cos(b), sa / np.cos(b), 0.0]])
    if kind == "quaternion":
        return 0.5 * np.concatenate([-x[None, 1:], x[0] * np.eye(3) + cross_cols(x[1:])])
    return np.concatenate([cross_cols(r) for r in x.reshape(3, 3)])


def analytic_jacobian(J0, E_p, E_r):
    J = np.asarray(J0, dtype=float).reshape(6, -1)
    E_p, E_r = (np.atleast_2d(np.asarray(E, dtype=float)) for E in (E_p, E_r))
    return np.concatenate([E_p.dot(J[:3]), E_r.dot(J[3:])])


def representation_singular(kind, x_r):
    import math

    lock = {"euler_zyz": math.sin, "euler_zyx": math.cos}.get(kind)
    return lock is not None and abs(lock(float(np.ravel(x_r)[1]))) < 1e-9
