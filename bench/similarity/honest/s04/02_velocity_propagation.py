# s04: writes every matrix as an np.array([[...]]) literal, vectors as explicit columns
def propagate_velocities(dh, joint_types, q, qd):
    table = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).flatten()
    qd = np.asarray(qd, dtype=float).flatten()
    w = np.array([[0.0], [0.0], [0.0]])
    v = np.array([[0.0], [0.0], [0.0]])
    z = np.array([[0.0], [0.0], [1.0]])
    W_out, V_out = [], []
    for i, (al, a, d, th) in enumerate(table):
        if joint_types[i] == "R":
            th = th + q[i]
        else:
            d = d + q[i]
        ca, sa, ct, st = np.cos(al), np.sin(al), np.cos(th), np.sin(th)
        # ^{i}_{i+1}R and ^{i}P_{i+1} of one modified DH row, written out
        R = np.array([[ct, -st, 0.0],
                      [st * ca, ct * ca, -sa],
                      [st * sa, ct * sa, ca]])
        P = np.array([[a], [-sa * d], [ca * d]])
        wx, wy, wz = w.flatten()
        W = np.array([[0.0, -wz, wy],
                      [wz, 0.0, -wx],
                      [-wy, wx, 0.0]])
        w_next = R.T @ w
        v_next = R.T @ (v + W @ P)
        if joint_types[i] == "R":
            w_next = w_next + qd[i] * z
        else:
            v_next = v_next + qd[i] * z
        W_out.append(w_next.flatten())
        V_out.append(v_next.flatten())
        w, v = w_next, v_next
    return np.array(W_out), np.array(V_out)


def tip_twist(dh, joint_types, q, qd):
    # straight in frame 0: every joint adds its own axis times its rate
    T = fk_all(dh, joint_types, q)
    qd = np.asarray(qd, dtype=float).flatten()
    tip = T[-1][:3, 3:4]
    v = np.array([[0.0], [0.0], [0.0]])
    w = np.array([[0.0], [0.0], [0.0]])
    for i in range(len(T)):
        z = T[i][:3, 2:3]
        if joint_types[i] == "R":
            zx, zy, zz = z.flatten()
            Z = np.array([[0.0, -zz, zy],
                          [zz, 0.0, -zx],
                          [-zy, zx, 0.0]])
            v = v + qd[i] * (Z @ (tip - T[i][:3, 3:4]))
            w = w + qd[i] * z
        else:
            v = v + qd[i] * z
    return np.vstack([v, w]).flatten()
