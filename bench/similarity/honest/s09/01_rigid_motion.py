# s09: MATLAB habits: preallocate with np.zeros and fill by index, 1-based loop counters, np.dot for products
def skew(w):
    w = np.array(w, dtype=float).ravel()
    S = np.zeros((3, 3))
    S[0, 1] = -w[2]
    S[0, 2] = w[1]
    S[1, 2] = -w[0]
    S[1, 0] = w[2]
    S[2, 0] = -w[1]
    S[2, 1] = w[0]
    return S


def unskew(S):
    S = np.array(S, dtype=float)
    w = np.zeros(3)
    w[0] = S[2, 1]
    w[1] = S[0, 2]
    w[2] = S[1, 0]
    return w


def point_velocity(v_a, omega, p, v_rel=None):
    om = np.array(omega, dtype=float).ravel()
    W = np.zeros((3, 3))
    W[0, 1] = -om[2]
    W[0, 2] = om[1]
    W[1, 0] = om[2]
    W[1, 2] = -om[0]
    W[2, 0] = -om[1]
    W[2, 1] = om[0]
    vp = np.array(v_a, dtype=float).ravel() + np.dot(W, np.array(p, dtype=float).ravel())
    if v_rel is not None:
        vp = vp + np.array(v_rel, dtype=float).ravel()
    return vp


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.array(R_ba, dtype=float)
    pb = np.dot(R, np.array(p_a, dtype=float).ravel())
    vrel_b = np.zeros(3)
    if v_rel_a is not None:
        vrel_b = np.dot(R, np.array(v_rel_a, dtype=float).ravel())
    return point_velocity(v_a, omega, pb, vrel_b)
