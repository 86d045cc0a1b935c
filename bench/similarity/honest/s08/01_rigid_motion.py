# s08: builds small helper closures (hat, vee, cross, rotate, ...) inside every function and composes them
def skew(w):
    def hat(a, b, c):
        return np.array([[0.0, -c, b], [c, 0.0, -a], [-b, a, 0.0]])

    return hat(*np.asarray(w, dtype=float).ravel()[:3])


def unskew(S):
    def vee(M):
        return np.array([M[2][1], M[0][2], M[1][0]], dtype=float)

    return vee(np.asarray(S, dtype=float))


def point_velocity(v_a, omega, p, v_rel=None):
    def vec(x):
        return np.zeros(3) if x is None else np.asarray(x, dtype=float).ravel()

    def cross(a, b):
        return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])

    return vec(v_a) + vec(v_rel) + cross(vec(omega), vec(p))


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)

    def to_b(x):
        return None if x is None else R @ np.asarray(x, dtype=float).ravel()

    return point_velocity(v_a, omega, to_b(p_a), to_b(v_rel_a))
