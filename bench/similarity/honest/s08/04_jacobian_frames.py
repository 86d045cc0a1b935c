# s08: builds small helper closures (hat, vee, cross, rotate, ...) inside every function and composes them
def change_jacobian_frame(J_b, R_ab):
    R = np.asarray(R_ab, dtype=float)
    J = np.asarray(J_b, dtype=float).reshape(6, -1)

    def rotate(rows):
        return R @ rows

    return np.concatenate([rotate(J[:3]), rotate(J[3:])], axis=0)


def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)

    def conjugate(M):
        return R @ M @ R.T

    return conjugate(np.asarray(S_b, dtype=float))


def end_effector_jacobian(J_n, p_ne):
    J = np.asarray(J_n, dtype=float).reshape(6, -1)
    p = np.asarray(p_ne, dtype=float).ravel()

    def moved(col):
        v, w = col[:3], col[3:]
        return np.concatenate([v + np.cross(w, p), w])

    return np.column_stack([moved(J[:, k]) for k in range(J.shape[1])])


def tool_jacobian(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)

    def axis(i):
        return T[i][:3, 2]

    def origin(i):
        return T[i][:3, 3]

    def column(i):
        z = axis(i)
        if joint_types[i] == "R":
            return np.concatenate([np.cross(z, origin(-1) - origin(i)), z])
        return np.concatenate([z, np.zeros(3)])

    J0 = np.column_stack([column(i) for i in range(len(T))])
    return end_effector_jacobian(J0, T[-1][:3, :3] @ np.asarray(p_tool, dtype=float).ravel())
