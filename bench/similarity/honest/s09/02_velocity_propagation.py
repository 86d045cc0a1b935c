# s09: MATLAB habits: preallocate with np.zeros and fill by index, 1-based loop counters, np.dot for products
def propagate_velocities(dh, joint_types, q, qd):
    DH = np.array(dh, dtype=float).reshape(-1, 4)
    q = np.array(q, dtype=float).ravel()
    qd = np.array(qd, dtype=float).ravel()
    n = DH.shape[0]
    w = np.zeros((n + 1, 3))   # row 0 is the base, at rest
    v = np.zeros((n + 1, 3))
    z = np.zeros(3)
    z[2] = 1.0
    for k in range(1, n + 1):
        alpha = DH[k - 1, 0]
        a = DH[k - 1, 1]
        d = DH[k - 1, 2]
        theta = DH[k - 1, 3]
        if joint_types[k - 1] == "R":
            theta = theta + q[k - 1]
        else:
            d = d + q[k - 1]
        T = dh_transform(alpha, a, d, theta)
        Rt = np.transpose(T[0:3, 0:3])
        P = T[0:3, 3]
        w[k, :] = np.dot(Rt, w[k - 1, :])
        v[k, :] = np.dot(Rt, v[k - 1, :] + np.cross(w[k - 1, :], P))
        if joint_types[k - 1] == "R":
            w[k, :] = w[k, :] + qd[k - 1] * z
        else:
            v[k, :] = v[k, :] + qd[k - 1] * z
    return w[1:n + 1, :], v[1:n + 1, :]


def tip_twist(dh, joint_types, q, qd):
    w, v = propagate_velocities(dh, joint_types, q, qd)
    T = fk_all(dh, joint_types, q)
    n = T.shape[0]
    R0n = T[n - 1, 0:3, 0:3]
    X = np.zeros(6)
    X[0:3] = np.dot(R0n, v[n - 1, :])
    X[3:6] = np.dot(R0n, w[n - 1, :])
    return X
