# s19: geometer: Rodrigues rotations, cross products and volumes (Gram-Schmidt, cofactor inverses), comments that draw the picture
def E_position(kind, x_p):
    def inverse(F):
        # the rows of F^-1 are the cross products of F's columns over the volume they span
        c0, c1, c2 = F[:, 0], F[:, 1], F[:, 2]
        volume = c0 @ np.cross(c1, c2)
        return np.array([np.cross(c1, c2), np.cross(c2, c0), np.cross(c0, c1)]) / volume

    u = np.asarray(x_p, dtype=float).ravel()
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        rho, phi, _ = u
        # nudging rho, phi, z moves the point radially, tangentially (rho times as far) and up
        F = np.column_stack([[np.cos(phi), np.sin(phi), 0], [-rho * np.sin(phi), rho * np.cos(phi), 0], [0, 0, 1]])
        return inverse(F)
    if kind == "spherical":
        r, th, ph = u
        e_r = np.array([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])
        e_th = np.array([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), -np.sin(th)])
        e_ph = np.array([-np.sin(ph), np.cos(ph), 0.0])
        return inverse(np.column_stack([e_r, r * e_th, r * np.sin(th) * e_ph]))
    raise ValueError("unknown kind: %s" % kind)


def E_rotation(kind, x_r):
    def rodrigues(axis, angle):
        K = np.cross(np.eye(3), axis)
        return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)

    x = np.asarray(x_r, dtype=float).ravel()
    ex, ey, ez = np.eye(3)
    if kind in ("euler_zyz", "euler_zyx"):
        after_first = rodrigues(ez, x[0])
        after_second = after_first @ rodrigues(ey, x[1])
        B = np.column_stack([ez, after_first @ ey, after_second @ (ez if kind == "euler_zyz" else ex)])
        b0, b1, b2 = B.T
        return np.array([np.cross(b1, b2), np.cross(b2, b0), np.cross(b0, b1)]) / (b0 @ np.cross(b1, b2))
    if kind == "quaternion":
        eta, eps = x[0], x[1:]
        return 0.5 * np.r_[[-eps], eta * np.eye(3) - np.cross(np.eye(3), eps)]
    if kind == "direction_cosines":
        # each column r_k of R is an arrow glued to the body: r_k_dot = omega x r_k = -hat(r_k) omega
        return np.concatenate([-np.cross(np.eye(3), r) for r in x.reshape(3, 3)])
    raise ValueError("unknown kind: %s" % kind)


def analytic_jacobian(J0, E_p, E_r):
    E_p, E_r = np.asarray(E_p, dtype=float), np.asarray(E_r, dtype=float)
    # column i: the coordinate rates when joint i alone moves at unit rate
    return np.column_stack([np.r_[E_p @ twist[:3], E_r @ twist[3:]]
                            for twist in np.asarray(J0, dtype=float).reshape(6, -1).T])


def representation_singular(kind, x_r):
    if kind not in ("euler_zyz", "euler_zyx"):
        return False        # quaternions and direction cosines never lock
    beta = float(np.asarray(x_r, dtype=float).ravel()[1])
    # gimbal lock: the third axis, R_y(beta) z (ZYZ) or R_y(beta) x (ZYX), lies on the z line of the first
    # turn (alpha turns both about z alike, so it plays no part); the cross product then has length 0:
    # |sin(beta)| for ZYZ, |cos(beta)| for ZYX
    third = np.array([np.sin(beta), 0.0, np.cos(beta)]) if kind == "euler_zyz" else np.array([np.cos(beta), 0.0, -np.sin(beta)])
    return bool(np.linalg.norm(np.cross(third, [0.0, 0.0, 1.0])) < 1e-9)
