# s15: plain Python: floats, lists and the math module; nested helper functions for the linear algebra; returns lists
def jacobian_determinant(J):
    from itertools import permutations
    M = sp.Matrix(J)
    n = M.rows

    def sign(perm):
        # parity by counting inversions
        inversions = sum(1 for i in range(n) for j in range(i + 1, n) if perm[i] > perm[j])
        return -1 if inversions % 2 else 1

    total = 0
    for perm in permutations(range(n)):
        term = sign(perm)
        for i in range(n):
            term = term * M[i, perm[i]]
        total = total + term
    return sp.simplify(total)


def singular_conditions(J, q):
    import math
    import random
    d = jacobian_determinant(J)
    f = sp.lambdify(list(q), d, "math")
    rng = random.Random(1)
    samples = [float(f(*[rng.uniform(-math.pi, math.pi) for _ in q])) for _ in range(12)]
    if all(abs(s) < 1e-12 for s in samples):
        return [0]
    if not d.free_symbols:
        return []
    factors = []
    for f_, power in sp.factor_list(d)[1]:
        if f_.free_symbols:
            factors.append(f_)
    return factors


def is_singular(J, tol=1e-9):
    values = sorted(float(s) for s in np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False))
    return values[0] < tol


def lost_direction(J):
    U, s, Vt = np.linalg.svd(np.asarray(J, dtype=float))
    m = len(U)
    return [float(U[i][m - 1]) for i in range(m)]


def manipulability(J):
    product = 1.0
    for s in np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False):
        product *= float(s)
    return product
