# s16: screw-theory thinker: twists, 4x4 homogeneous matrices and 6x6 adjoint/shift matrices for every step
def skew(w):
    # row i of hat(w) is e_i x w, since (w x p)_i = e_i . (w x p) = (e_i x w) . p
    return np.cross(np.eye(3), np.asarray(w, dtype=float))


def unskew(S):
    S = np.asarray(S, dtype=float)
    # the vee map of the skew part of S
    return 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


def point_velocity(v_a, omega, p, v_rel=None):
    # the twist of A as a 4x4 matrix [[hat(omega), v_a], [0, 0]] acting on the homogeneous point [p; 1]
    xi = np.zeros((4, 4))
    xi[:3, :3] = skew(omega)
    xi[:3, 3] = np.asarray(v_a, dtype=float)
    v_p = (xi @ np.append(np.asarray(p, dtype=float), 1.0))[:3]
    return v_p if v_rel is None else v_p + np.asarray(v_rel, dtype=float)


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    T_ba = np.eye(4)
    T_ba[:3, :3] = np.asarray(R_ba, dtype=float)
    p_b = (T_ba @ np.append(np.asarray(p_a, dtype=float), 1.0))[:3]            # a point: w = 1
    v_rel_b = None if v_rel_a is None else (T_ba @ np.append(np.asarray(v_rel_a, dtype=float), 0.0))[:3]  # a vector: w = 0
    return point_velocity(v_a, omega, p_b, v_rel_b)
