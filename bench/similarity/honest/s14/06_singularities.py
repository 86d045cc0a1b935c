# s14: recursion and while loops: recursive helpers instead of for loops, counters, sums built up term by term
def jacobian_determinant(J):
    J = sp.Matrix(J)

    def det(M):
        # cofactor expansion down the last column
        n = M.rows
        if n == 1:
            return M[0, 0]
        total = 0
        r = 0
        while r < n:
            if M[r, n - 1] != 0:
                total += (-1) ** (r + n - 1) * M[r, n - 1] * det(M.minor_submatrix(r, n - 1))
            r += 1
        return total

    return sp.simplify(det(J))


def singular_conditions(J, q):
    d = sp.simplify(sp.expand_trig(jacobian_determinant(J)))
    if d == 0:
        return [0]
    if d.free_symbols.isdisjoint(q):
        return []
    _, factors = sp.factor_list(d)
    keep = []
    i = 0
    while i < len(factors):
        f = factors[i][0]
        if not f.free_symbols.isdisjoint(q):
            keep.append(sp.simplify(f))
        i += 1
    return keep


def is_singular(J, tol=1e-9):
    s = np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)
    i, smallest = 0, np.inf
    while i < len(s):
        smallest = min(smallest, s[i])
        i += 1
    return smallest < tol


def lost_direction(J):
    U, s, _ = np.linalg.svd(np.asarray(J, dtype=float))
    u = U[:, len(s) - 1]
    return u / np.linalg.norm(u)


def manipulability(J):
    import math
    return math.prod(np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False).tolist())
