# s13: structural pattern matching (match/case), guard clauses, annotated locals, closed-form formulas
def change_jacobian_frame(J_b, R_ab):
    R: np.ndarray = np.asarray(R_ab, dtype=float)
    J: np.ndarray = np.asarray(J_b, dtype=float)
    if J.ndim == 1:
        J = J.reshape(6, 1)
    out: np.ndarray = np.empty_like(J)
    out[:3] = R @ J[:3]
    out[3:] = R @ J[3:]
    return out


def skew_in_frame(R_ab, S_b):
    R: np.ndarray = np.asarray(R_ab, dtype=float)
    S: np.ndarray = np.asarray(S_b, dtype=float)
    # the operator of the rotated vector: hat(R w_b), with w_b read off S_b
    w: np.ndarray = R @ np.array([S[2, 1], S[0, 2], S[1, 0]])
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def end_effector_jacobian(J_n, p_ne):
    J: np.ndarray = np.asarray(J_n, dtype=float)
    if J.ndim == 1:
        J = J.reshape(6, 1)
    px, py, pz = (float(c) for c in np.ravel(p_ne))
    p_hat: np.ndarray = np.array([[0.0, -pz, py], [pz, 0.0, -px], [-py, px, 0.0]])
    J_e: np.ndarray = J.copy()
    J_e[:3] = J[:3] - p_hat @ J[3:]
    return J_e


def tool_jacobian(dh, joint_types, q, p_tool):
    frames: np.ndarray = fk_all(dh, joint_types, q)
    tip: np.ndarray = frames[-1][:3, 3]
    J0: np.ndarray = np.zeros((6, len(frames)))
    for i, kind in enumerate(joint_types):
        z = frames[i][:3, 2]
        match kind:
            case "R":
                J0[:, i] = np.concatenate([np.cross(z, tip - frames[i][:3, 3]), z])
            case "P":
                J0[:3, i] = z
    return end_effector_jacobian(J0, frames[-1][:3, :3] @ np.asarray(p_tool, dtype=float))
