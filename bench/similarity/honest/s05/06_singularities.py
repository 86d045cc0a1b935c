# s05: math-textbook style, single-letter names as on the blackboard, the Levi-Civita symbol where it fits
def jacobian_determinant(J):
    # Laplace expansion down the first column: det J = sum_i J_i1 C_i1
    A = sp.Matrix(J)
    D = sum((A[i, 0] * A.cofactor(i, 0) for i in range(A.rows)), sp.Integer(0))
    return sp.trigsimp(sp.expand(D))


def singular_conditions(J, q):
    D = sp.simplify(sp.Matrix(J).det())
    if D.is_zero:
        return [0]
    c, F = sp.factor_list(D)
    return [f for f, k in F if f.has(*q)]


def is_singular(J, tol=1e-9):
    A = np.atleast_2d(np.asarray(J, dtype=float))
    return np.linalg.norm(A, -2) < tol


def lost_direction(J):
    A = np.atleast_2d(np.asarray(J, dtype=float))
    m = A.shape[0]
    U, S, V = np.linalg.svd(A)
    return U[:, m - 1]


def manipulability(J):
    A = np.atleast_2d(np.asarray(J, dtype=float))
    m, n = A.shape
    if m == n:
        return abs(np.linalg.det(A))
    return np.prod(np.linalg.svd(A, compute_uv=False))
