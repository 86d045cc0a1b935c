# s01: long explicit element-by-element code, many named intermediate variables, a comment on every step
def jacobian_determinant(J):
    # work on a copy so the caller's matrix stays as it was
    J_copy = sp.Matrix(J).copy()
    # the determinant by the Berkowitz algorithm (no divisions)
    raw_determinant = J_copy.det(method="berkowitz")
    # bring it to a short form
    short_determinant = sp.simplify(raw_determinant)
    return short_determinant


def singular_conditions(J, q):
    joint_symbols = set(q)
    determinant = sp.simplify(sp.Matrix(J).det())
    # identically zero: every configuration is singular
    if determinant == 0:
        return [0]
    # split the determinant into its factors
    constant, factor_pairs = sp.factor_list(determinant)
    conditions = []
    for factor, power in factor_pairs:
        # a factor with a joint symbol in it is one singular set; constants do not matter
        symbols_in_factor = factor.free_symbols
        if symbols_in_factor & joint_symbols:
            conditions.append(factor)
    return conditions


def is_singular(J, tol=1e-9):
    J_mat = np.array(J, dtype=float)
    if J_mat.ndim == 1:
        J_mat = J_mat.reshape(1, -1)
    # singular values, largest first
    singular_values = np.linalg.svd(J_mat, compute_uv=False)
    smallest = singular_values[-1]
    below = smallest < tol
    return bool(below)


def lost_direction(J):
    J_mat = np.array(J, dtype=float)
    if J_mat.ndim == 1:
        J_mat = J_mat.reshape(1, -1)
    # the full SVD: U is m x m
    U, singular_values, Vt = np.linalg.svd(J_mat)
    # the last column of U belongs to the smallest singular value
    u_lost = U[:, -1]
    length = np.linalg.norm(u_lost)
    u_unit = u_lost / length
    return u_unit


def manipulability(J):
    J_mat = np.array(J, dtype=float)
    if J_mat.ndim == 1:
        J_mat = J_mat.reshape(1, -1)
    singular_values = np.linalg.svd(J_mat, compute_uv=False)
    # multiply the m singular values one after the other
    product = 1.0
    for sigma in singular_values:
        product = product * sigma
    return float(product)
