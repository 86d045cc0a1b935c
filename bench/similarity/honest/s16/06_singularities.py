# s16: screw-theory thinker: twists, 4x4 homogeneous matrices and 6x6 adjoint/shift matrices for every step
def jacobian_determinant(J):
    return sp.trigsimp(sp.Matrix(J).det(method="bareiss"))


def singular_conditions(J, q):
    d = sp.simplify(jacobian_determinant(J))
    if d.equals(0):
        return [0]
    if not d.has(*q):
        return []
    found = []
    for factor in sp.factor(d).as_ordered_factors():
        base = factor.base if factor.is_Pow else factor
        if base.has(*q):
            found.append(base)
    return found


def is_singular(J, tol=1e-9):
    sigma = np.linalg.svd(np.asarray(J, dtype=float).T, compute_uv=False)
    return bool(sigma.min() < tol)


def lost_direction(J):
    A = np.asarray(J, dtype=float)
    U, s, _ = np.linalg.svd(A, full_matrices=True)
    return U[:, np.argsort(s)[0]]


def manipulability(J):
    return float(np.prod(np.linalg.svd(np.asarray(J, dtype=float).T, compute_uv=False)))
