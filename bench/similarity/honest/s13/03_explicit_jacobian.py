# s13: structural pattern matching (match/case), guard clauses, annotated locals, closed-form formulas
def jacobian_by_differentiation(x, q):
    column: sp.Matrix = sp.Matrix(x)
    if column.cols != 1:
        column = column.reshape(len(column), 1)
    return column.jacobian(sp.Matrix(list(q)))


def p_in_vectors(dh, joint_types, q):
    frames: np.ndarray = fk_all(dh, joint_types, q)
    tip: np.ndarray = frames[-1][:3, 3]
    return np.array([tip - frame[:3, 3] for frame in frames])


def basic_jacobian(dh, joint_types, q):
    frames: np.ndarray = fk_all(dh, joint_types, q)
    p_in: np.ndarray = p_in_vectors(dh, joint_types, q)
    J: np.ndarray = np.zeros((6, len(frames)))
    for i, kind in enumerate(joint_types):
        z = frames[i][:3, 2]
        match kind:
            case "R":
                J[:3, i] = np.cross(z, p_in[i])
                J[3:, i] = z
            case "P":
                J[:3, i] = z
            case _:
                raise ValueError(f"joint {i + 1}: type {kind!r} is neither 'R' nor 'P'")
    return J
