# s20: vectorizer: masks, lookup tables, broadcasting over stacks, cumulative sums; no per-element Python arithmetic
def skew(w):
    # a signed lookup table: entry k means +w[k-1], -k means -w[k-1], 0 means 0
    code = np.array([[0, -3, 2], [3, 0, -1], [-2, 1, 0]])
    padded = np.concatenate([[0.0], np.asarray(w, dtype=float).ravel()])
    return np.sign(code) * padded[np.abs(code)]


def unskew(S):
    code = np.array([[0, -3, 2], [3, 0, -1], [-2, 1, 0]])
    S = np.asarray(S, dtype=float)
    return np.array([S[code == k][0] for k in (1, 2, 3)])


def point_velocity(v_a, omega, p, v_rel=None):
    parts = [np.asarray(v_a, dtype=float), np.cross(omega, p)]
    if v_rel is not None:
        parts.append(np.asarray(v_rel, dtype=float))
    return np.sum(np.stack(parts), axis=0)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    # rotate p_a and v_rel_a together, as the two columns of one matrix
    rel = np.zeros(3) if v_rel_a is None else v_rel_a
    p_b, v_rel_b = (np.asarray(R_ba, dtype=float) @ np.column_stack([p_a, rel]).astype(float)).T
    return np.asarray(v_a, dtype=float) + v_rel_b + np.cross(omega, p_b)
