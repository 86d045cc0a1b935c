# s17: linear-algebra person: np.dot, np.linalg.solve/lstsq instead of inverses and transposes, QR and eigh, Kronecker products
def jacobian_by_differentiation(x, q):
    x = sp.Matrix(x)
    q = list(q)
    return sp.Matrix(len(x), len(q), lambda i, j: sp.diff(x[i], q[j]))


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    return np.subtract(T[-1, :3, 3], T[:, :3, 3])


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    P = p_in_vectors(dh, joint_types, q)
    n = len(joint_types)
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i, :3, 2]
        if joint_types[i] == "P":
            J[:3, i] = z
            continue
        Z = np.zeros((3, 3))
        Z[[2, 0, 1], [1, 2, 0]] = z
        J[:3, i] = np.dot(Z - Z.T, P[i])
        J[3:, i] = z
    return J
