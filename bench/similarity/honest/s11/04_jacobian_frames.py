# s11: functional style: comprehensions, map/zip, functools.reduce and small lambdas, no explicit index loops
def change_jacobian_frame(J_b, R_ab):
    R = np.asarray(R_ab, dtype=float)
    J = np.asarray(J_b, dtype=float).reshape(6, -1)
    return np.vstack([R @ half for half in (J[:3], J[3:])])


def skew_in_frame(R_ab, S_b):
    from functools import reduce
    R = np.asarray(R_ab, dtype=float)
    return reduce(np.matmul, [R, np.asarray(S_b, dtype=float), R.T])


def end_effector_jacobian(J_n, p_ne):
    p = np.asarray(p_ne, dtype=float)
    columns = np.asarray(J_n, dtype=float).reshape(6, -1).T
    return np.column_stack([np.concatenate([c[:3] + np.cross(c[3:], p), c[3:]]) for c in columns])


def tool_jacobian(dh, joint_types, q, p_tool):
    # straight to the tool point: every revolute column is z_i x (p_e - p_0i)
    frames = fk_all(dh, joint_types, q)
    p_e = frames[-1][:3, 3] + frames[-1][:3, :3] @ np.asarray(p_tool, dtype=float)
    column = lambda T, kind: np.concatenate(
        [np.cross(T[:3, 2], p_e - T[:3, 3]), T[:3, 2]] if kind == "R" else [T[:3, 2], np.zeros(3)])
    return np.column_stack([column(T, kind) for T, kind in zip(frames, joint_types)])
