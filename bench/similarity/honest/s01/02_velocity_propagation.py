# s01: long explicit element-by-element code, many named intermediate variables, a comment on every step
def propagate_velocities(dh, joint_types, q, qd):
    # make float copies of the inputs
    dh_table = np.array(dh, dtype=float).reshape(-1, 4)
    q_values = np.array(q, dtype=float).reshape(-1)
    qd_values = np.array(qd, dtype=float).reshape(-1)
    number_of_joints = dh_table.shape[0]
    # the base is at rest
    omega_prev = np.zeros(3)
    v_prev = np.zeros(3)
    z_unit = np.array([0.0, 0.0, 1.0])
    omega_all = np.zeros((number_of_joints, 3))
    v_all = np.zeros((number_of_joints, 3))
    for k in range(number_of_joints):
        alpha = dh_table[k, 0]
        a_len = dh_table[k, 1]
        d_off = dh_table[k, 2]
        theta = dh_table[k, 3]
        # the joint value goes into theta (revolute) or d (prismatic)
        is_revolute = joint_types[k] == "R"
        if is_revolute:
            theta = theta + q_values[k]
        else:
            d_off = d_off + q_values[k]
        # the transform from frame k to frame k+1
        T_step = dh_transform(alpha, a_len, d_off, theta)
        R_k_kp1 = T_step[:3, :3]
        P_k_kp1 = T_step[:3, 3]
        # the inverse rotation, from frame k into frame k+1
        R_kp1_k = R_k_kp1.T
        # carry: velocity of the next origin, still in frame k
        carried_v = v_prev + np.cross(omega_prev, P_k_kp1)
        # convert both vectors into frame k+1
        omega_new = R_kp1_k @ omega_prev
        v_new = R_kp1_k @ carried_v
        # add what the joint itself contributes along its own z axis
        if is_revolute:
            omega_new = omega_new + qd_values[k] * z_unit
        else:
            v_new = v_new + qd_values[k] * z_unit
        omega_all[k, :] = omega_new
        v_all[k, :] = v_new
        # this link becomes the previous one for the next step
        omega_prev = omega_new
        v_prev = v_new
    return omega_all, v_all


def tip_twist(dh, joint_types, q, qd):
    # velocities of every link in its own frame
    omega_all, v_all = propagate_velocities(dh, joint_types, q, qd)
    omega_last_in_n = np.asarray(omega_all[-1], dtype=float)
    v_last_in_n = np.asarray(v_all[-1], dtype=float)
    # the rotation of frame n in the base
    T_all = fk_all(dh, joint_types, q)
    R_0n = T_all[-1][:3, :3]
    # rotate both vectors into frame 0
    v_last_in_0 = R_0n @ v_last_in_n
    omega_last_in_0 = R_0n @ omega_last_in_n
    # stack: linear velocity first, then angular velocity
    twist = np.zeros(6)
    twist[0:3] = v_last_in_0
    twist[3:6] = omega_last_in_0
    return twist
