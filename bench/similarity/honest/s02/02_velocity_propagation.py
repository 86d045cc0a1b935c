# s02: terse vectorised numpy, one-liners, np.cross / np.block / broadcasting, @ everywhere
def propagate_velocities(dh, joint_types, q, qd):
    dh, q, qd = np.asarray(dh, float).reshape(-1, 4), np.asarray(q, float).ravel(), np.asarray(qd, float).ravel()
    rev = np.array([t == "R" for t in joint_types])
    rows = dh + np.column_stack([0 * q, 0 * q, np.where(rev, 0, q), np.where(rev, q, 0)])
    w, v, ws, vs = np.zeros(3), np.zeros(3), [], []
    for (al, a, d, th), r, rate in zip(rows, rev, qd):
        T = dh_transform(al, a, d, th)
        w, v = T[:3, :3].T @ w + r * rate * np.eye(3)[2], T[:3, :3].T @ (v + np.cross(w, T[:3, 3])) + (not r) * rate * np.eye(3)[2]
        ws.append(w)
        vs.append(v)
    return np.array(ws), np.array(vs)


def tip_twist(dh, joint_types, q, qd):
    w, v = propagate_velocities(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[-1, :3, :3]
    return np.concatenate([R @ v[-1], R @ w[-1]])
