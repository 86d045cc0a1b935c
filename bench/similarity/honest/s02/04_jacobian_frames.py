# s02: terse vectorised numpy, one-liners, np.cross / np.block / broadcasting, @ everywhere
def change_jacobian_frame(J_b, R_ab):
    return np.kron(np.eye(2), np.asarray(R_ab, float)) @ np.asarray(J_b, float).reshape(6, -1)


def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, float)
    return R @ np.asarray(S_b, float) @ R.T


def end_effector_jacobian(J_n, p_ne):
    P = np.cross(np.eye(3), np.asarray(p_ne, float).ravel())
    return np.block([[np.eye(3), -P], [np.zeros((3, 3)), np.eye(3)]]) @ np.asarray(J_n, float).reshape(6, -1)


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    z, rev = T[:, :3, 2], np.array([t == "R" for t in joint_types])[:, None]
    J0 = np.vstack([np.where(rev, np.cross(z, T[-1, :3, 3] - T[:, :3, 3]), z).T, (rev * z).T])
    return end_effector_jacobian(J0, T[-1, :3, :3] @ np.asarray(p_tool, float).ravel())
