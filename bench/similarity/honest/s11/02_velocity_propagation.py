# s11: functional style: comprehensions, map/zip, functools.reduce and small lambdas, no explicit index loops
def propagate_velocities(dh, joint_types, q, qd):
    from itertools import accumulate
    rows = np.asarray(dh, dtype=float).reshape(-1, 4)
    z = np.array([0.0, 0.0, 1.0])

    def step(state, link):
        w, v = state
        (alpha, a, d, theta), kind, qi, qdi = link
        revolute = kind == "R"
        T = dh_transform(alpha, a, d + (0.0 if revolute else qi), theta + (qi if revolute else 0.0))
        R_back, P = T[:3, :3].T, T[:3, 3]
        w_next = R_back @ w + (qdi * z if revolute else 0.0 * z)
        v_next = R_back @ (v + np.cross(w, P)) + (0.0 * z if revolute else qdi * z)
        return w_next, v_next

    links = zip(rows, joint_types, np.ravel(q).astype(float), np.ravel(qd).astype(float))
    states = list(accumulate(links, step, initial=(np.zeros(3), np.zeros(3))))[1:]
    return np.array([s[0] for s in states]), np.array([s[1] for s in states])


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R_0n = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.concatenate([R_0n @ rows[-1] for rows in (v, omega)])
