# s06: defensive programmer: np.asarray with dtype, shape checks, asserts and ValueErrors before any maths
def jacobian_determinant(J):
    if not isinstance(J, sp.MatrixBase):
        raise TypeError(f"J must be a SymPy Matrix, got {type(J).__name__}")
    if J.rows != J.cols:
        raise ValueError(f"only a square matrix has a determinant, got {J.shape}")
    return sp.simplify(J.copy().det())


def singular_conditions(J, q):
    if not isinstance(J, sp.MatrixBase) or J.rows != J.cols:
        raise ValueError("J must be a square SymPy Matrix")
    joints = set(q)
    det = sp.simplify(J.copy().det())
    if det == 0:
        return [0]
    _, factors = sp.factor_list(det)
    conditions = []
    for f, _power in factors:
        if f.free_symbols & joints and f not in conditions:
            conditions.append(f)
    return conditions


def is_singular(J, tol=1e-9):
    J = np.asarray(J, dtype=np.float64)
    if J.ndim != 2:
        J = np.atleast_2d(J)
    if not np.all(np.isfinite(J)):
        raise ValueError("J holds a NaN or an infinity")
    if tol < 0:
        raise ValueError("tol must not be negative")
    sigma = np.linalg.svd(J, compute_uv=False)
    return bool(sigma[-1] < tol)


def lost_direction(J):
    J = np.atleast_2d(np.asarray(J, dtype=np.float64))
    m, n = J.shape
    if m > n:
        raise ValueError(f"lost_direction needs m <= n, got a {m}x{n} Jacobian")
    U, _sigma, _Vt = np.linalg.svd(J)
    u = U[:, -1]
    u = u / np.linalg.norm(u)
    assert u.shape == (m,)
    return u


def manipulability(J):
    J = np.atleast_2d(np.asarray(J, dtype=np.float64))
    m, n = J.shape
    if m > n:
        raise ValueError(f"manipulability needs m <= n, got a {m}x{n} Jacobian")
    sigma = np.linalg.svd(J, compute_uv=False)
    w = float(np.prod(sigma))
    assert np.isfinite(w) and w >= 0.0
    return w
