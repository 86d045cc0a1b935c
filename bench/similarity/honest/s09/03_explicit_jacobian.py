# s09: MATLAB habits: preallocate with np.zeros and fill by index, 1-based loop counters, np.dot for products
def jacobian_by_differentiation(x, q):
    X = sp.Matrix(x)
    n = len(q)
    J = sp.zeros(X.rows, n)
    for j in range(1, n + 1):
        J[:, j - 1] = X.diff(q[j - 1])
    return J


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = T.shape[0]
    P = np.zeros((n, 3))
    for k in range(1, n + 1):
        P[k - 1, :] = T[n - 1, 0:3, 3] - T[k - 1, 0:3, 3]
    return P


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    P = p_in_vectors(dh, joint_types, q)
    n = T.shape[0]
    Jv = np.zeros((3, n))
    Jw = np.zeros((3, n))
    for k in range(1, n + 1):
        zk = T[k - 1, 0:3, 2]
        if joint_types[k - 1] == "R":
            Jv[:, k - 1] = np.cross(zk, P[k - 1, :])
            Jw[:, k - 1] = zk
        else:
            Jv[:, k - 1] = zk
    return np.vstack((Jv, Jw))
