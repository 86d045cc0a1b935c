# s06: defensive programmer: np.asarray with dtype, shape checks, asserts and ValueErrors before any maths
def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=np.float64)
    if dh.ndim != 2 or dh.shape[1] != 4:
        raise ValueError(f"dh must be (n, 4), got shape {dh.shape}")
    n = dh.shape[0]
    q = np.asarray(q, dtype=np.float64).reshape(-1)
    qd = np.asarray(qd, dtype=np.float64).reshape(-1)
    if len(joint_types) != n or q.shape != (n,) or qd.shape != (n,):
        raise ValueError("dh, joint_types, q and qd must all describe the same number of joints")
    if any(t not in "RP" for t in joint_types):
        raise ValueError(f"joint_types may hold only 'R' and 'P', got {joint_types!r}")
    omega = np.zeros((n, 3), dtype=np.float64)
    v = np.zeros((n, 3), dtype=np.float64)
    w_prev = np.zeros(3)
    v_prev = np.zeros(3)
    z_hat = np.array([0.0, 0.0, 1.0])
    for i in range(n):
        alpha, a, d, theta = dh[i]
        revolute = joint_types[i] == "R"
        T = dh_transform(alpha, a, d + (0.0 if revolute else q[i]), theta + (q[i] if revolute else 0.0))
        R_prev_to_this = T[:3, :3].T
        P = T[:3, 3]
        w_i = R_prev_to_this @ w_prev + (qd[i] * z_hat if revolute else 0.0)
        v_i = R_prev_to_this @ (v_prev + np.cross(w_prev, P)) + (0.0 if revolute else qd[i] * z_hat)
        omega[i], v[i] = w_i, v_i
        w_prev, v_prev = w_i, v_i
    assert np.all(np.isfinite(omega)) and np.all(np.isfinite(v))
    return omega, v


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    T = fk_all(dh, joint_types, q)
    if T.shape[0] != omega.shape[0]:
        raise ValueError("forward kinematics and propagation disagree on the number of joints")
    R_0n = T[-1, :3, :3]
    twist = np.empty(6, dtype=np.float64)
    twist[:3] = R_0n @ v[-1]
    twist[3:] = R_0n @ omega[-1]
    return twist
