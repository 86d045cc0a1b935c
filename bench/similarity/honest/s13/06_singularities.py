# s13: structural pattern matching (match/case), guard clauses, annotated locals, closed-form formulas
def jacobian_determinant(J):
    M: sp.Matrix = sp.Matrix(J)
    if M.rows != M.cols:
        raise ValueError(f"a determinant needs a square matrix, got {M.shape}")
    return sp.simplify(M.det())


def singular_conditions(J, q):
    d = jacobian_determinant(J)
    if d.is_zero:
        return [0]
    if not d.has(*q):
        return []
    conditions: list = []
    for factor in sp.Mul.make_args(sp.factor(d)):
        match factor:
            case sp.Pow() if factor.exp.is_positive:
                factor = factor.base
        if factor.has(*q) and factor not in conditions:
            conditions.append(factor)
    return conditions


def is_singular(J, tol=1e-9):
    A: np.ndarray = np.asarray(J, dtype=float)
    # rank counts the singular values above tol; lost rank means the smallest is below it
    return bool(np.linalg.matrix_rank(A, tol=tol) < min(A.shape))


def lost_direction(J):
    U, s, _ = np.linalg.svd(np.asarray(J, dtype=float))
    return U[:, int(np.argmin(s))] if s.size == U.shape[0] else U[:, -1]


def manipulability(J):
    A: np.ndarray = np.asarray(J, dtype=float)
    m, n = A.shape
    if m == n:
        return float(abs(np.linalg.det(A)))
    return float(np.prod(np.linalg.svd(A, compute_uv=False)))
