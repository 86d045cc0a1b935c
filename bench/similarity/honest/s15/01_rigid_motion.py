# s15: plain Python: floats, lists and the math module; nested helper functions for the linear algebra; returns lists
def skew(w):
    x, y, z = [float(c) for c in w]
    return [[0.0, -z, y],
            [z, 0.0, -x],
            [-y, x, 0.0]]


def unskew(S):
    rows = [[float(c) for c in row] for row in S]
    return [rows[2][1], rows[0][2], rows[1][0]]


def point_velocity(v_a, omega, p, v_rel=None):
    a = [float(c) for c in v_a]
    w = [float(c) for c in omega]
    r = [float(c) for c in p]
    rel = [0.0, 0.0, 0.0] if v_rel is None else [float(c) for c in v_rel]
    cross = [w[1] * r[2] - w[2] * r[1],
             w[2] * r[0] - w[0] * r[2],
             w[0] * r[1] - w[1] * r[0]]
    return [a[k] + rel[k] + cross[k] for k in range(3)]


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = [[float(c) for c in row] for row in R_ba]

    def rotate(u):
        u = [float(c) for c in u]
        return [sum(R[i][j] * u[j] for j in range(3)) for i in range(3)]

    return point_velocity(v_a, omega, rotate(p_a), None if v_rel_a is None else rotate(v_rel_a))
