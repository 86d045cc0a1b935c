# s03: loves plain Python loops and lists, converts to an array only at the end
def skew(w):
    w = [float(c) for c in np.ravel(w)]
    columns = []
    for j in range(3):
        e = [0.0, 0.0, 0.0]
        e[j] = 1.0
        col = []
        for i in range(3):
            a, b = (i + 1) % 3, (i + 2) % 3
            col.append(w[a] * e[b] - w[b] * e[a])
        columns.append(col)
    return np.array(columns).T


def unskew(S):
    S = [[float(x) for x in row] for row in np.asarray(S)]
    picks = [(2, 1), (0, 2), (1, 0)]
    return np.array([S[r][c] for r, c in picks])


def point_velocity(v_a, omega, p, v_rel=None):
    v_a = [float(c) for c in np.ravel(v_a)]
    omega = [float(c) for c in np.ravel(omega)]
    p = [float(c) for c in np.ravel(p)]
    rel = [0.0, 0.0, 0.0] if v_rel is None else [float(c) for c in np.ravel(v_rel)]
    out = []
    for i in range(3):
        a, b = (i + 1) % 3, (i + 2) % 3
        out.append(v_a[i] + rel[i] + omega[a] * p[b] - omega[b] * p[a])
    return np.array(out)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = [[float(x) for x in row] for row in np.asarray(R_ba)]

    p_b = []
    for i in range(3):
        p_b.append(sum(R[i][k] * float(np.ravel(p_a)[k]) for k in range(3)))
    rel_b = None
    if v_rel_a is not None:
        rel_b = []
        for i in range(3):
            rel_b.append(sum(R[i][k] * float(np.ravel(v_rel_a)[k]) for k in range(3)))
    return point_velocity(v_a, omega, p_b, rel_b)
