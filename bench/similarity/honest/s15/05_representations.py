# s15: plain Python: floats, lists and the math module; nested helper functions for the linear algebra; returns lists
def E_position(kind, x_p):
    import math
    a, b, c = [float(t) for t in x_p]
    if kind == "cartesian":
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    if kind == "cylindrical":
        return [[math.cos(b), math.sin(b), 0.0],
                [-math.sin(b) / a, math.cos(b) / a, 0.0],
                [0.0, 0.0, 1.0]]
    if kind == "spherical":
        r, th, ph = a, b, c
        return [[math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)],
                [math.cos(th) * math.cos(ph) / r, math.cos(th) * math.sin(ph) / r, -math.sin(th) / r],
                [-math.sin(ph) / (r * math.sin(th)), math.cos(ph) / (r * math.sin(th)), 0.0]]
    raise ValueError("kind must be cartesian, cylindrical or spherical")


def E_rotation(kind, x_r):
    import math
    x = [float(t) for t in np.ravel(x_r)]
    if kind == "euler_zyz":
        al, be = x[0], x[1]
        s = math.sin(be)
        return [[-math.cos(al) * math.cos(be) / s, -math.sin(al) * math.cos(be) / s, 1.0],
                [-math.sin(al), math.cos(al), 0.0],
                [math.cos(al) / s, math.sin(al) / s, 0.0]]
    if kind == "euler_zyx":
        al, be = x[0], x[1]
        c = math.cos(be)
        return [[math.cos(al) * math.sin(be) / c, math.sin(al) * math.sin(be) / c, 1.0],
                [-math.sin(al), math.cos(al), 0.0],
                [math.cos(al) / c, math.sin(al) / c, 0.0]]
    if kind == "quaternion":
        eta, e1, e2, e3 = x
        return [[-e1 / 2, -e2 / 2, -e3 / 2],
                [eta / 2, e3 / 2, -e2 / 2],
                [-e3 / 2, eta / 2, e1 / 2],
                [e2 / 2, -e1 / 2, eta / 2]]
    if kind == "direction_cosines":
        rows = []
        for k in range(3):
            r1, r2, r3 = x[3 * k], x[3 * k + 1], x[3 * k + 2]
            # omega x r = -hat(r) omega
            rows += [[0.0, r3, -r2], [-r3, 0.0, r1], [r2, -r1, 0.0]]
        return rows
    raise ValueError("unknown orientation kind " + repr(kind))


def analytic_jacobian(J0, E_p, E_r):
    J = np.reshape(np.asarray(J0, dtype=float), (6, -1)).tolist()
    Ep = [[float(c) for c in row] for row in E_p]
    Er = [[float(c) for c in row] for row in E_r]
    n = len(J[0])
    top = [[sum(Ep[i][k] * J[k][c] for k in range(3)) for c in range(n)] for i in range(3)]
    bottom = [[sum(Er[i][k] * J[3 + k][c] for k in range(3)) for c in range(n)] for i in range(len(Er))]
    return top + bottom


def representation_singular(kind, x_r):
    import math
    beta = float(list(np.ravel(x_r))[1])
    if kind == "euler_zyz":
        return abs(math.sin(beta)) < 1e-9
    if kind == "euler_zyx":
        return abs(math.cos(beta)) < 1e-9
    return False
