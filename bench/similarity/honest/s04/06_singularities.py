# s04: writes every matrix as an np.array([[...]]) literal, vectors as explicit columns
def jacobian_determinant(J):
    M = sp.Matrix(J)
    if M.shape == (2, 2):
        (a, b), (c, d) = M.tolist()
        return sp.simplify(a * d - b * c)
    if M.shape == (3, 3):
        # the rule of Sarrus
        (a, b, c), (d, e, f), (g, h, k) = M.tolist()
        return sp.simplify(a * e * k + b * f * g + c * d * h - c * e * g - b * d * k - a * f * h)
    return sp.simplify(M.det(method="bareiss"))


def singular_conditions(J, q):
    d = sp.simplify(sp.Matrix(J).det())
    if d.equals(0):
        return [0]
    _, factors = sp.factor_list(sp.factor(d))
    return [f for f, _ in factors if not f.free_symbols.isdisjoint(q)]


def is_singular(J, tol=1e-9):
    A = np.array(np.asarray(J, dtype=float), ndmin=2)
    return bool(np.linalg.matrix_rank(A, tol=tol) < min(A.shape))


def lost_direction(J):
    A = np.array(np.asarray(J, dtype=float), ndmin=2)
    U, s, _ = np.linalg.svd(A)
    return U[:, np.argmin(s)]


def manipulability(J):
    A = np.array(np.asarray(J, dtype=float), ndmin=2)
    # J^T = Q R  gives  det(J J^T) = det(R)^2, and R is triangular
    R = np.linalg.qr(A.T)[1]
    return float(np.abs(np.diag(R)).prod())
