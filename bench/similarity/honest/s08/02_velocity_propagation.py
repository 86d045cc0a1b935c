# s08: builds small helper closures (hat, vee, cross, rotate, ...) inside every function and composes them
def propagate_velocities(dh, joint_types, q, qd):
    table = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).ravel()
    qd = np.asarray(qd, dtype=float).ravel()
    z = np.array([0.0, 0.0, 1.0])

    def rot_x(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0], [0.0, 0.0, 0.0, 1.0]])

    def rot_z(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])

    def shift(x, y, zz):
        T = np.eye(4)
        T[:3, 3] = [x, y, zz]
        return T

    def link(i):
        alpha, a, d, theta = table[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = rot_x(alpha) @ shift(a, 0.0, 0.0) @ rot_z(theta) @ shift(0.0, 0.0, d)
        return T[:3, :3], T[:3, 3]

    def step(w, v, i):
        R, P = link(i)
        w_next = R.T @ w
        v_next = R.T @ (v + np.cross(w, P))
        if joint_types[i] == "R":
            return w_next + qd[i] * z, v_next
        return w_next, v_next + qd[i] * z

    w, v = np.zeros(3), np.zeros(3)
    W, V = [], []
    for i in range(len(table)):
        w, v = step(w, v, i)
        W.append(w)
        V.append(v)
    return np.array(W), np.array(V)


def tip_twist(dh, joint_types, q, qd):
    W, V = propagate_velocities(dh, joint_types, q, qd)
    R_0n = fk_all(dh, joint_types, q)[-1][:3, :3]

    def to_base(x):
        return R_0n @ x

    return np.concatenate([to_base(V[-1]), to_base(W[-1])])
