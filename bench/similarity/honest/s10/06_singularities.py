# s10: functional style: comprehensions, map/zip/reduce, np.stack, and the .dot method instead of @
def jacobian_determinant(J):
    from itertools import permutations
    from math import prod

    n = J.shape[0]

    def sign(perm):
        return (-1) ** sum(1 for i in range(n) for j in range(i + 1, n) if perm[i] > perm[j])

    # Leibniz: the sum over all permutations of signed products of one entry per row
    terms = (sign(p) * prod((J[i, p[i]] for i in range(n)), start=sp.Integer(1)) for p in permutations(range(n)))
    return sp.simplify(sum(terms, sp.Integer(0)))


def singular_conditions(J, q):
    det = sp.simplify(sp.Matrix(J).det(method="berkowitz"))
    if det.equals(0):
        return [0]
    _, factors = sp.factor_list(det)
    return sorted((f for f, k in factors if k > 0 and any(map(f.has, q))), key=sp.default_sort_key)


def is_singular(J, tol=1e-9):
    return bool(min(np.linalg.svd(np.atleast_2d(np.asarray(J, dtype=float)))[1]) < tol)


def lost_direction(J):
    U = np.linalg.svd(np.atleast_2d(np.asarray(J, dtype=float)))[0]
    return U.T[-1]


def manipulability(J):
    from functools import reduce
    from operator import mul

    return reduce(mul, np.linalg.svd(np.atleast_2d(np.asarray(J, dtype=float)), compute_uv=False).tolist(), 1.0)
