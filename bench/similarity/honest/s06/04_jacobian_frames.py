# s06: defensive programmer: np.asarray with dtype, shape checks, asserts and ValueErrors before any maths
def change_jacobian_frame(J_b, R_ab):
    J_b = np.asarray(J_b, dtype=np.float64)
    if J_b.ndim == 1:
        J_b = J_b.reshape(6, 1)
    R_ab = np.asarray(R_ab, dtype=np.float64)
    if J_b.shape[0] != 6:
        raise ValueError(f"J_b must have 6 rows [v; omega], got shape {J_b.shape}")
    if R_ab.shape != (3, 3):
        raise ValueError(f"R_ab must be (3, 3), got shape {R_ab.shape}")
    block = np.zeros((6, 6), dtype=np.float64)
    block[:3, :3] = R_ab
    block[3:, 3:] = R_ab
    return block @ J_b


def skew_in_frame(R_ab, S_b):
    R_ab = np.asarray(R_ab, dtype=np.float64)
    S_b = np.asarray(S_b, dtype=np.float64)
    if R_ab.shape != (3, 3) or S_b.shape != (3, 3):
        raise ValueError("R_ab and S_b must both be (3, 3)")
    S_a = R_ab @ S_b @ R_ab.T
    assert np.allclose(S_a, -S_a.T, atol=1e-9 * max(1.0, float(np.abs(S_b).max()))), "S_b was not skew-symmetric"
    return S_a


def end_effector_jacobian(J_n, p_ne):
    J_n = np.asarray(J_n, dtype=np.float64)
    if J_n.ndim == 1:
        J_n = J_n.reshape(6, 1)
    if J_n.shape[0] != 6:
        raise ValueError(f"J_n must have 6 rows [v; omega], got shape {J_n.shape}")
    p = np.asarray(p_ne, dtype=np.float64)
    if p.size != 3:
        raise ValueError(f"p_ne must have 3 components, got shape {p.shape}")
    px, py, pz = p.reshape(3)
    p_hat = np.array([[0.0, -pz, py], [pz, 0.0, -px], [-py, px, 0.0]])
    J_e = J_n.copy()
    J_e[:3] = J_n[:3] - p_hat @ J_n[3:]
    return J_e


def tool_jacobian(dh, joint_types, q, p_tool):
    dh = np.asarray(dh, dtype=np.float64).reshape(-1, 4)
    n = dh.shape[0]
    if len(joint_types) != n or any(t not in "RP" for t in joint_types):
        raise ValueError("joint_types must have one letter 'R' or 'P' per DH row")
    p_tool = np.asarray(p_tool, dtype=np.float64)
    if p_tool.size != 3:
        raise ValueError(f"p_tool must have 3 components, got shape {p_tool.shape}")
    T = fk_all(dh, joint_types, q)
    x_p = T[-1, :3, 3]
    J0 = np.zeros((6, n), dtype=np.float64)
    for i in range(n):
        z_i = T[i, :3, 2]
        if joint_types[i] == "R":
            J0[:3, i] = np.cross(z_i, x_p - T[i, :3, 3])
            J0[3:, i] = z_i
        else:
            J0[:3, i] = z_i
    p_ne = T[-1, :3, :3] @ p_tool.reshape(3)
    return end_effector_jacobian(J0, p_ne)
