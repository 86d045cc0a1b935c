# s12: tensor person: Levi-Civita symbol and np.einsum for every product, np.kron for blocks
def skew(w):
    eps = np.zeros((3, 3, 3))
    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0
    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0
    # (w x p)_i = eps_ijk w_j p_k, so hat(w)_ik = eps_ijk w_j
    return np.einsum("ijk,j->ik", eps, np.asarray(w, dtype=float))


def unskew(S):
    eps = np.zeros((3, 3, 3))
    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0
    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0
    # eps_ijk eps_ilk = 2 delta_jl, so w_j = 1/2 eps_ijk S_ik
    return 0.5 * np.einsum("ijk,ik->j", eps, np.asarray(S, dtype=float))


def point_velocity(v_a, omega, p, v_rel=None):
    v = np.asarray(v_a, dtype=float) + np.einsum("ik,k->i", skew(omega), np.asarray(p, dtype=float))
    if v_rel is not None:
        v = v + np.asarray(v_rel, dtype=float)
    return v


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    p_b = np.einsum("ij,j->i", R, np.asarray(p_a, dtype=float))
    v_rel_b = None if v_rel_a is None else np.einsum("ij,j->i", R, np.asarray(v_rel_a, dtype=float))
    return point_velocity(v_a, omega, p_b, v_rel_b)
