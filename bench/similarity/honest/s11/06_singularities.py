# s11: functional style: comprehensions, map/zip, functools.reduce and small lambdas, no explicit index loops
def jacobian_determinant(J):
    # Laplace expansion along the first row, written as a recursive sum
    expand = lambda M: M[0, 0] if M.rows == 1 else sum(
        (-1) ** j * M[0, j] * expand(M.minor_submatrix(0, j)) for j in range(M.cols))
    return sp.simplify(expand(sp.Matrix(J)))


def singular_conditions(J, q):
    joints = set(q)
    d = sp.simplify(jacobian_determinant(J))
    if d == 0:
        return [0]
    _, factors = sp.factor_list(sp.factor(d))
    return [f for f, _ in factors if f.free_symbols & joints]


def is_singular(J, tol=1e-9):
    return bool(min(np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)) < tol)


def lost_direction(J):
    # left singular vectors of J are the right singular vectors of J^T
    _, _, Vt = np.linalg.svd(np.asarray(J, dtype=float).T)
    return Vt[-1]


def manipulability(J):
    from functools import reduce
    return float(reduce(lambda a, b: a * b, np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False), 1.0))
