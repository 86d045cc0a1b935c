# s11: functional style: comprehensions, map/zip, functools.reduce and small lambdas, no explicit index loops
def skew(w):
    # column j of the hat matrix is w x e_j
    return np.column_stack([np.cross(np.asarray(w, dtype=float), e) for e in np.eye(3)])


def unskew(S):
    # average each mirrored pair, so a slightly unsymmetric S still gives the nearest w
    return np.array([(S[i][j] - S[j][i]) / 2.0 for i, j in ((2, 1), (0, 2), (1, 0))], dtype=float)


def point_velocity(v_a, omega, p, v_rel=None):
    from functools import reduce
    terms = [v_a, np.cross(omega, p)] + ([] if v_rel is None else [v_rel])
    return reduce(np.add, map(lambda t: np.asarray(t, dtype=float), terms))


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    to_b = lambda x: None if x is None else R @ np.asarray(x, dtype=float)
    return point_velocity(v_a, omega, to_b(p_a), to_b(v_rel_a))
