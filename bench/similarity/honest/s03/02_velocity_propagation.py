# s03: loves plain Python loops and lists, converts to an array only at the end
def propagate_velocities(dh, joint_types, q, qd):
    rows = [list(map(float, r)) for r in np.asarray(dh, dtype=float).reshape(-1, 4)]
    q = [float(x) for x in np.ravel(q)]
    qd = [float(x) for x in np.ravel(qd)]
    omegas, vels = [], []
    w = [0.0, 0.0, 0.0]
    v = [0.0, 0.0, 0.0]
    for i, row in enumerate(rows):
        alpha, a, d, theta = row
        if joint_types[i] == "R":
            theta += q[i]
        else:
            d += q[i]
        T = dh_transform(alpha, a, d, theta)
        R = [[T[r][c] for c in range(3)] for r in range(3)]
        P = [T[r][3] for r in range(3)]
        # omega x P, in frame i
        wxP = [w[1] * P[2] - w[2] * P[1], w[2] * P[0] - w[0] * P[2], w[0] * P[1] - w[1] * P[0]]
        carried = [v[k] + wxP[k] for k in range(3)]
        # multiply by R transposed: sum over the rows of R
        new_w = [sum(R[k][c] * w[k] for k in range(3)) for c in range(3)]
        new_v = [sum(R[k][c] * carried[k] for k in range(3)) for c in range(3)]
        if joint_types[i] == "R":
            new_w[2] += qd[i]
        else:
            new_v[2] += qd[i]
        omegas.append(new_w)
        vels.append(new_v)
        w, v = new_w, new_v
    return np.array(omegas), np.array(vels)


def tip_twist(dh, joint_types, q, qd):
    omegas, vels = propagate_velocities(dh, joint_types, q, qd)
    T = fk_all(dh, joint_types, q)[-1]
    twist = []
    for vec in (vels[-1], omegas[-1]):
        for r in range(3):
            twist.append(sum(T[r][c] * vec[c] for c in range(3)))
    return np.array(twist)
