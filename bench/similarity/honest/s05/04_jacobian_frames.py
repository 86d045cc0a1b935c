# s05: math-textbook style, single-letter names as on the blackboard, the Levi-Civita symbol where it fits
def change_jacobian_frame(J_b, R_ab):
    R = np.asarray(R_ab, dtype=float)
    J = np.asarray(J_b, dtype=float).reshape(6, -1)
    return np.vstack((R @ J[:3], R @ J[3:]))


def skew_in_frame(R_ab, S_b):
    # R w^ R^T = (R w)^ : read w off S, rotate it, and build the hat matrix again
    e = np.zeros((3, 3, 3))
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        e[i, j, k], e[j, i, k] = 1.0, -1.0
    R = np.asarray(R_ab, dtype=float)
    w = -0.5 * np.einsum("ijk,ij->k", e, np.asarray(S_b, dtype=float))
    return -np.einsum("ijk,k->ij", e, R @ w)


def end_effector_jacobian(J_n, p_ne):
    J = np.asarray(J_n, dtype=float).reshape(6, -1)
    r = np.asarray(p_ne, dtype=float).ravel()
    # v_e = v + w x r for every column; w unchanged
    return np.vstack((J[:3] + np.cross(J[3:].T, r).T, J[3:]))


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    o, R = T[-1][:3, 3], T[-1][:3, :3]
    x = o + R @ np.asarray(p_tool, dtype=float).ravel()
    n = len(T)
    J = np.zeros((6, n))
    for i in range(n):
        z, p = T[i][:3, 2], T[i][:3, 3]
        if joint_types[i] == "R":
            J[:, i] = np.r_[np.cross(z, x - p), z]
        else:
            J[:, i] = np.r_[z, 0.0, 0.0, 0.0]
    return J
