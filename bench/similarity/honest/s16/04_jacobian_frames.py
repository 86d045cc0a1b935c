# s16: screw-theory thinker: twists, 4x4 homogeneous matrices and 6x6 adjoint/shift matrices for every step
def change_jacobian_frame(J_b, R_ab):
    # the adjoint of a pure rotation is blockdiag(R, R)
    return np.kron(np.eye(2), np.asarray(R_ab, dtype=float)) @ np.asarray(J_b, dtype=float).reshape(6, -1)


def skew_in_frame(R_ab, S_b):
    # conjugate the 4x4 matrix [[S, 0], [0, 0]] by the pure rotation T = [[R, 0], [0, 1]]
    T = np.eye(4)
    T[:3, :3] = np.asarray(R_ab, dtype=float)
    S4 = np.zeros((4, 4))
    S4[:3, :3] = np.asarray(S_b, dtype=float)
    return (T @ S4 @ np.linalg.inv(T))[:3, :3]


def end_effector_jacobian(J_n, p_ne):
    shift = np.eye(6)
    shift[:3, 3:] = -np.cross(np.eye(3), np.asarray(p_ne, dtype=float))   # -hat(p_ne)
    return shift @ np.asarray(J_n, dtype=float).reshape(6, -1)


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    T_ne = np.eye(4)
    T_ne[:3, 3] = np.asarray(p_tool, dtype=float)
    T_0e = T[-1] @ T_ne
    columns = []
    for T_0i, kind in zip(T, joint_types):
        z = T_0i[:3, 2]
        unit_twist = np.concatenate([np.zeros(3), z]) if kind == "R" else np.concatenate([z, np.zeros(3)])
        columns.append(unit_twist)
    J_joints = np.array(columns).T                   # each column referred to its own joint's origin
    J = np.zeros_like(J_joints)
    for i, T_0i in enumerate(T):
        shift = np.eye(6)
        shift[:3, 3:] = -np.cross(np.eye(3), T_0e[:3, 3] - T_0i[:3, 3])
        J[:, i] = shift @ J_joints[:, i]
    return J
