# s04: writes every matrix as an np.array([[...]]) literal, vectors as explicit columns
def change_jacobian_frame(J_b, R_ab):
    (a, b, c), (d, e, f), (g, h, k) = np.asarray(R_ab, dtype=float)
    big = np.array([[a, b, c, 0, 0, 0],
                    [d, e, f, 0, 0, 0],
                    [g, h, k, 0, 0, 0],
                    [0, 0, 0, a, b, c],
                    [0, 0, 0, d, e, f],
                    [0, 0, 0, g, h, k]], dtype=float)
    return big @ np.asarray(J_b, dtype=float).reshape(6, -1)


def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float).reshape(3, 3)
    S = np.asarray(S_b, dtype=float).reshape(3, 3)
    return R @ S @ R.T


def end_effector_jacobian(J_n, p_ne):
    x, y, z = np.asarray(p_ne, dtype=float).flatten()
    shift = np.array([[1, 0, 0, 0, z, -y],
                      [0, 1, 0, -z, 0, x],
                      [0, 0, 1, y, -x, 0],
                      [0, 0, 0, 1, 0, 0],
                      [0, 0, 0, 0, 1, 0],
                      [0, 0, 0, 0, 0, 1]], dtype=float)
    return shift @ np.asarray(J_n, dtype=float).reshape(6, -1)


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    tip = T[-1][:3, 3]
    cols = []
    for i, Ti in enumerate(T):
        zx, zy, zz = Ti[:3, 2]
        px, py, pz = tip - Ti[:3, 3]
        if joint_types[i] == "R":
            cols.append(np.array([[zy * pz - zz * py], [zz * px - zx * pz], [zx * py - zy * px], [zx], [zy], [zz]]))
        else:
            cols.append(np.array([[zx], [zy], [zz], [0.0], [0.0], [0.0]]))
    J0 = np.hstack(cols)
    p_ne = T[-1][:3, :3] @ np.asarray(p_tool, dtype=float).reshape(3, 1)
    return end_effector_jacobian(J0, p_ne.flatten())
