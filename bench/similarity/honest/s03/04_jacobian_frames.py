# s03: loves plain Python loops and lists, converts to an array only at the end
def change_jacobian_frame(J_b, R_ab):
    R = [[float(x) for x in row] for row in np.asarray(R_ab)]
    J = np.asarray(J_b, dtype=float).reshape(6, -1)
    new_columns = []
    for c in range(J.shape[1]):
        col = [float(x) for x in J[:, c]]
        new = []
        for half in (col[:3], col[3:]):
            for r in range(3):
                new.append(sum(R[r][k] * half[k] for k in range(3)))
        new_columns.append(new)
    return np.array(new_columns).reshape(-1, 6).T


def skew_in_frame(R_ab, S_b):
    R = [[float(x) for x in row] for row in np.asarray(R_ab)]
    S = [[float(x) for x in row] for row in np.asarray(S_b)]
    # the vector of S_b (averaging the mirrored entries), rotated into a, then its skew matrix
    w = [(S[2][1] - S[1][2]) / 2, (S[0][2] - S[2][0]) / 2, (S[1][0] - S[0][1]) / 2]
    u = [sum(R[r][k] * w[k] for k in range(3)) for r in range(3)]
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


def end_effector_jacobian(J_n, p_ne):
    J = np.asarray(J_n, dtype=float).reshape(6, -1)
    p = [float(x) for x in np.ravel(p_ne)]
    columns = []
    for c in range(J.shape[1]):
        v = list(J[:3, c])
        w = list(J[3:, c])
        extra = [w[1] * p[2] - w[2] * p[1], w[2] * p[0] - w[0] * p[2], w[0] * p[1] - w[1] * p[0]]
        columns.append([v[k] + extra[k] for k in range(3)] + w)
    return np.array(columns).reshape(-1, 6).T


def tool_jacobian(dh, joint_types, q, p_tool):
    frames = fk_all(dh, joint_types, q)
    tip = [frames[-1][r][3] for r in range(3)]
    columns = []
    for i, T in enumerate(frames):
        z = [T[r][2] for r in range(3)]
        p = [tip[r] - T[r][3] for r in range(3)]
        if joint_types[i] == "R":
            columns.append([z[1] * p[2] - z[2] * p[1], z[2] * p[0] - z[0] * p[2], z[0] * p[1] - z[1] * p[0]] + z)
        else:
            columns.append(z + [0.0, 0.0, 0.0])
    J0 = np.array(columns, dtype=float).T
    tool = [float(x) for x in np.ravel(p_tool)]
    p_ne = [sum(frames[-1][r][k] * tool[k] for k in range(3)) for r in range(3)]
    return end_effector_jacobian(J0, p_ne)
