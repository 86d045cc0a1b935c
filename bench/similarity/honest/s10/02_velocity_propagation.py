# s10: functional style: comprehensions, map/zip/reduce, np.stack, and the .dot method instead of @
def propagate_velocities(dh, joint_types, q, qd):
    from itertools import accumulate

    z = np.array([0.0, 0.0, 1.0])
    rows = np.asarray(dh, dtype=float).reshape(-1, 4)
    links = [dh_transform(al, a, d + (qi if t == "P" else 0.0), th + (qi if t == "R" else 0.0))
             for (al, a, d, th), t, qi in zip(rows, joint_types, np.asarray(q, dtype=float).ravel())]

    def step(state, link):
        (w, v), (T, t, rate) = state, link
        Rt, P = T[:3, :3].T, T[:3, 3]
        return (Rt.dot(w) + (rate * z if t == "R" else 0.0),
                Rt.dot(v + np.cross(w, P)) + (rate * z if t == "P" else 0.0))

    states = list(accumulate(zip(links, joint_types, np.asarray(qd, dtype=float).ravel()), step,
                             initial=(np.zeros(3), np.zeros(3))))[1:]
    return np.stack([w for w, _ in states]), np.stack([v for _, v in states])


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.concatenate([R.dot(v[-1]), R.dot(omega[-1])])
