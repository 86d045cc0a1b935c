# s17: linear-algebra person: np.dot, np.linalg.solve/lstsq instead of inverses and transposes, QR and eigh, Kronecker products
def skew(w):
    M = np.zeros((3, 3))
    M[[2, 0, 1], [1, 2, 0]] = np.asarray(w, dtype=float)   # the + entries below/above the diagonal
    return M - M.T


def unskew(S):
    # vec(hat(w)) = G w is linear in w: solve it in the least-squares sense
    # (row-major vec: the entries S00, S01, S02, S10, ... in turn)
    G = np.array([[0, 0, 0], [0, 0, -1], [0, 1, 0],
                  [0, 0, 1], [0, 0, 0], [-1, 0, 0],
                  [0, -1, 0], [1, 0, 0], [0, 0, 0]], dtype=float)
    w, *_ = np.linalg.lstsq(G, np.asarray(S, dtype=float).ravel(), rcond=None)
    return w


def point_velocity(v_a, omega, p, v_rel=None):
    # one linear map: [I  hat(omega)  I] applied to the stacked vector [v_a; p; v_rel]
    rel = np.zeros(3) if v_rel is None else np.asarray(v_rel, dtype=float)
    A = np.hstack([np.eye(3), skew(omega), np.eye(3)])
    x = np.concatenate([np.asarray(v_a, dtype=float), np.asarray(p, dtype=float), rel])
    return np.dot(A, x)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    # the same stacked map with the rotation folded in: [I  hat(omega) R  R] [v_a; p_a; v_rel_a]
    R = np.asarray(R_ba, dtype=float)
    rel = np.zeros(3) if v_rel_a is None else np.asarray(v_rel_a, dtype=float)
    A = np.hstack([np.eye(3), np.dot(skew(omega), R), R])
    return np.dot(A, np.concatenate([np.asarray(v_a, dtype=float), np.asarray(p_a, dtype=float), rel]))
