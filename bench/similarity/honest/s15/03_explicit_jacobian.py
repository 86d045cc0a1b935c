# s15: plain Python: floats, lists and the math module; nested helper functions for the linear algebra; returns lists
def jacobian_by_differentiation(x, q):
    rows = []
    for r in range(len(x)):
        row = []
        for var in q:
            row.append(x[r].diff(var))
        rows.append(row)
    return sp.Matrix(rows)


def p_in_vectors(dh, joint_types, q):
    frames = fk_all(dh, joint_types, q).tolist()
    tip = [frames[-1][k][3] for k in range(3)]
    return [[tip[k] - frame[k][3] for k in range(3)] for frame in frames]


def basic_jacobian(dh, joint_types, q):
    frames = fk_all(dh, joint_types, q).tolist()
    p_in = p_in_vectors(dh, joint_types, q)
    columns = []
    for frame, p, kind in zip(frames, p_in, joint_types):
        z = [frame[0][2], frame[1][2], frame[2][2]]
        if kind == "R":
            lin = [z[1] * p[2] - z[2] * p[1], z[2] * p[0] - z[0] * p[2], z[0] * p[1] - z[1] * p[0]]
            columns.append(lin + z)
        else:
            columns.append(z + [0.0, 0.0, 0.0])
    return [[col[r] for col in columns] for r in range(6)]
