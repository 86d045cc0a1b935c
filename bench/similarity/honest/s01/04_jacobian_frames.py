# s01: long explicit element-by-element code, many named intermediate variables, a comment on every step
def change_jacobian_frame(J_b, R_ab):
    # float copies of the inputs
    J_in_b = np.array(J_b, dtype=float).reshape(6, -1)
    rotation_ab = np.array(R_ab, dtype=float).reshape(3, 3)
    # split into the linear and the angular rows
    linear_rows_b = J_in_b[0:3, :]
    angular_rows_b = J_in_b[3:6, :]
    # rotate each half separately (that is what the block diagonal does)
    linear_rows_a = rotation_ab @ linear_rows_b
    angular_rows_a = rotation_ab @ angular_rows_b
    # put the halves back together
    J_in_a = np.zeros_like(J_in_b)
    J_in_a[0:3, :] = linear_rows_a
    J_in_a[3:6, :] = angular_rows_a
    return J_in_a


def skew_in_frame(R_ab, S_b):
    # float copies of the inputs
    rotation_ab = np.array(R_ab, dtype=float).reshape(3, 3)
    operator_b = np.array(S_b, dtype=float).reshape(3, 3)
    # step 1 and 2: apply the operator to vectors brought into b
    right_product = operator_b @ rotation_ab.T
    # step 3: bring the result back into a
    operator_a = rotation_ab @ right_product
    return operator_a


def end_effector_jacobian(J_n, p_ne):
    # float copies of the inputs
    J_origin = np.array(J_n, dtype=float).reshape(6, -1)
    offset = np.array(p_ne, dtype=float).reshape(3)
    number_of_columns = J_origin.shape[1]
    J_point = np.zeros_like(J_origin)
    for col in range(number_of_columns):
        v_col = J_origin[0:3, col]
        w_col = J_origin[3:6, col]
        # extra velocity of the offset point: omega x p_ne, component by component
        extra_x = w_col[1] * offset[2] - w_col[2] * offset[1]
        extra_y = w_col[2] * offset[0] - w_col[0] * offset[2]
        extra_z = w_col[0] * offset[1] - w_col[1] * offset[0]
        J_point[0, col] = v_col[0] + extra_x
        J_point[1, col] = v_col[1] + extra_y
        J_point[2, col] = v_col[2] + extra_z
        # the angular rows do not change
        J_point[3:6, col] = w_col
    return J_point


def tool_jacobian(dh, joint_types, q, p_tool):
    # poses of every frame in the base
    T_all = fk_all(dh, joint_types, q)
    number_of_joints = T_all.shape[0]
    tool_in_n = np.array(p_tool, dtype=float).reshape(3)
    # where the tool point is, in frame 0
    R_0n = T_all[-1][:3, :3]
    p_0n = T_all[-1][:3, 3]
    tool_point = p_0n + R_0n @ tool_in_n
    # build the Jacobian of the tool point directly, with lever arms to the tool point
    J_tool = np.zeros((6, number_of_joints))
    for i in range(number_of_joints):
        z_axis = T_all[i][:3, 2]
        joint_origin = T_all[i][:3, 3]
        lever = tool_point - joint_origin
        if joint_types[i] == "R":
            linear_part = np.cross(z_axis, lever)
            angular_part = z_axis
        else:
            linear_part = z_axis
            angular_part = np.zeros(3)
        J_tool[0:3, i] = linear_part
        J_tool[3:6, i] = angular_part
    return J_tool
