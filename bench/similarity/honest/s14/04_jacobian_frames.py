# s14: recursion and while loops: recursive helpers instead of for loops, counters, sums built up term by term
def change_jacobian_frame(J_b, R_ab):
    R = np.asarray(R_ab, dtype=float)
    J = np.asarray(J_b, dtype=float).reshape(6, -1)
    out = np.zeros_like(J)
    c = 0
    while c < J.shape[1]:
        out[:3, c] = R @ J[:3, c]
        out[3:, c] = R @ J[3:, c]
        c += 1
    return out


def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    S = np.asarray(S_b, dtype=float)
    return R.dot(S).dot(R.T)


def end_effector_jacobian(J_n, p_ne):
    J = np.asarray(J_n, dtype=float).reshape(6, -1)
    p = np.asarray(p_ne, dtype=float)
    J_e = J.copy()
    c = 0
    while c < J.shape[1]:
        J_e[:3, c] = J[:3, c] + np.cross(J[3:, c], p)
        c += 1
    return J_e


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    tip = T[-1][:3, 3]

    def build(i):
        if i == len(T):
            return np.zeros((6, 0))
        z = T[i][:3, 2]
        col = np.hstack((np.cross(z, tip - T[i][:3, 3]), z)) if joint_types[i] == "R" else np.hstack((z, np.zeros(3)))
        return np.column_stack((col, build(i + 1)))

    return end_effector_jacobian(build(0), T[-1][:3, :3] @ np.asarray(p_tool, dtype=float))
