# s10: functional style: comprehensions, map/zip/reduce, np.stack, and the .dot method instead of @
def change_jacobian_frame(J_b, R_ab):
    J = np.asarray(J_b, dtype=float).reshape(6, -1)
    R = np.asarray(R_ab, dtype=float)
    return np.einsum("ij,kjn->kin", R, J.reshape(2, 3, -1)).reshape(6, -1)


def skew_in_frame(R_ab, S_b):
    R, S = (np.asarray(M, dtype=float) for M in (R_ab, S_b))
    # column j of R S R^T is R S (R^T e_j), and R^T e_j is row j of R
    return np.stack([R.dot(S.dot(row)) for row in R], axis=1)


def end_effector_jacobian(J_n, p_ne):
    J = np.asarray(J_n, dtype=float).reshape(6, -1)
    p = np.asarray(p_ne, dtype=float).ravel()
    moved = [np.concatenate([col[:3] + np.cross(col[3:], p), col[3:]]) for col in J.T]
    return np.stack(moved, axis=1) if moved else J.copy()


def tool_jacobian(dh, joint_types, q, p_tool):
    frames = fk_all(dh, joint_types, q)
    tip = frames[-1][:3, 3]
    column = {
        "R": lambda T: np.concatenate([np.cross(T[:3, 2], tip - T[:3, 3]), T[:3, 2]]),
        "P": lambda T: np.concatenate([T[:3, 2], np.zeros(3)]),
    }
    J0 = np.stack([column[t](T) for T, t in zip(frames, joint_types)], axis=1)
    return end_effector_jacobian(J0, frames[-1][:3, :3].dot(np.asarray(p_tool, dtype=float).ravel()))
