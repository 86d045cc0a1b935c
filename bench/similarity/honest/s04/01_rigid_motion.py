# s04: writes every matrix as an np.array([[...]]) literal, vectors as explicit columns
def skew(w):
    x, y, z = np.asarray(w, dtype=float).flatten()
    return np.array([[0.0, -z, y],
                     [z, 0.0, -x],
                     [-y, x, 0.0]])


def unskew(S):
    S = np.asarray(S, dtype=float)
    return np.array([[S[2, 1]],
                     [S[0, 2]],
                     [S[1, 0]]])


def point_velocity(v_a, omega, p, v_rel=None):
    wx, wy, wz = np.asarray(omega, dtype=float).flatten()
    W = np.array([[0.0, -wz, wy],
                  [wz, 0.0, -wx],
                  [-wy, wx, 0.0]])
    p_col = np.asarray(p, dtype=float).reshape(3, 1)
    v_col = np.asarray(v_a, dtype=float).reshape(3, 1)
    rel_col = np.array([[0.0], [0.0], [0.0]]) if v_rel is None else np.asarray(v_rel, dtype=float).reshape(3, 1)
    return (v_col + rel_col + W @ p_col).flatten()


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float).reshape(3, 3)
    p_b = R @ np.asarray(p_a, dtype=float).reshape(3, 1)
    rel_b = np.array([[0.0], [0.0], [0.0]]) if v_rel_a is None else R @ np.asarray(v_rel_a, dtype=float).reshape(3, 1)
    return point_velocity(v_a, omega, p_b.flatten(), rel_b.flatten())
