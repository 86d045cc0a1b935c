# s06: defensive programmer: np.asarray with dtype, shape checks, asserts and ValueErrors before any maths
def E_position(kind, x_p):
    x_p = np.asarray(x_p, dtype=np.float64)
    if x_p.size != 3:
        raise ValueError(f"x_p must have 3 numbers, got shape {x_p.shape}")
    a, b, c = x_p.reshape(3)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        if abs(a) < 1e-12:
            raise ValueError("E_p does not exist on the axis rho = 0")
        R_z_T = np.array([[np.cos(b), np.sin(b), 0.0], [-np.sin(b), np.cos(b), 0.0], [0.0, 0.0, 1.0]])
        return np.diag([1.0, 1.0 / a, 1.0]) @ R_z_T
    if kind == "spherical":
        if abs(a) < 1e-12 or abs(np.sin(b)) < 1e-12:
            raise ValueError("E_p does not exist at r = 0 or sin(theta) = 0")
        st, ct, sf, cf = np.sin(b), np.cos(b), np.sin(c), np.cos(c)
        return np.array([[st * cf, st * sf, ct],
                         [ct * cf / a, ct * sf / a, -st / a],
                         [-sf / (a * st), cf / (a * st), 0.0]])
    raise ValueError(f"unknown kind {kind!r}: use 'cartesian', 'cylindrical' or 'spherical'")


def E_rotation(kind, x_r):
    x_r = np.asarray(x_r, dtype=np.float64).reshape(-1)
    sizes = {"euler_zyz": 3, "euler_zyx": 3, "quaternion": 4, "direction_cosines": 9}
    if kind not in sizes:
        raise ValueError(f"unknown kind {kind!r}: use one of {sorted(sizes)}")
    if x_r.size != sizes[kind]:
        raise ValueError(f"{kind} needs {sizes[kind]} numbers, got {x_r.size}")
    if kind in ("euler_zyz", "euler_zyx"):
        ca, sa, cb, sb = np.cos(x_r[0]), np.sin(x_r[0]), np.cos(x_r[1]), np.sin(x_r[1])
        lock = sb if kind == "euler_zyz" else cb
        if abs(lock) < 1e-9:
            raise ValueError(f"{kind} is at a representation singularity: E_r does not exist here")
        if kind == "euler_zyz":
            E = np.array([[-ca * cb / sb, -sa * cb / sb, 1.0], [-sa, ca, 0.0], [ca / sb, sa / sb, 0.0]])
        else:
            E = np.array([[ca * sb / cb, sa * sb / cb, 1.0], [-sa, ca, 0.0], [ca / cb, sa / cb, 0.0]])
        return E
    if kind == "quaternion":
        eta, eps = x_r[0], x_r[1:]
        eps_hat = np.array([[0.0, -eps[2], eps[1]], [eps[2], 0.0, -eps[0]], [-eps[1], eps[0], 0.0]])
        E = np.empty((4, 3))
        E[0] = -0.5 * eps
        E[1:] = 0.5 * (eta * np.eye(3) - eps_hat)
        return E
    R = x_r.reshape(3, 3, order="F")  # the columns r1, r2, r3 were stacked
    E = np.empty((9, 3))
    for k in range(3):
        r = R[:, k]
        E[3 * k:3 * k + 3] = -np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    return E


def analytic_jacobian(J0, E_p, E_r):
    J0 = np.asarray(J0, dtype=np.float64)
    if J0.ndim == 1:
        J0 = J0.reshape(6, 1)
    E_p = np.asarray(E_p, dtype=np.float64)
    E_r = np.asarray(E_r, dtype=np.float64)
    if E_r.ndim == 1:
        E_r = E_r.reshape(1, 3)
    if J0.shape[0] != 6:
        raise ValueError(f"J0 must have 6 rows [v; omega], got shape {J0.shape}")
    if E_p.shape != (3, 3) or E_r.ndim != 2 or E_r.shape[1] != 3:
        raise ValueError("E_p must be (3, 3) and E_r (k, 3)")
    J_a = np.vstack([E_p @ J0[:3], E_r @ J0[3:]])
    assert J_a.shape == (3 + E_r.shape[0], J0.shape[1])
    return J_a


def representation_singular(kind, x_r):
    x_r = np.asarray(x_r, dtype=np.float64).reshape(-1)
    if kind == "euler_zyz":
        if x_r.size != 3:
            raise ValueError("euler_zyz needs 3 angles")
        return bool(abs(np.sin(x_r[1])) < 1e-9)
    if kind == "euler_zyx":
        if x_r.size != 3:
            raise ValueError("euler_zyx needs 3 angles")
        return bool(abs(np.cos(x_r[1])) < 1e-9)
    if kind in ("quaternion", "direction_cosines"):
        return False
    raise ValueError(f"unknown kind {kind!r}")
