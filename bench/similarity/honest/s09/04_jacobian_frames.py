# s09: MATLAB habits: preallocate with np.zeros and fill by index, 1-based loop counters, np.dot for products
def change_jacobian_frame(J_b, R_ab):
    Jb = np.array(J_b, dtype=float).reshape(6, -1)
    R = np.array(R_ab, dtype=float)
    Ja = np.zeros(Jb.shape)
    Ja[0:3, :] = np.dot(R, Jb[0:3, :])
    Ja[3:6, :] = np.dot(R, Jb[3:6, :])
    return Ja


def skew_in_frame(R_ab, S_b):
    R = np.array(R_ab, dtype=float)
    S = np.array(S_b, dtype=float)
    return np.dot(np.dot(R, S), np.transpose(R))


def end_effector_jacobian(J_n, p_ne):
    p = np.array(p_ne, dtype=float).ravel()
    P = np.zeros((3, 3))
    P[0, 1] = -p[2]
    P[0, 2] = p[1]
    P[1, 0] = p[2]
    P[1, 2] = -p[0]
    P[2, 0] = -p[1]
    P[2, 1] = p[0]
    X = np.eye(6)
    X[0:3, 3:6] = -P
    return np.dot(X, np.array(J_n, dtype=float).reshape(6, -1))


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    n = T.shape[0]
    J0 = np.zeros((6, n))
    for k in range(1, n + 1):
        zk = T[k - 1, 0:3, 2]
        if joint_types[k - 1] == "R":
            J0[0:3, k - 1] = np.cross(zk, T[n - 1, 0:3, 3] - T[k - 1, 0:3, 3])
            J0[3:6, k - 1] = zk
        else:
            J0[0:3, k - 1] = zk
    pne = np.dot(T[n - 1, 0:3, 0:3], np.array(p_tool, dtype=float).ravel())
    return end_effector_jacobian(J0, pne)
