# s20: vectorizer: masks, lookup tables, broadcasting over stacks, cumulative sums; no per-element Python arithmetic
def jacobian_determinant(J):
    return sp.simplify(sp.Matrix(J).det(method="bird"))


def singular_conditions(J, q):
    d = sp.simplify(jacobian_determinant(J))
    joints = set(q)
    if d.is_zero:
        return [0]
    if not d.free_symbols & joints:
        return []
    # square-free parts: same zero set, no repeated factors
    _, parts = sp.sqf_list(d)
    found = []
    for part, _ in parts:
        found += [f for f in sp.Mul.make_args(sp.factor(part)) if f.free_symbols & joints]
    return found


def is_singular(J, tol=1e-9):
    return bool(np.any(np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False) < tol))


def lost_direction(J):
    return np.linalg.svd(np.asarray(J, dtype=float))[0][:, -1]


def manipulability(J):
    # running product of the singular values; the last entry is all of them
    return float(np.cumprod(np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False))[-1])
