# s13: structural pattern matching (match/case), guard clauses, annotated locals, closed-form formulas
def skew(w):
    match [float(c) for c in np.ravel(w)]:
        case [x, y, z]:
            return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        case other:
            raise ValueError(f"skew needs 3 numbers, got {len(other)}")


def unskew(S):
    M: np.ndarray = np.asarray(S, dtype=float)
    match M.shape:
        case (3, 3):
            return np.array([M[2, 1], M[0, 2], M[1, 0]])
        case shape:
            raise ValueError(f"unskew needs a 3x3 matrix, got shape {shape}")


def point_velocity(v_a, omega, p, v_rel=None):
    w: np.ndarray = np.asarray(omega, dtype=float)
    r: np.ndarray = np.asarray(p, dtype=float)
    spin = np.array([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]])
    match v_rel:
        case None:
            return np.asarray(v_a, dtype=float) + spin
        case _:
            return np.asarray(v_a, dtype=float) + np.asarray(v_rel, dtype=float) + spin


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R: np.ndarray = np.asarray(R_ba, dtype=float)
    if v_rel_a is None:
        return point_velocity(v_a, omega, R @ np.asarray(p_a, dtype=float))
    return point_velocity(v_a, omega, R @ np.asarray(p_a, dtype=float), R @ np.asarray(v_rel_a, dtype=float))
