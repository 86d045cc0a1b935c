# s07: reaches for SymPy whenever it can (symbolic matrices, .cross, lambdify), converts back to floats at the end
def change_jacobian_frame(J_b, R_ab):
    R = sp.Matrix(np.asarray(R_ab, dtype=float).tolist())
    J = sp.Matrix(np.asarray(J_b, dtype=float).reshape(6, -1).tolist())
    return np.array((sp.diag(R, R) * J).tolist(), dtype=float)


def skew_in_frame(R_ab, S_b):
    R = sp.Matrix(np.asarray(R_ab, dtype=float).tolist())
    S = sp.Matrix(np.asarray(S_b, dtype=float).tolist())
    return np.array((R * S * R.T).tolist(), dtype=float)


def end_effector_jacobian(J_n, p_ne):
    x, y, z = np.asarray(p_ne, dtype=float).ravel().tolist()
    P = sp.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    shift = sp.Matrix(sp.BlockMatrix([[sp.eye(3), -P], [sp.zeros(3, 3), sp.eye(3)]]))
    J = sp.Matrix(np.asarray(J_n, dtype=float).reshape(6, -1).tolist())
    return np.array((shift * J).tolist(), dtype=float)


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    tip = sp.Matrix(T[-1][:3, 3].tolist())
    columns = []
    for i in range(len(T)):
        z = sp.Matrix(T[i][:3, 2].tolist())
        if joint_types[i] == "R":
            columns.append(sp.Matrix.vstack(z.cross(tip - sp.Matrix(T[i][:3, 3].tolist())), z))
        else:
            columns.append(sp.Matrix.vstack(z, sp.zeros(3, 1)))
    J0 = np.array(sp.Matrix.hstack(*columns).tolist(), dtype=float)
    R = sp.Matrix(T[-1][:3, :3].tolist())
    p_ne = R * sp.Matrix(np.asarray(p_tool, dtype=float).ravel().tolist())
    return end_effector_jacobian(J0, np.array(p_ne.T.tolist()[0], dtype=float))
