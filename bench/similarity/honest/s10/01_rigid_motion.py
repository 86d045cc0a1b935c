# s10: functional style: comprehensions, map/zip/reduce, np.stack, and the .dot method instead of @
def skew(w):
    w = np.asarray(w, dtype=float).ravel()
    return np.stack([np.cross(w, e) for e in np.eye(3)], axis=1)


def unskew(S):
    S = np.asarray(S, dtype=float)
    return S[[2, 0, 1], [1, 2, 0]].copy()


def point_velocity(v_a, omega, p, v_rel=None):
    v_a, omega, p = map(lambda t: np.asarray(t, dtype=float).ravel(), (v_a, omega, p))
    parts = [v_a, np.cross(omega, p)] + ([] if v_rel is None else [np.asarray(v_rel, dtype=float).ravel()])
    return sum(parts[1:], parts[0].copy())


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    p_b, rel_b = (None if t is None else R.dot(np.asarray(t, dtype=float).ravel()) for t in (p_a, v_rel_a))
    return point_velocity(v_a, omega, p_b, rel_b)
