# s04: writes every matrix as an np.array([[...]]) literal, vectors as explicit columns
def jacobian_by_differentiation(x, q):
    x = sp.Matrix(x)
    return sp.Matrix([[sp.diff(x[i, 0], qj) for qj in q] for i in range(x.rows)])


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    xp = T[-1][:3, 3]
    return np.array([[xp[0] - Ti[0, 3], xp[1] - Ti[1, 3], xp[2] - Ti[2, 3]] for Ti in T])


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    P = p_in_vectors(dh, joint_types, q)
    cols = []
    for i, Ti in enumerate(T):
        zx, zy, zz = Ti[:3, 2]
        px, py, pz = P[i]
        if joint_types[i] == "R":
            cols.append(np.array([[zy * pz - zz * py],
                                  [zz * px - zx * pz],
                                  [zx * py - zy * px],
                                  [zx], [zy], [zz]]))
        else:
            cols.append(np.array([[zx], [zy], [zz], [0.0], [0.0], [0.0]]))
    return np.hstack(cols)
