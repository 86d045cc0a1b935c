# s02: terse vectorised numpy, one-liners, np.cross / np.block / broadcasting, @ everywhere
def E_position(kind, x_p):
    a, b, c = np.asarray(x_p, float).ravel()
    forward = {
        "cartesian": lambda: np.eye(3),
        "cylindrical": lambda: np.array([[np.cos(b), -a * np.sin(b), 0], [np.sin(b), a * np.cos(b), 0], [0, 0, 1]]),
        "spherical": lambda: np.array([[np.sin(b) * np.cos(c), a * np.cos(b) * np.cos(c), -a * np.sin(b) * np.sin(c)],
                                       [np.sin(b) * np.sin(c), a * np.cos(b) * np.sin(c), a * np.sin(b) * np.cos(c)],
                                       [np.cos(b), -a * np.sin(b), 0]]),
    }[kind]
    return np.linalg.inv(forward())


def E_rotation(kind, x_r):
    x = np.asarray(x_r, float).ravel()
    if kind.startswith("euler"):
        al, be = x[:2]
        Rz = np.array([[np.cos(al), -np.sin(al), 0], [np.sin(al), np.cos(al), 0], [0, 0, 1]])
        Ry = np.array([[np.cos(be), 0, np.sin(be)], [0, 1, 0], [-np.sin(be), 0, np.cos(be)]])
        last = np.eye(3)[2 if kind == "euler_zyz" else 0]
        return np.linalg.inv(np.column_stack([np.eye(3)[2], Rz @ np.eye(3)[1], Rz @ Ry @ last]))
    if kind == "quaternion":
        return 0.5 * np.vstack([-x[1:], x[0] * np.eye(3) - np.cross(np.eye(3), x[1:])])
    return -np.cross(np.eye(3), x.reshape(3, 1, 3)).reshape(9, 3)


def analytic_jacobian(J0, E_p, E_r):
    E_r = np.atleast_2d(np.asarray(E_r, float))
    return np.block([[np.asarray(E_p, float), np.zeros((3, 3))], [np.zeros((len(E_r), 3)), E_r]]) @ np.asarray(J0, float).reshape(6, -1)


def representation_singular(kind, x_r):
    return abs({"euler_zyz": np.sin, "euler_zyx": np.cos}.get(kind, lambda b: 1.0)(np.asarray(x_r, float).ravel()[1])) < 1e-9
