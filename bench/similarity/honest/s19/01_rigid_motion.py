# s19: geometer: Rodrigues rotations, cross products and volumes (Gram-Schmidt, cofactor inverses), comments that draw the picture
def skew(w):
    w = np.asarray(w, dtype=float)
    return np.array([[0, -w[2], w[1]],
                     [w[2], 0, -w[0]],
                     [-w[1], w[0], 0]], dtype=float)


def unskew(S):
    S = np.asarray(S, dtype=float)
    # read the three numbers off the upper triangle, where they sit with the opposite sign
    return np.array([-S[1, 2], S[0, 2], -S[0, 1]])


def point_velocity(v_a, omega, p, v_rel=None):
    # the frame's own motion, plus the swing of P about the axis through A's origin
    v = np.asarray(v_a, dtype=float) + np.cross(omega, p)
    return v if v_rel is None else v + np.asarray(v_rel, dtype=float)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    arm = R @ np.asarray(p_a, dtype=float)       # the same arrow A -> P, drawn with B's axes
    v = np.asarray(v_a, dtype=float) + np.cross(omega, arm)
    if v_rel_a is not None:
        v = v + R @ np.asarray(v_rel_a, dtype=float)
    return v
