# s17: linear-algebra person: np.dot, np.linalg.solve/lstsq instead of inverses and transposes, QR and eigh, Kronecker products
def jacobian_determinant(J):
    return sp.simplify(sp.Matrix(J).det(method="domain-ge"))


def singular_conditions(J, q):
    d = sp.simplify(jacobian_determinant(J))
    if d == 0:
        return [0]
    coeff, rest = sp.factor(d).as_coeff_Mul()
    if not rest.free_symbols & set(q):
        return []
    return [f for f, _ in sp.factor_list(rest)[1] if f.free_symbols & set(q)]


def is_singular(J, tol=1e-9):
    # the matrix 2-norm of order -2 is the smallest singular value
    return bool(np.linalg.norm(np.asarray(J, dtype=float), -2) < tol)


def lost_direction(J):
    A = np.asarray(J, dtype=float)
    # J J^T u = sigma^2 u: the eigenvector of the smallest eigenvalue (eigh sorts them ascending)
    values, vectors = np.linalg.eigh(np.dot(A, A.T))
    u = vectors[:, 0]
    return u / np.linalg.norm(u)


def manipulability(J):
    # J^T = Q R  =>  det(J J^T) = det(R^T R) = prod(diag R)^2
    _, R = np.linalg.qr(np.asarray(J, dtype=float).T)
    return float(abs(np.prod(np.diag(R))))
