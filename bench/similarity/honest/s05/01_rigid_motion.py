# s05: math-textbook style, single-letter names as on the blackboard, the Levi-Civita symbol where it fits
def skew(w):
    e = np.zeros((3, 3, 3))
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        e[i, j, k], e[j, i, k] = 1.0, -1.0
    return -np.einsum("ijk,k->ij", e, np.asarray(w, dtype=float).ravel())


def unskew(S):
    e = np.zeros((3, 3, 3))
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        e[i, j, k], e[j, i, k] = 1.0, -1.0
    return -0.5 * np.einsum("ijk,ij->k", e, np.asarray(S, dtype=float))


def point_velocity(v_a, omega, p, v_rel=None):
    v, w, r = (np.asarray(t, dtype=float).ravel() for t in (v_a, omega, p))
    u = np.zeros(3) if v_rel is None else np.asarray(v_rel, dtype=float).ravel()
    return v + u + np.cross(w, r)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    v, w, r = (np.asarray(t, dtype=float).ravel() for t in (v_a, omega, p_a))
    u = np.zeros(3) if v_rel_a is None else np.asarray(v_rel_a, dtype=float).ravel()
    return v + R @ u + np.cross(w, R @ r)
