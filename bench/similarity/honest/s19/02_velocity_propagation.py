# s19: geometer: Rodrigues rotations, cross products and volumes (Gram-Schmidt, cofactor inverses), comments that draw the picture
def propagate_velocities(dh, joint_types, q, qd):
    def rodrigues(axis, angle):
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]], dtype=float)
        return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)

    ex, ez = np.array([1.0, 0, 0]), np.array([0.0, 0, 1])
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).ravel()
    qd = np.asarray(qd, dtype=float).ravel()
    w, v = np.zeros(3), np.zeros(3)
    omegas, velocities = [], []
    for i, kind in enumerate(joint_types):
        alpha, a, d, theta = dh[i]
        if kind == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        tilt = rodrigues(ex, alpha)
        R = tilt @ rodrigues(ez, theta)          # ^{i}_{i+1}R: tilt about x_i, then turn about the new z
        P = a * ex + d * (tilt @ ez)             # walk a along x_i, then d along the tilted z
        w_new = R.T @ w
        v_new = R.T @ (v + np.cross(w, P))
        if kind == "R":
            w_new = w_new + qd[i] * ez
        else:
            v_new = v_new + qd[i] * ez
        w, v = w_new, v_new
        omegas.append(w)
        velocities.append(v)
    return np.array(omegas), np.array(velocities)


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    axes = fk_all(dh, joint_types, q)[-1][:3, :3].T     # row k: frame n's k-th axis, drawn in frame 0
    # an arrow with frame-n numbers (c_x, c_y, c_z) is c_x x_n + c_y y_n + c_z z_n
    draw = lambda numbers: sum(c * axis for c, axis in zip(numbers, axes))
    return np.concatenate([draw(v[-1]), draw(omega[-1])])
