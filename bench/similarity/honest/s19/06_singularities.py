# s19: geometer: Rodrigues rotations, cross products and volumes (Gram-Schmidt, cofactor inverses), comments that draw the picture
def jacobian_determinant(J):
    return sp.factor(sp.trigsimp(sp.Matrix(J).det()))


def singular_conditions(J, q):
    d = sp.trigsimp(jacobian_determinant(J))
    if d.equals(0):
        return [0]
    if d.is_constant(*q):
        return []
    _, parts = sp.factor_list(sp.factor(d))
    return [part for part, _ in parts if not part.is_constant(*q)]


def is_singular(J, tol=1e-9):
    sigma = np.linalg.svd(np.asarray(J, dtype=float))[1]
    return bool(sigma[-1] < tol)


def lost_direction(J):
    U = np.linalg.svd(np.asarray(J, dtype=float), full_matrices=True)[0]
    # the last left singular vector: the task-space arrow no joint motion has a component along
    return U[:, U.shape[1] - 1]


def manipulability(J):
    # the volume spanned by J's rows: Gram-Schmidt, multiplying the heights as we go
    rows = [np.array(r, dtype=float) for r in np.asarray(J, dtype=float)]
    basis, volume = [], 1.0
    for r in rows:
        for b in basis:
            r = r - (r @ b) * b
        for b in basis:                      # a second pass keeps it orthogonal in floating point
            r = r - (r @ b) * b
        height = np.linalg.norm(r)
        volume *= height
        if height > 0:
            basis.append(r / height)
    return float(volume)
