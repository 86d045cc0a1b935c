# s19: geometer: Rodrigues rotations, cross products and volumes (Gram-Schmidt, cofactor inverses), comments that draw the picture
def jacobian_by_differentiation(x, q):
    x = sp.Matrix(x)
    return sp.Matrix.hstack(*[x.diff(var) for var in q])


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    origins = T[:, :3, 3]
    return origins[-1] - origins            # from each joint's origin to the last frame's origin


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    levers = p_in_vectors(dh, joint_types, q)
    columns = []
    for i, kind in enumerate(joint_types):
        axis = T[i][:3, 2]
        if kind == "R":
            # the tip swings on a circle about the joint axis: tangent = axis x lever
            columns.append(np.concatenate([np.cross(axis, levers[i]), axis]))
        else:
            # the tip slides along the axis, nothing turns
            columns.append(np.concatenate([axis, [0.0, 0.0, 0.0]]))
    return np.stack(columns, axis=1)
