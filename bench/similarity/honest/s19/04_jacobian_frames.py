# s19: geometer: Rodrigues rotations, cross products and volumes (Gram-Schmidt, cofactor inverses), comments that draw the picture
def change_jacobian_frame(J_b, R_ab):
    J = np.asarray(J_b, dtype=float).reshape(2, 3, -1)      # [v-rows, omega-rows], each (3, n)
    return np.matmul(np.asarray(R_ab, dtype=float), J).reshape(6, -1)


def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    S = np.asarray(S_b, dtype=float)
    w_b = np.array([S[2, 1], S[0, 2], S[1, 0]])
    # column j of R S R^T is R (w_b x (R^T e_j)), and R^T e_j is row j of R
    return np.column_stack([R @ np.cross(w_b, R[j]) for j in range(3)])


def end_effector_jacobian(J_n, p_ne):
    J = np.asarray(J_n, dtype=float).reshape(6, -1)
    p = np.asarray(p_ne, dtype=float)
    J_e = J.copy()
    # v_e = v_n - p x omega, for every column at once
    J_e[:3] = J[:3] - np.cross(p, J[3:], axisb=0).T
    return J_e


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    tip = T[-1][:3, 3]
    J0 = np.zeros((6, len(joint_types)))
    for i, kind in enumerate(joint_types):
        axis = T[i][:3, 2]
        J0[:, i] = np.r_[np.cross(axis, tip - T[i][:3, 3]), axis] if kind == "R" else np.r_[axis, 0.0, 0.0, 0.0]
    p_ne = T[-1][:3, :3] @ np.asarray(p_tool, dtype=float)    # the tool's offset, turned with the last link
    return end_effector_jacobian(J0, p_ne)
