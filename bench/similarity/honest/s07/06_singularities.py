# s07: reaches for SymPy whenever it can (symbolic matrices, .cross, lambdify), converts back to floats at the end
def jacobian_determinant(J):
    return sp.trigsimp(sp.simplify(sp.Matrix(J).det(method="berkowitz")))


def singular_conditions(J, q):
    det = sp.trigsimp(sp.simplify(sp.Matrix(J).det()))
    if det.equals(0):
        return [0]
    coefficient, factors = sp.factor_list(sp.factor(det))
    return [sp.simplify(f) for f, _ in factors if f.free_symbols.intersection(q)]


def is_singular(J, tol=1e-9):
    A = np.array(sp.Matrix(np.atleast_2d(np.asarray(J, dtype=float)).tolist()).tolist(), dtype=float)
    return bool(np.linalg.svd(A, compute_uv=False).min() < tol)


def lost_direction(J):
    A = np.array(sp.Matrix(np.atleast_2d(np.asarray(J, dtype=float)).tolist()).tolist(), dtype=float)
    U, s, Vt = np.linalg.svd(A)
    u = sp.Matrix(U[:, -1].tolist())
    return np.array(u.normalized().T.tolist()[0], dtype=float)


def manipulability(J):
    A = np.atleast_2d(np.asarray(J, dtype=float))
    return float(sp.prod(np.linalg.svd(A, compute_uv=False).tolist()))
