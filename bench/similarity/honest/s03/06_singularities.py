# s03: loves plain Python loops and lists, converts to an array only at the end
def jacobian_determinant(J):
    rows = [[J[i, j] for j in range(J.shape[1])] for i in range(J.shape[0])]

    def laplace(m):
        # expansion along the first row, on nested lists
        if len(m) == 1:
            return m[0][0]
        total = 0
        for j, entry in enumerate(m[0]):
            if entry == 0:
                continue
            minor = [row[:j] + row[j + 1:] for row in m[1:]]
            total += (-1) ** j * entry * laplace(minor)
        return total

    return sp.simplify(sp.expand(laplace(rows))) if rows else sp.Integer(1)


def singular_conditions(J, q):
    d = sp.trigsimp(sp.simplify(J.det()))
    if d == 0:
        return [0]
    conditions = []
    for factor, _power in sp.factor_list(d)[1]:
        if any(s in factor.free_symbols for s in q):
            conditions.append(factor)
    return conditions


def is_singular(J, tol=1e-9):
    values = list(np.linalg.svd(np.array(J, dtype=float, ndmin=2), compute_uv=False))
    smallest = values[0]
    for s in values:
        if s < smallest:
            smallest = s
    return bool(smallest < tol)


def lost_direction(J):
    A = np.array(J, dtype=float, ndmin=2)
    # J^T u = 0: u is the right singular vector of J^T for its smallest singular value
    _, _, Vt = np.linalg.svd(A.T)
    u = list(Vt[-1])
    length = sum(x * x for x in u) ** 0.5
    return np.array([x / length for x in u])


def manipulability(J):
    A = np.array(J, dtype=float, ndmin=2)
    # J^T = Q R, so det(J J^T) = det(R^T R) = prod(diag R)^2
    R = np.linalg.qr(A.T, mode="r")
    w = 1.0
    for i in range(A.shape[0]):
        w *= abs(R[i][i])
    return w
