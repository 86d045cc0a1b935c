# s05: math-textbook style, single-letter names as on the blackboard, the Levi-Civita symbol where it fits
def propagate_velocities(dh, joint_types, q, qd):
    # sum the joint contributions in frame 0, then write each link's velocity in its own frame:
    # w_i = sum_{j<=i} e_j qd_j z_j,  v_i = sum_{j<=i} qd_j (e_j z_j x (p_i - p_j) + (1 - e_j) z_j)
    T = fk_all(dh, joint_types, q)
    s = np.asarray(qd, dtype=float).ravel()
    n = len(T)
    e = np.array([1.0 if c == "R" else 0.0 for c in joint_types[:n]])
    z, p, R = T[:, :3, 2], T[:, :3, 3], T[:, :3, :3]
    W, V = np.zeros((n, 3)), np.zeros((n, 3))
    for i in range(n):
        w = np.zeros(3)
        v = np.zeros(3)
        for j in range(i + 1):
            w = w + e[j] * s[j] * z[j]
            v = v + s[j] * (e[j] * np.cross(z[j], p[i] - p[j]) + (1 - e[j]) * z[j])
        W[i], V[i] = R[i].T @ w, R[i].T @ v
    return W, V


def tip_twist(dh, joint_types, q, qd):
    W, V = propagate_velocities(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[-1][:3, :3]
    B = np.zeros((6, 6))
    B[:3, :3] = B[3:, 3:] = R
    return B @ np.r_[V[-1], W[-1]]
