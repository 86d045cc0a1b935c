# s16: screw-theory thinker: twists, 4x4 homogeneous matrices and 6x6 adjoint/shift matrices for every step
def propagate_velocities(dh, joint_types, q, qd):
    def hat(u):
        return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])

    def adjoint_inverse(T):
        # maps a twist [v; w] of frame i (at its origin, in its axes) to frame i+1, for T = ^{i}_{i+1}T
        R, P = T[:3, :3], T[:3, 3]
        Ad = np.zeros((6, 6))
        Ad[:3, :3] = R.T
        Ad[:3, 3:] = -R.T @ hat(P)
        Ad[3:, 3:] = R.T
        return Ad

    table = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).ravel()
    qd = np.asarray(qd, dtype=float).ravel()
    screws = {"R": np.array([0.0, 0, 0, 0, 0, 1]), "P": np.array([0.0, 0, 1, 0, 0, 0])}
    twist = np.zeros(6)
    twists = []
    for (alpha, a, d, theta), kind, qi, rate in zip(table, joint_types, q, qd):
        T = dh_transform(alpha, a, d + qi * (kind == "P"), theta + qi * (kind == "R"))
        twist = adjoint_inverse(T) @ twist + rate * screws[kind]
        twists.append(twist)
    twists = np.array(twists).reshape(-1, 6)
    return twists[:, 3:], twists[:, :3]


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R_0n = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.kron(np.eye(2), R_0n) @ np.concatenate([v[-1], omega[-1]])
