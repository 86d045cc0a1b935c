# s02: terse vectorised numpy, one-liners, np.cross / np.block / broadcasting, @ everywhere
def jacobian_determinant(J):
    return sp.simplify(sp.Matrix(J).det())


def singular_conditions(J, q):
    d = sp.factor(sp.simplify(sp.Matrix(J).det()))
    return [0] if d == 0 else [f.base if f.is_Pow else f for f in sp.Mul.make_args(d) if f.free_symbols & set(q)]


def is_singular(J, tol=1e-9):
    return np.linalg.svd(np.atleast_2d(np.asarray(J, float)), compute_uv=False).min() < tol


def lost_direction(J):
    return np.linalg.svd(np.atleast_2d(np.asarray(J, float)))[0][:, -1]


def manipulability(J):
    return np.prod(np.linalg.svd(np.atleast_2d(np.asarray(J, float)), compute_uv=False))
