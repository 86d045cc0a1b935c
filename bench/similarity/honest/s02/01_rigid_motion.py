# s02: terse vectorised numpy, one-liners, np.cross / np.block / broadcasting, @ everywhere
def skew(w):
    return np.cross(np.eye(3), np.asarray(w, dtype=float).ravel())


def unskew(S):
    S = np.asarray(S, dtype=float)
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def point_velocity(v_a, omega, p, v_rel=None):
    return np.asarray(v_a, float) + (0 if v_rel is None else np.asarray(v_rel, float)) + np.cross(omega, p)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, float)
    return point_velocity(v_a, omega, R @ np.asarray(p_a, float), None if v_rel_a is None else R @ np.asarray(v_rel_a, float))
