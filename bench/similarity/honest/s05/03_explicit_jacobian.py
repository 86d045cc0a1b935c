# s05: math-textbook style, single-letter names as on the blackboard, the Levi-Civita symbol where it fits
def jacobian_by_differentiation(x, q):
    # J_ij = d x_i / d q_j
    return sp.Matrix([[sp.Derivative(f, t).doit() for t in q] for f in sp.Matrix(x)])


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    p = T[:, :3, 3]
    return np.subtract(p[-1], p)


def basic_jacobian(dh, joint_types, q):
    # column i is the tip's twist [v; w] in frame 0 when joint i alone moves at unit rate,
    # found by the outward recursion w' = R^T w + e z,  v' = R^T (v + w x P) + (1 - e) z
    A = np.asarray(dh, dtype=float).reshape(-1, 4)
    x = np.asarray(q, dtype=float).ravel()
    n = len(A)
    R0 = fk_all(dh, joint_types, q)[-1][:3, :3]
    z = np.array([0.0, 0.0, 1.0])
    J = np.zeros((6, n))
    for c in range(n):
        w, v = np.zeros(3), np.zeros(3)
        for i in range(n):
            a, b, d, t = A[i]
            e = joint_types[i] == "R"
            T = dh_transform(a, b, d + (0 if e else x[i]), t + (x[i] if e else 0))
            R, P = T[:3, :3], T[:3, 3]
            k = 1.0 if i == c else 0.0
            w, v = R.T @ w + e * k * z, R.T @ (v + np.cross(w, P)) + (not e) * k * z
        J[:3, c], J[3:, c] = R0 @ v, R0 @ w
    return J
