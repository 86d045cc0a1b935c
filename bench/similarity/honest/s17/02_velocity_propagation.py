# s17: linear-algebra person: np.dot, np.linalg.solve/lstsq instead of inverses and transposes, QR and eigh, Kronecker products
def propagate_velocities(dh, joint_types, q, qd):
    params = np.array(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    n = params.shape[0]
    omega = np.zeros((n, 3))
    v = np.zeros((n, 3))
    w_i, v_i = np.zeros(3), np.zeros(3)
    e3 = np.array([0.0, 0.0, 1.0])
    for k in range(n):
        alpha, a, d, theta = params[k]
        if joint_types[k] == "R":
            theta += q[k]
        else:
            d += q[k]
        T = dh_transform(alpha, a, d, theta)
        R, P = T[:3, :3], T[:3, 3]
        # express in frame k+1: solve R x = y rather than forming the transpose
        w_next = np.linalg.solve(R, w_i)
        v_next = np.linalg.solve(R, v_i + np.cross(w_i, P))
        if joint_types[k] == "R":
            w_next = w_next + qd[k] * e3
        else:
            v_next = v_next + qd[k] * e3
        omega[k], v[k] = w_next, v_next
        w_i, v_i = w_next, v_next
    return omega, v


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.concatenate((np.dot(R, v[-1]), np.dot(R, omega[-1])))
