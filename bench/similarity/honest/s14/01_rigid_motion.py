# s14: recursion and while loops: recursive helpers instead of for loops, counters, sums built up term by term
def skew(w):
    w = np.asarray(w, dtype=float)
    # hat(w) = w1 G1 + w2 G2 + w3 G3 with the generators of rotations about x, y, z
    generators = [np.array([[0, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float),
                  np.array([[0, 0, 1], [0, 0, 0], [-1, 0, 0]], dtype=float),
                  np.array([[0, -1, 0], [1, 0, 0], [0, 0, 0]], dtype=float)]
    W = np.zeros((3, 3))
    k = 0
    while k < 3:
        W = W + w[k] * generators[k]
        k += 1
    return W


def unskew(S):
    S = np.asarray(S, dtype=float)
    # w_k is the entry below the diagonal in the row after k (cyclically): S[k+2, k+1] with indices mod 3
    w = np.zeros(3)
    k = 0
    while k < 3:
        w[k] = S[(k + 2) % 3, (k + 1) % 3]
        k += 1
    return w


def point_velocity(v_a, omega, p, v_rel=None):
    def add(vectors):
        if not vectors:
            return np.zeros(3)
        return np.asarray(vectors[0], dtype=float) + add(vectors[1:])
    parts = [v_a, skew(omega) @ np.asarray(p, dtype=float)]
    if v_rel is not None:
        parts.append(v_rel)
    return add(parts)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    # fold the rotated sliding velocity into the frame's own velocity, then reuse point_velocity
    base = np.asarray(v_a, dtype=float)
    if v_rel_a is not None:
        base = base + R @ np.asarray(v_rel_a, dtype=float)
    return point_velocity(base, omega, R @ np.asarray(p_a, dtype=float))
