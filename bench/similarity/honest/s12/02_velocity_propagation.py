# s12: tensor person: Levi-Civita symbol and np.einsum for every product, np.kron for blocks
def propagate_velocities(dh, joint_types, q, qd):
    table = np.array(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    n = table.shape[0]
    prismatic = np.array([c == "P" for c in joint_types])
    # put the joint values into the table (a copy): theta for R, d for P
    table[:, 3] += np.where(prismatic, 0.0, q)
    table[:, 2] += np.where(prismatic, q, 0.0)
    T = np.stack([dh_transform(*row) for row in table])        # ^{i-1}_i T, i = 1..n
    eps = np.zeros((3, 3, 3))
    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0
    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0
    e3 = np.array([0.0, 0.0, 1.0])
    omega = np.zeros((n + 1, 3))
    v = np.zeros((n + 1, 3))
    for i in range(n):
        R, P = T[i, :3, :3], T[i, :3, 3]
        omega[i + 1] = np.einsum("ji,j->i", R, omega[i]) + (~prismatic[i]) * qd[i] * e3
        carried = v[i] + np.einsum("ijk,j,k->i", eps, omega[i], P)
        v[i + 1] = np.einsum("ji,j->i", R, carried) + prismatic[i] * qd[i] * e3
    return omega[1:], v[1:]


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R_0n = fk_all(dh, joint_types, q)[-1, :3, :3]
    return np.einsum("ij,j->i", np.kron(np.eye(2), R_0n), np.concatenate([v[-1], omega[-1]]))
