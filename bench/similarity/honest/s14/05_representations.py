# s14: recursion and while loops: recursive helpers instead of for loops, counters, sums built up term by term
def E_position(kind, x_p):
    x_p = np.asarray(x_p, dtype=float).ravel()
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        rho, phi = x_p[0], x_p[1]
        F = np.array([[np.cos(phi), -rho * np.sin(phi), 0.0],
                      [np.sin(phi), rho * np.cos(phi), 0.0],
                      [0.0, 0.0, 1.0]])
    else:
        r, th, ph = x_p
        F = np.array([[np.sin(th) * np.cos(ph), r * np.cos(th) * np.cos(ph), -r * np.sin(th) * np.sin(ph)],
                      [np.sin(th) * np.sin(ph), r * np.cos(th) * np.sin(ph), r * np.sin(th) * np.cos(ph)],
                      [np.cos(th), -r * np.sin(th), 0.0]])
    # the columns of F are orthogonal, so F^-1 = diag(1/|f_k|^2) F^T
    return (F / np.sum(F * F, axis=0)).T


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).ravel()

    def hat(u):
        return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])

    def rot(axis, t):
        # exp(t hat(axis)) summed as its power series until the terms vanish
        A, term, total, k = t * hat(axis), np.eye(3), np.eye(3), 1
        while np.abs(term).max() > 1e-18:
            term = term @ A / k
            total = total + term
            k += 1
        return total

    e = np.eye(3)
    if kind == "euler_zyz" or kind == "euler_zyx":
        Rz = rot(e[2], x[0])
        third = e[2] if kind == "euler_zyz" else e[0]
        B = np.column_stack((e[2], Rz @ e[1], Rz @ rot(e[1], x[1]) @ third))
        return np.linalg.inv(B)
    if kind == "quaternion":
        eta, eps = x[0], x[1:]
        return 0.5 * np.vstack((-eps, eta * np.eye(3) - hat(eps)))
    if kind == "direction_cosines":
        def stack(k):
            if k == 3:
                return np.zeros((0, 3))
            return np.vstack((-hat(x[3 * k:3 * k + 3]), stack(k + 1)))
        return stack(0)
    raise ValueError("unknown kind: " + str(kind))


def analytic_jacobian(J0, E_p, E_r):
    J = np.asarray(J0, dtype=float).reshape(6, -1)
    return np.vstack((np.dot(np.asarray(E_p, dtype=float), J[:3]), np.dot(np.asarray(E_r, dtype=float), J[3:])))


def representation_singular(kind, x_r):
    if kind == "euler_zyz":
        return abs(np.sin(np.asarray(x_r, dtype=float).ravel()[1])) < 1e-9
    elif kind == "euler_zyx":
        return abs(np.cos(np.asarray(x_r, dtype=float).ravel()[1])) < 1e-9
    else:
        return False
