# s16: screw-theory thinker: twists, 4x4 homogeneous matrices and 6x6 adjoint/shift matrices for every step
def jacobian_by_differentiation(x, q):
    return sp.Matrix(x).jacobian(list(q))


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    rows = []
    for T_0i in T:
        T_in = np.linalg.inv(T_0i) @ T[-1]          # ^i_nT: frame n seen from frame i
        rows.append(T_0i[:3, :3] @ T_in[:3, 3])      # its origin offset, rotated back into frame 0
    return np.array(rows)


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    p_in = p_in_vectors(dh, joint_types, q)
    J = []
    for T_0i, p, kind in zip(T, p_in, joint_types):
        z = T_0i[:3, 2]
        unit_twist = np.concatenate([np.zeros(3), z]) if kind == "R" else np.concatenate([z, np.zeros(3)])
        # move the twist's reference point from joint i's origin to frame n's origin: v' = v - hat(p) w
        shift = np.eye(6)
        shift[:3, 3:] = -np.cross(np.eye(3), p)
        J.append(shift @ unit_twist)
    return np.array(J).T
