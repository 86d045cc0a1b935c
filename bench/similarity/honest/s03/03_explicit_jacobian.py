# s03: loves plain Python loops and lists, converts to an array only at the end
def jacobian_by_differentiation(x, q):
    rows = []
    for expr in list(x):
        rows.append([sp.diff(expr, s) for s in q])
    return sp.Matrix(rows) if rows else sp.zeros(0, len(q))


def p_in_vectors(dh, joint_types, q):
    frames = fk_all(dh, joint_types, q)
    tip = [frames[-1][r][3] for r in range(3)]
    result = []
    for T in frames:
        result.append([tip[r] - T[r][3] for r in range(3)])
    return np.array(result)


def basic_jacobian(dh, joint_types, q):
    frames = fk_all(dh, joint_types, q)
    arms = p_in_vectors(dh, joint_types, q)
    columns = []
    for i, T in enumerate(frames):
        z = [T[r][2] for r in range(3)]
        p = list(arms[i])
        if joint_types[i] == "R":
            lin = [z[1] * p[2] - z[2] * p[1], z[2] * p[0] - z[0] * p[2], z[0] * p[1] - z[1] * p[0]]
            columns.append(lin + z)
        else:
            columns.append(z + [0.0, 0.0, 0.0])
    return np.array(columns, dtype=float).T
