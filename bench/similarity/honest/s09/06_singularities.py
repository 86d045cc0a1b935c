# s09: MATLAB habits: preallocate with np.zeros and fill by index, 1-based loop counters, np.dot for products
def jacobian_determinant(J):
    d = sp.det(sp.Matrix(J))
    return sp.simplify(sp.trigsimp(d))


def singular_conditions(J, q):
    d = sp.simplify(sp.det(sp.Matrix(J)))
    if d == 0:
        return [0]
    c, f = sp.factor_list(d)
    out = []
    for k in range(1, len(f) + 1):
        fk = f[k - 1][0]
        keep = False
        for j in range(1, len(q) + 1):
            if fk.has(q[j - 1]):
                keep = True
        if keep:
            out.append(fk)
    return out


def is_singular(J, tol=1e-9):
    A = np.array(J, dtype=float, ndmin=2)
    s = np.linalg.svd(np.transpose(A), compute_uv=False)
    return bool(s[len(s) - 1] < tol)


def lost_direction(J):
    A = np.array(J, dtype=float, ndmin=2)
    m = A.shape[0]
    U, S, Vt = np.linalg.svd(A)
    u = U[:, m - 1]
    return u / np.linalg.norm(u)


def manipulability(J):
    A = np.array(J, dtype=float, ndmin=2)
    s = np.linalg.svd(A, compute_uv=False)
    w = 1.0
    for k in range(1, len(s) + 1):
        w = w * s[k - 1]
    return w
