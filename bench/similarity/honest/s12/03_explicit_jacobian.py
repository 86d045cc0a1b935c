# s12: tensor person: Levi-Civita symbol and np.einsum for every product, np.kron for blocks
def jacobian_by_differentiation(x, q):
    # derive_by_array gives d x / d q with the q axis first: (n, m, 1); reorder to (m, n)
    D = sp.derive_by_array(sp.ImmutableMatrix(x), list(q))
    m, n = len(x), len(q)
    return sp.Matrix(m, n, lambda r, c: D[c, r, 0])


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    return T[-1, :3, 3][None, :] - T[:, :3, 3]


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    z = T[:, :3, 2]                                   # (n, 3)
    p = p_in_vectors(dh, joint_types, q)              # (n, 3)
    eps = np.zeros((3, 3, 3))
    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0
    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0
    revolute = np.array([c == "R" for c in joint_types], dtype=float)
    linear = revolute[:, None] * np.einsum("ijk,nj,nk->ni", eps, z, p) + (1 - revolute)[:, None] * z
    angular = revolute[:, None] * z
    return np.einsum("nr->rn", np.hstack([linear, angular]))
