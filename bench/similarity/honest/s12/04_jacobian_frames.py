# s12: tensor person: Levi-Civita symbol and np.einsum for every product, np.kron for blocks
def change_jacobian_frame(J_b, R_ab):
    # blockdiag(R, R) as the tensor delta_ab R_ij, flattened to 6 x 6
    R6 = np.einsum("ab,ij->aibj", np.eye(2), np.asarray(R_ab, dtype=float)).reshape(6, 6)
    return np.einsum("ij,jn->in", R6, np.asarray(J_b, dtype=float).reshape(6, -1))


def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    return np.einsum("ij,jk,lk->il", R, np.asarray(S_b, dtype=float), R)


def end_effector_jacobian(J_n, p_ne):
    eps = np.zeros((3, 3, 3))
    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0
    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0
    P = np.einsum("ijk,j->ik", eps, np.asarray(p_ne, dtype=float))     # hat(p_ne)
    shift = np.block([[np.eye(3), -P], [np.zeros((3, 3)), np.eye(3)]])
    return np.einsum("ij,jn->in", shift, np.asarray(J_n, dtype=float).reshape(6, -1))


def tool_jacobian(dh, joint_types, q, p_tool):
    def basic(dh, joint_types, q):
        T = fk_all(dh, joint_types, q)
        z, p = T[:, :3, 2], T[-1, :3, 3][None, :] - T[:, :3, 3]
        rev = np.array([c == "R" for c in joint_types], dtype=float)[:, None]
        lin = rev * np.cross(z, p) + (1 - rev) * z
        return np.einsum("nr->rn", np.hstack([lin, rev * z]))

    R_0n = fk_all(dh, joint_types, q)[-1, :3, :3]
    p_ne = np.einsum("ij,j->i", R_0n, np.asarray(p_tool, dtype=float))
    return end_effector_jacobian(basic(dh, joint_types, q), p_ne)
