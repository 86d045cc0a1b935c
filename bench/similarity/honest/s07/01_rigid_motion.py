# s07: reaches for SymPy whenever it can (symbolic matrices, .cross, lambdify), converts back to floats at the end
def skew(w):
    w1, w2, w3 = sp.Matrix(np.asarray(w, dtype=float).ravel().tolist())
    W = sp.Matrix([[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]])
    return np.array(W.tolist(), dtype=float)


def unskew(S):
    M = sp.Matrix(np.asarray(S, dtype=float).tolist())
    return np.array([M[2, 1], M[0, 2], M[1, 0]], dtype=float)


def point_velocity(v_a, omega, p, v_rel=None):
    col = lambda t: sp.Matrix(np.asarray(t, dtype=float).ravel().tolist())
    v = col(v_a) + col(omega).cross(col(p))
    if v_rel is not None:
        v = v + col(v_rel)
    return np.array(v.T.tolist()[0], dtype=float)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = sp.Matrix(np.asarray(R_ba, dtype=float).tolist())
    col = lambda t: sp.Matrix(np.asarray(t, dtype=float).ravel().tolist())
    p_b = R * col(p_a)
    rel_b = None if v_rel_a is None else np.array((R * col(v_rel_a)).T.tolist()[0], dtype=float)
    return point_velocity(v_a, omega, np.array(p_b.T.tolist()[0], dtype=float), rel_b)
