# s15: plain Python: floats, lists and the math module; nested helper functions for the linear algebra; returns lists
def change_jacobian_frame(J_b, R_ab):
    R = [[float(c) for c in row] for row in R_ab]
    J = [[float(c) for c in row] for row in np.reshape(np.asarray(J_b, dtype=float), (6, -1)).tolist()]
    n = len(J[0])
    out = [[0.0] * n for _ in range(6)]
    for top in (0, 3):
        for i in range(3):
            for c in range(n):
                out[top + i][c] = sum(R[i][k] * J[top + k][c] for k in range(3))
    return out


def skew_in_frame(R_ab, S_b):
    R = [[float(c) for c in row] for row in R_ab]
    S = [[float(c) for c in row] for row in S_b]

    def matmul(A, B):
        return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]

    R_t = [[R[j][i] for j in range(3)] for i in range(3)]
    return matmul(matmul(R, S), R_t)


def end_effector_jacobian(J_n, p_ne):
    J = np.reshape(np.asarray(J_n, dtype=float), (6, -1)).tolist()
    px, py, pz = [float(c) for c in p_ne]
    out = [row[:] for row in J]
    for c in range(len(J[0])):
        wx, wy, wz = J[3][c], J[4][c], J[5][c]
        # v_e = v_n + omega x p_ne
        out[0][c] += wy * pz - wz * py
        out[1][c] += wz * px - wx * pz
        out[2][c] += wx * py - wy * px
    return out


def tool_jacobian(dh, joint_types, q, p_tool):
    frames = fk_all(dh, joint_types, q).tolist()
    last = frames[-1]
    pt = [float(c) for c in p_tool]
    # the tool point itself, in frame 0
    e = [last[i][3] + sum(last[i][k] * pt[k] for k in range(3)) for i in range(3)]
    columns = []
    for frame, kind in zip(frames, joint_types):
        z = [frame[0][2], frame[1][2], frame[2][2]]
        if kind == "R":
            p = [e[k] - frame[k][3] for k in range(3)]
            columns.append([z[1] * p[2] - z[2] * p[1], z[2] * p[0] - z[0] * p[2], z[0] * p[1] - z[1] * p[0]] + z)
        else:
            columns.append(z + [0.0, 0.0, 0.0])
    return [[col[r] for col in columns] for r in range(6)]
