# s01: long explicit element-by-element code, many named intermediate variables, a comment on every step
def E_position(kind, x_p):
    coords = np.array(x_p, dtype=float).reshape(3)
    E_p = np.zeros((3, 3))
    if kind == "cartesian":
        # the coordinates are the position itself
        E_p[0, 0] = 1.0
        E_p[1, 1] = 1.0
        E_p[2, 2] = 1.0
    elif kind == "cylindrical":
        rho = coords[0]
        phi = coords[1]
        cos_phi = np.cos(phi)
        sin_phi = np.sin(phi)
        # rho_dot = radial component of v
        E_p[0, 0] = cos_phi
        E_p[0, 1] = sin_phi
        # phi_dot = tangential component of v divided by rho
        E_p[1, 0] = -sin_phi / rho
        E_p[1, 1] = cos_phi / rho
        # z_dot = v_z
        E_p[2, 2] = 1.0
    elif kind == "spherical":
        r = coords[0]
        theta = coords[1]
        phi = coords[2]
        st = np.sin(theta)
        ct = np.cos(theta)
        sp_ = np.sin(phi)
        cp = np.cos(phi)
        # r_dot: component of v along the radial unit vector
        E_p[0, 0] = st * cp
        E_p[0, 1] = st * sp_
        E_p[0, 2] = ct
        # theta_dot: component along the theta unit vector, over r
        E_p[1, 0] = ct * cp / r
        E_p[1, 1] = ct * sp_ / r
        E_p[1, 2] = -st / r
        # phi_dot: component along the phi unit vector, over r sin(theta)
        E_p[2, 0] = -sp_ / (r * st)
        E_p[2, 1] = cp / (r * st)
        E_p[2, 2] = 0.0
    else:
        raise ValueError(f"unknown position kind {kind!r}")
    return E_p


def E_rotation(kind, x_r):
    values = np.array(x_r, dtype=float).reshape(-1)
    if kind == "euler_zyz":
        alpha = values[0]
        beta = values[1]
        ca = np.cos(alpha)
        sa = np.sin(alpha)
        cb = np.cos(beta)
        sb = np.sin(beta)
        # the inverse of B = [z0, y', z''], worked out by hand
        E_r = np.zeros((3, 3))
        E_r[0, 0] = -ca * cb / sb
        E_r[0, 1] = -sa * cb / sb
        E_r[0, 2] = 1.0
        E_r[1, 0] = -sa
        E_r[1, 1] = ca
        E_r[1, 2] = 0.0
        E_r[2, 0] = ca / sb
        E_r[2, 1] = sa / sb
        E_r[2, 2] = 0.0
        return E_r
    if kind == "euler_zyx":
        alpha = values[0]
        beta = values[1]
        ca = np.cos(alpha)
        sa = np.sin(alpha)
        cb = np.cos(beta)
        sb = np.sin(beta)
        # the inverse of B = [z0, y', x''], worked out by hand
        E_r = np.zeros((3, 3))
        E_r[0, 0] = ca * sb / cb
        E_r[0, 1] = sa * sb / cb
        E_r[0, 2] = 1.0
        E_r[1, 0] = -sa
        E_r[1, 1] = ca
        E_r[1, 2] = 0.0
        E_r[2, 0] = ca / cb
        E_r[2, 1] = sa / cb
        E_r[2, 2] = 0.0
        return E_r
    if kind == "quaternion":
        eta = values[0]
        e1 = values[1]
        e2 = values[2]
        e3 = values[3]
        E_r = np.zeros((4, 3))
        # eta_dot = -1/2 eps^T omega
        E_r[0, 0] = -0.5 * e1
        E_r[0, 1] = -0.5 * e2
        E_r[0, 2] = -0.5 * e3
        # eps_dot = 1/2 (eta I - skew(eps)) omega
        E_r[1, 0] = 0.5 * eta
        E_r[1, 1] = 0.5 * e3
        E_r[1, 2] = -0.5 * e2
        E_r[2, 0] = -0.5 * e3
        E_r[2, 1] = 0.5 * eta
        E_r[2, 2] = 0.5 * e1
        E_r[3, 0] = 0.5 * e2
        E_r[3, 1] = -0.5 * e1
        E_r[3, 2] = 0.5 * eta
        return E_r
    if kind == "direction_cosines":
        E_r = np.zeros((9, 3))
        for k in range(3):
            # column k of R, i.e. the k-th axis of the tip frame
            rx = values[3 * k + 0]
            ry = values[3 * k + 1]
            rz = values[3 * k + 2]
            # r_dot = omega x r = -skew(r) omega
            E_r[3 * k + 0, 1] = rz
            E_r[3 * k + 0, 2] = -ry
            E_r[3 * k + 1, 0] = -rz
            E_r[3 * k + 1, 2] = rx
            E_r[3 * k + 2, 0] = ry
            E_r[3 * k + 2, 1] = -rx
        return E_r
    raise ValueError(f"unknown orientation kind {kind!r}")


def analytic_jacobian(J0, E_p, E_r):
    J_basic = np.array(J0, dtype=float).reshape(6, -1)
    E_pos = np.array(E_p, dtype=float).reshape(3, 3)
    E_rot = np.array(E_r, dtype=float).reshape(-1, 3)
    number_of_columns = J_basic.shape[1]
    k_rows = E_rot.shape[0]
    # the position rates come from the linear rows only
    position_rates = E_pos @ J_basic[0:3, :]
    # the orientation rates come from the angular rows only
    orientation_rates = E_rot @ J_basic[3:6, :]
    J_a = np.zeros((3 + k_rows, number_of_columns))
    J_a[0:3, :] = position_rates
    J_a[3:, :] = orientation_rates
    return J_a


def representation_singular(kind, x_r):
    values = np.array(x_r, dtype=float).reshape(-1)
    threshold = 1e-9
    if kind == "euler_zyz":
        beta = values[1]
        sin_beta = np.sin(beta)
        singular = abs(sin_beta) < threshold
        return bool(singular)
    if kind == "euler_zyx":
        beta = values[1]
        cos_beta = np.cos(beta)
        singular = abs(cos_beta) < threshold
        return bool(singular)
    # quaternions and direction cosines are never singular
    return False
