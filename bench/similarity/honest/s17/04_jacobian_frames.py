# s17: linear-algebra person: np.dot, np.linalg.solve/lstsq instead of inverses and transposes, QR and eigh, Kronecker products
def change_jacobian_frame(J_b, R_ab):
    R = np.asarray(R_ab, dtype=float)
    A = np.zeros((6, 6))
    A[:3, :3] = R
    A[3:, 3:] = R
    return np.dot(A, np.asarray(J_b, dtype=float).reshape(6, -1))


def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    RS = np.dot(R, np.asarray(S_b, dtype=float))
    # X = R S R^-1  <=>  X R = R S  <=>  R^T X^T = (R S)^T
    return np.linalg.solve(R.T, RS.T).T


def end_effector_jacobian(J_n, p_ne):
    P = np.zeros((3, 3))
    P[[2, 0, 1], [1, 2, 0]] = np.asarray(p_ne, dtype=float)
    P = P - P.T
    A = np.eye(6)
    A[:3, 3:] = -P
    return np.dot(A, np.asarray(J_n, dtype=float).reshape(6, -1))


def tool_jacobian(dh, joint_types, q, p_tool):
    def basic_jacobian(dh, joint_types, q):
        T = fk_all(dh, joint_types, q)
        J = np.zeros((6, len(joint_types)))
        for i, kind in enumerate(joint_types):
            z = T[i, :3, 2]
            if kind == "P":
                J[:3, i] = z
            else:
                J[:3, i] = np.cross(z, T[-1, :3, 3] - T[i, :3, 3])
                J[3:, i] = z
        return J

    R_0n = fk_all(dh, joint_types, q)[-1, :3, :3]
    return end_effector_jacobian(basic_jacobian(dh, joint_types, q), np.dot(R_0n, np.asarray(p_tool, dtype=float)))
