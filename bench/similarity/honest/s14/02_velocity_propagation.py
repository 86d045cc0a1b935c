# s14: recursion and while loops: recursive helpers instead of for loops, counters, sums built up term by term
def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).ravel()
    qd = np.asarray(qd, dtype=float).ravel()
    n = len(dh)

    def link(i):
        """(omega_i, v_i) of link i in frame i, i = 0..n, by recursion towards the base."""
        if i == 0:
            return np.zeros(3), np.zeros(3)
        w_prev, v_prev = link(i - 1)
        alpha, a, d, theta = dh[i - 1]
        if joint_types[i - 1] == "R":
            theta = theta + q[i - 1]
        else:
            d = d + q[i - 1]
        T = dh_transform(alpha, a, d, theta)
        R_t = T[:3, :3].T
        w = R_t @ w_prev
        v = R_t @ (v_prev + np.cross(w_prev, T[:3, 3]))
        if joint_types[i - 1] == "R":
            w = w + np.array([0.0, 0.0, qd[i - 1]])
        else:
            v = v + np.array([0.0, 0.0, qd[i - 1]])
        return w, v

    omega, v = np.zeros((n, 3)), np.zeros((n, 3))
    i = 1
    while i <= n:
        omega[i - 1], v[i - 1] = link(i)
        i += 1
    return omega, v


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.hstack((R @ v[-1], R @ omega[-1]))
