# s01: long explicit element-by-element code, many named intermediate variables, a comment on every step
def jacobian_by_differentiation(x, q):
    # the joint symbols, in the order given
    joint_symbols = list(q)
    number_of_rows = x.shape[0]
    number_of_columns = len(joint_symbols)
    # start from a zero matrix and fill every partial derivative
    J = sp.zeros(number_of_rows, number_of_columns)
    for row in range(number_of_rows):
        expression = x[row, 0]
        for col in range(number_of_columns):
            partial = sp.diff(expression, joint_symbols[col])
            J[row, col] = partial
    return J


def p_in_vectors(dh, joint_types, q):
    # poses of every frame in the base
    T_all = fk_all(dh, joint_types, q)
    number_of_joints = T_all.shape[0]
    # the point of interest: the origin of frame n
    x_p = T_all[number_of_joints - 1][:3, 3]
    p_in = np.zeros((number_of_joints, 3))
    for i in range(number_of_joints):
        # origin of frame i+1 (joint i+1), in frame 0
        p_0i = T_all[i][:3, 3]
        # vector from the joint's origin to the tip
        p_in[i, :] = x_p - p_0i
    return p_in


def basic_jacobian(dh, joint_types, q):
    # poses and lever arms
    T_all = fk_all(dh, joint_types, q)
    lever_arms = p_in_vectors(dh, joint_types, q)
    number_of_joints = T_all.shape[0]
    J = np.zeros((6, number_of_joints))
    for i in range(number_of_joints):
        # the joint axis: third column of frame i's rotation
        z_x = T_all[i][0, 2]
        z_y = T_all[i][1, 2]
        z_z = T_all[i][2, 2]
        p_x = lever_arms[i, 0]
        p_y = lever_arms[i, 1]
        p_z = lever_arms[i, 2]
        if joint_types[i] == "R":
            # linear part: z x p_in, written out
            J[0, i] = z_y * p_z - z_z * p_y
            J[1, i] = z_z * p_x - z_x * p_z
            J[2, i] = z_x * p_y - z_y * p_x
            # angular part: the axis itself
            J[3, i] = z_x
            J[4, i] = z_y
            J[5, i] = z_z
        else:
            # prismatic: slides along z, no rotation
            J[0, i] = z_x
            J[1, i] = z_y
            J[2, i] = z_z
    return J
