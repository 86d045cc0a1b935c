# s12: tensor person: Levi-Civita symbol and np.einsum for every product, np.kron for blocks
def jacobian_determinant(J):
    return sp.trigsimp(sp.Matrix(J).det(method="berkowitz"))


def singular_conditions(J, q):
    # judge "zero everywhere" and "constant" numerically as well as symbolically
    d = sp.simplify(jacobian_determinant(J))
    f = sp.lambdify(list(q), d, "numpy")
    rng = np.random.default_rng(0)
    values = np.array([complex(f(*rng.uniform(-np.pi, np.pi, len(q)))) for _ in range(20)])
    if np.allclose(values, 0.0, atol=1e-12) and d.equals(0) is not False:
        return [0]
    if not (d.free_symbols & set(q)):
        return []
    return [d]


def is_singular(J, tol=1e-9):
    s = np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)
    return bool(s[-1] < tol)


def lost_direction(J):
    U = np.linalg.svd(np.asarray(J, dtype=float))[0]
    # U applied to the last unit vector picks its last column, the weakest output direction
    return np.einsum("ij,j->i", U, np.eye(U.shape[0])[-1])


def manipulability(J):
    return float(np.prod(np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)))
