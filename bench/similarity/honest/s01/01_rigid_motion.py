# s01: long explicit element-by-element code, many named intermediate variables, a comment on every step
def skew(w):
    # read the three components one by one
    w_vec = np.array(w, dtype=float).reshape(-1)
    w1 = w_vec[0]
    w2 = w_vec[1]
    w3 = w_vec[2]
    # fill the matrix entry by entry: zeros on the diagonal, +/- pairs off it
    w_hat = np.zeros((3, 3))
    w_hat[0, 1] = -w3
    w_hat[0, 2] = w2
    w_hat[1, 0] = w3
    w_hat[1, 2] = -w1
    w_hat[2, 0] = -w2
    w_hat[2, 1] = w1
    return w_hat


def unskew(S):
    # take the matrix as floats
    S_mat = np.array(S, dtype=float).reshape(3, 3)
    # each component appears twice (once with a plus, once with a minus sign);
    # averaging the two copies is a little more forgiving of rounding
    w1 = 0.5 * (S_mat[2, 1] - S_mat[1, 2])
    w2 = 0.5 * (S_mat[0, 2] - S_mat[2, 0])
    w3 = 0.5 * (S_mat[1, 0] - S_mat[0, 1])
    w_vec = np.array([w1, w2, w3])
    return w_vec


def point_velocity(v_a, omega, p, v_rel=None):
    # convert all inputs to float vectors
    v_frame = np.array(v_a, dtype=float).reshape(3)
    omega_vec = np.array(omega, dtype=float).reshape(3)
    p_vec = np.array(p, dtype=float).reshape(3)
    if v_rel is None:
        v_relative = np.zeros(3)
    else:
        v_relative = np.array(v_rel, dtype=float).reshape(3)
    # the cross product omega x p, written out component by component
    cross_x = omega_vec[1] * p_vec[2] - omega_vec[2] * p_vec[1]
    cross_y = omega_vec[2] * p_vec[0] - omega_vec[0] * p_vec[2]
    cross_z = omega_vec[0] * p_vec[1] - omega_vec[1] * p_vec[0]
    spin_part = np.array([cross_x, cross_y, cross_z])
    # add the three contributions
    v_point = v_frame + v_relative + spin_part
    return v_point


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    # the rotation from A-coordinates to B-coordinates
    rotation_ba = np.array(R_ba, dtype=float).reshape(3, 3)
    p_in_a = np.array(p_a, dtype=float).reshape(3)
    # express the position of P in frame B
    p_in_b = rotation_ba @ p_in_a
    # express the relative velocity in frame B (zero when not given)
    if v_rel_a is None:
        v_rel_in_b = np.zeros(3)
    else:
        v_rel_in_a = np.array(v_rel_a, dtype=float).reshape(3)
        v_rel_in_b = rotation_ba @ v_rel_in_a
    # now every vector is in B: apply the rigid-body rule
    v_point_in_b = point_velocity(v_a, omega, p_in_b, v_rel_in_b)
    return v_point_in_b
