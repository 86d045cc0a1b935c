# s11: functional style: comprehensions, map/zip, functools.reduce and small lambdas, no explicit index loops
def E_position(kind, x_p):
    a, b, c = map(float, np.ravel(x_p))
    forward = {
        "cartesian": lambda: np.eye(3),
        "cylindrical": lambda: np.array([[np.cos(b), -a * np.sin(b), 0.0],
                                         [np.sin(b), a * np.cos(b), 0.0],
                                         [0.0, 0.0, 1.0]]),
        "spherical": lambda: np.array([[np.sin(b) * np.cos(c), a * np.cos(b) * np.cos(c), -a * np.sin(b) * np.sin(c)],
                                       [np.sin(b) * np.sin(c), a * np.cos(b) * np.sin(c), a * np.sin(b) * np.cos(c)],
                                       [np.cos(b), -a * np.sin(b), 0.0]]),
    }
    return np.linalg.inv(forward[kind]())


def E_rotation(kind, x_r):
    from functools import reduce
    x = np.array(x_r, dtype=float).ravel()
    hat = lambda u: np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    turn = lambda axis, t: np.eye(3) + np.sin(t) * hat(axis) + (1 - np.cos(t)) * hat(axis) @ hat(axis)
    ex, ey, ez = np.eye(3)
    if kind in ("euler_zyz", "euler_zyx"):
        last = ez if kind == "euler_zyz" else ex
        turns = [np.eye(3), turn(ez, x[0]), reduce(np.matmul, [turn(ez, x[0]), turn(ey, x[1])])]
        B = np.column_stack([R @ axis for R, axis in zip(turns, (ez, ey, last))])
        return np.linalg.inv(B)
    if kind == "quaternion":
        eta, eps = x[0], x[1:]
        return 0.5 * np.vstack([-eps[None, :], eta * np.eye(3) - hat(eps)])
    if kind == "direction_cosines":
        return np.vstack([-hat(r) for r in x.reshape(3, 3)])
    raise ValueError(f"unknown kind {kind!r}")


def analytic_jacobian(J0, E_p, E_r):
    J = np.asarray(J0, dtype=float).reshape(6, -1)
    return np.vstack([np.asarray(E, dtype=float) @ half for E, half in zip((E_p, E_r), (J[:3], J[3:]))])


def representation_singular(kind, x_r):
    tests = {"euler_zyz": lambda beta: abs(np.sin(beta)) < 1e-9,
             "euler_zyx": lambda beta: abs(np.cos(beta)) < 1e-9}
    return bool(tests[kind](float(np.ravel(x_r)[1]))) if kind in tests else False
