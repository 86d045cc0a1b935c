# s20: vectorizer: masks, lookup tables, broadcasting over stacks, cumulative sums; no per-element Python arithmetic
def change_jacobian_frame(J_b, R_ab):
    halves = np.asarray(J_b, dtype=float).reshape(2, 3, -1)
    turned = np.tensordot(np.asarray(R_ab, dtype=float), halves, axes=([1], [1]))   # (3, 2, n)
    return turned.transpose(1, 0, 2).reshape(6, -1)


def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    return R @ np.asarray(S_b, dtype=float) @ R.swapaxes(-1, -2)


def end_effector_jacobian(J_n, p_ne):
    J = np.asarray(J_n, dtype=float).reshape(6, -1)
    p = np.asarray(p_ne, dtype=float).reshape(3, 1)
    extra = np.cross(J[3:], p, axis=0)                 # omega x p_ne, column by column
    return J + np.vstack([extra, np.zeros_like(extra)])


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    z, origins = T[:, :3, 2], T[:, :3, 3]
    tool_point = T[-1, :3, 3] + T[-1, :3, :3] @ np.asarray(p_tool, dtype=float)
    revolute = (np.array(list(joint_types)) == "R")[:, None]
    linear = np.where(revolute, np.cross(z, tool_point - origins), z)
    return np.hstack([linear, np.where(revolute, z, 0.0)]).T
