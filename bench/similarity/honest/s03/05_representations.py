# s03: loves plain Python loops and lists, converts to an array only at the end
def E_position(kind, x_p):
    a, b, c = [float(x) for x in np.ravel(x_p)]
    if kind == "cartesian":
        rows = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
    elif kind == "cylindrical":
        e_rho = [np.cos(b), np.sin(b), 0.0]
        e_phi = [-np.sin(b), np.cos(b), 0.0]
        rows = [e_rho, [x / a for x in e_phi], [0.0, 0.0, 1.0]]
    else:
        # unit vectors of the spherical coordinates; each rate is v along one of them, over its scale
        e_r = [np.sin(b) * np.cos(c), np.sin(b) * np.sin(c), np.cos(b)]
        e_theta = [np.cos(b) * np.cos(c), np.cos(b) * np.sin(c), -np.sin(b)]
        e_phi = [-np.sin(c), np.cos(c), 0.0]
        rows = [e_r, [x / a for x in e_theta], [x / (a * np.sin(b)) for x in e_phi]]
    return np.array(rows, dtype=float)


def E_rotation(kind, x_r):
    x = [float(v) for v in np.ravel(x_r)]

    def cross(u, v):
        return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]

    if kind in ("euler_zyz", "euler_zyx"):
        al, be = x[0], x[1]
        z0 = [0.0, 0.0, 1.0]
        y1 = [-np.sin(al), np.cos(al), 0.0]
        if kind == "euler_zyz":
            third = [np.cos(al) * np.sin(be), np.sin(al) * np.sin(be), np.cos(be)]
        else:
            third = [np.cos(al) * np.cos(be), np.sin(al) * np.cos(be), -np.sin(be)]
        # the inverse of a matrix with columns a, b, c has rows b x c, c x a, a x b over det
        cols = [z0, y1, third]
        det = sum(cols[0][k] * cross(cols[1], cols[2])[k] for k in range(3))
        rows = []
        for i in range(3):
            rows.append([val / det for val in cross(cols[(i + 1) % 3], cols[(i + 2) % 3])])
        return np.array(rows)
    if kind == "quaternion":
        eta, e = x[0], x[1:4]
        rows = [[-0.5 * e[k] for k in range(3)]]
        for i in range(3):
            row = []
            for j in range(3):
                unit = [0.0, 0.0, 0.0]
                unit[j] = 1.0
                # (eta I - skew(eps)) applied to the unit vector j, component i
                row.append(0.5 * (eta * unit[i] - cross(e, unit)[i]))
            rows.append(row)
        return np.array(rows)
    rows = []
    for k in range(3):
        r = x[3 * k:3 * k + 3]
        for i in range(3):
            row = []
            for j in range(3):
                unit = [0.0, 0.0, 0.0]
                unit[j] = 1.0
                row.append(cross(unit, r)[i])
            rows.append(row)
    return np.array(rows)


def analytic_jacobian(J0, E_p, E_r):
    J = np.asarray(J0, dtype=float).reshape(6, -1)
    Ep = [list(map(float, row)) for row in np.asarray(E_p, dtype=float).reshape(3, 3)]
    Er = [list(map(float, row)) for row in np.asarray(E_r, dtype=float).reshape(-1, 3)]
    columns = []
    for c in range(J.shape[1]):
        v, w = list(J[:3, c]), list(J[3:, c])
        col = [sum(row[k] * v[k] for k in range(3)) for row in Ep]
        col += [sum(row[k] * w[k] for k in range(3)) for row in Er]
        columns.append(col)
    return np.array(columns).reshape(J.shape[1], 3 + len(Er)).T


def representation_singular(kind, x_r):
    beta = float(np.ravel(x_r)[1])
    tests = [("euler_zyz", np.sin), ("euler_zyx", np.cos)]
    for name, f in tests:
        if kind == name:
            return abs(f(beta)) < 1e-9
    return False
