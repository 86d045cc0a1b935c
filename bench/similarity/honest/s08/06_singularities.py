# s08: builds small helper closures (hat, vee, cross, rotate, ...) inside every function and composes them
def jacobian_determinant(J):
    M = sp.Matrix(J)

    def zeros_in(A, row):
        return sum(1 for entry in A.row(row) if entry == 0)

    def expand(A):
        # cofactor expansion along the row with the most zeros
        if A.rows == 1:
            return A[0, 0]
        r = max(range(A.rows), key=lambda i: zeros_in(A, i))
        return sum((-1) ** (r + c) * A[r, c] * expand(A.minor_submatrix(r, c))
                   for c in range(A.cols) if A[r, c] != 0)

    return sp.simplify(expand(M)) if M.rows else sp.Integer(1)


def singular_conditions(J, q):
    joints = set(q)

    def depends(f):
        return bool(f.free_symbols & joints)

    def pieces(expr):
        if expr.is_Mul:
            return [p for arg in expr.args for p in pieces(arg)]
        if expr.is_Pow and expr.exp.is_positive:
            return pieces(expr.base)
        return [expr]

    det = sp.simplify(sp.Matrix(J).det())
    if det == 0:
        return [0]
    found = []
    for f in pieces(sp.factor(det)):
        if depends(f) and f not in found:
            found.append(f)
    return found


def is_singular(J, tol=1e-9):
    def smallest_singular_value(A):
        return np.linalg.svd(np.atleast_2d(np.asarray(A, dtype=float)), compute_uv=False)[-1]

    return bool(smallest_singular_value(J) < tol)


def lost_direction(J):
    A = np.atleast_2d(np.asarray(J, dtype=float))

    def unit(x):
        return x / np.linalg.norm(x)

    U, s, _ = np.linalg.svd(A, full_matrices=True)
    return unit(U[:, int(np.argmin(s))])


def manipulability(J):
    import math

    def singular_values(A):
        return np.linalg.svd(np.atleast_2d(np.asarray(A, dtype=float)), compute_uv=False)

    return math.prod(float(s) for s in singular_values(J))
