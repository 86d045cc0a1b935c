"""Right answers to notebook 06 (determinants, singular sets, rank, lost directions, manipulability),
four styles a task, as four students who never saw each other's code would write them."""

import numpy as np
import sympy as sp


# --- jacobian_determinant --------------------------------------------------------------------


def jacobian_determinant__simplify_det(J):
    raw = sp.Matrix(J).det()
    return sp.simplify(raw)


def jacobian_determinant__laplace_cofactors(J):
    M = sp.Matrix(J)

    def expand(A):
        # cofactor expansion along the first row
        if A.rows == 1:
            return A[0, 0]
        total = 0
        for col in range(A.cols):
            if A[0, col] == 0:
                continue
            minor = A.copy()
            minor.row_del(0)
            minor.col_del(col)
            total += (-1) ** col * A[0, col] * expand(minor)
        return total

    return sp.factor(sp.trigsimp(expand(M)))


def jacobian_determinant__leibniz_permutations(J):
    import itertools
    J = sp.Matrix(J)
    n = J.shape[0]
    det = sp.Integer(0)
    for perm in itertools.permutations(range(n)):
        # sign of the permutation from its number of inversions
        inversions = sum(1 for i in range(n) for j in range(i + 1, n) if perm[i] > perm[j])
        term = sp.Mul(*[J[row, perm[row]] for row in range(n)])
        det += term if inversions % 2 == 0 else -term
    return sp.factor(sp.fu(det))


def jacobian_determinant__lu_pivots(J):
    # det = (sign of the row swaps) * product of U's pivots
    L, U, swaps = sp.Matrix(J).LUdecomposition()
    product = 1
    for i in range(U.rows):
        product *= U[i, i]
    det = (-1) ** len(swaps) * product
    return sp.factor(sp.trigsimp(sp.cancel(det)))


# --- singular_conditions ---------------------------------------------------------------------


def singular_conditions__factor_list_filter(J, q):
    det = sp.simplify(J.det())
    if det == 0:
        return [sp.Integer(0)]  # singular everywhere
    _, factors = sp.factor_list(det)
    joints = set(q)
    return [f for f, _power in factors if f.free_symbols & joints]


def singular_conditions__make_args_loop(J, q):
    d = sp.factor(jacobian_determinant(J))
    if d.is_zero:
        return [sp.S.Zero]
    conditions = []
    for piece in sp.Mul.make_args(d):
        if piece.is_Pow:
            piece = piece.base  # sin(q2)**2 vanishes where sin(q2) does
        if not any(piece.has(s) for s in q):
            continue  # link lengths, signs: never zero
        if piece not in conditions and -piece not in conditions:
            conditions.append(piece)
    return conditions


def singular_conditions__expand_then_trigsimp(J, q):
    # expand sines and cosines of sums, factor the polynomial, then tidy every factor up
    polynomial = sp.factor(sp.expand_trig(J.det()))
    _, dependent = polynomial.as_independent(*q, as_Add=False)
    everywhere = polynomial.is_zero
    found = []
    for factor in dependent.as_ordered_factors():
        tidy = sp.trigsimp(factor.as_base_exp()[0])
        if tidy.is_zero:
            everywhere = True
        elif not tidy.is_number:      # sin(q1)**2 + cos(q1)**2 tidies up to 1: no condition
            found.append(tidy)
    return [sp.S(0)] if everywhere else found


def singular_conditions__recursive_peel(J, q):
    det = sp.fu(J.det(method="berkowitz"))
    if det == 0:
        return [0]
    symbols = set(q)

    def peel(expr):
        # walk down products and powers to the pieces that can be zero
        if expr.is_Mul:
            for arg in expr.args:
                yield from peel(arg)
        elif expr.is_Pow and expr.exp.is_positive:
            yield from peel(expr.base)
        elif expr.free_symbols & symbols:
            yield expr

    return list(dict.fromkeys(peel(sp.factor(det))))


# --- is_singular -----------------------------------------------------------------------------


def is_singular__norm_minus_two(J, tol=1e-9):
    # the matrix norm of order -2 is the smallest singular value
    return np.linalg.norm(np.atleast_2d(J).astype(float), -2) < tol


def is_singular__matrix_rank(J, tol=1e-9):
    J = np.array(J, dtype=np.float64)
    # matrix_rank counts the singular values above tol: singular if that is short of full rank
    rank = np.linalg.matrix_rank(J, tol)
    return rank < min(J.shape)


def is_singular__augmented_eigs(J, tol=1e-9):
    # the symmetric matrix [[0, J], [J^T, 0]] has eigenvalues +-sigma_i (and zeros)
    m, n = np.shape(J)
    S = np.block([[np.zeros((m, m)), np.asarray(J, dtype=float)],
                  [np.transpose(J), np.zeros((n, n))]])
    eigs = sorted(np.linalg.eigvalsh(S), reverse=True)
    sigma_min = eigs[min(m, n) - 1]     # the min(m, n) largest are the singular values
    return bool(sigma_min < tol)


def is_singular__cond_number(J, tol=1e-9):
    if not np.any(J):
        return True  # the zero matrix
    M = np.asarray(J, float)
    # cond = sigma_max / sigma_min, so sigma_min = ||M||_2 / cond
    return float(np.linalg.norm(M, 2) / np.linalg.cond(M)) < tol


# --- lost_direction --------------------------------------------------------------------------


def lost_direction__svd_of_transpose(J):
    # J^T = V S U^T: the rows of the last factor NumPy returns are the u_i, unit already
    _, _, Ut = np.linalg.svd(np.transpose(J).astype(float))
    return Ut[-1]


def lost_direction__gram_eigh(J):
    J = np.asarray(J, dtype=float)
    values, vectors = np.linalg.eigh(J @ J.T)     # J J^T u = sigma^2 u
    u = vectors[:, np.argmin(values)]
    u = u / np.linalg.norm(u)
    if u[np.abs(u).argmax()] < 0:                 # a fixed sign, largest entry positive
        u = -u
    return u


def lost_direction__least_squares_residual(J):
    # what J cannot reach: the least-squares residual of each unit vector is in the left null space
    A = np.array(J, float)
    I = np.eye(len(A))
    X = np.linalg.lstsq(A, I, rcond=1e-9)[0]
    residuals = I - A @ X
    r = residuals[:, np.argmax((residuals**2).sum(axis=0))]
    return r / np.sqrt(r @ r)


def lost_direction__gram_schmidt(J):
    columns = [np.asarray(c, dtype=float) for c in zip(*J)]
    m = len(columns[0])
    small = 1e-9 * max(1.0, max(np.linalg.norm(c) for c in columns))

    def reject(v, basis):
        for _ in range(2):  # twice, for rounding
            for b in basis:
                v = v - (b @ v) * b
        return v

    basis = []
    for c in columns:           # an orthonormal basis of what J can reach
        rest = reject(c, basis)
        if np.linalg.norm(rest) > small:
            basis.append(rest / np.linalg.norm(rest))
    leftovers = [reject(e, basis) for e in np.eye(m)]
    best = max(leftovers, key=np.linalg.norm)   # the axis that sticks out most of that span
    return best / np.linalg.norm(best)


# --- manipulability --------------------------------------------------------------------------


def manipulability__qr_of_transpose(J):
    # J^T = Q R, so J J^T = R^T R and sqrt(det(J J^T)) = |det R| = |product of R's diagonal|
    R = np.linalg.qr(np.asarray(J, dtype=float).T, mode="r")
    return float(abs(np.prod(np.diag(R))))


def manipulability__cauchy_binet(J):
    import itertools
    J = np.asarray(J, dtype=float)
    m, n = J.shape
    # det(J J^T) = sum over every choice of m columns of det(J[:, cols])^2
    total = 0.0
    for cols in itertools.combinations(range(n), m):
        total += np.linalg.det(J[:, list(cols)]) ** 2
    return float(np.sqrt(total))


def manipulability__gram_schmidt_volume(J):
    # volume of the parallelepiped spanned by the rows of J
    rows = [np.array(r, dtype=float) for r in np.asarray(J, dtype=float)]
    done = []
    volume = 1.0
    for r in rows:
        for d in done:
            r = r - np.dot(d, r) * d
        height = np.linalg.norm(r)
        volume *= height
        if height > 0:
            done.append(r / height)
    return float(volume)


def manipulability__guarded_det(J):
    import math
    if is_singular(J):
        return 0.0  # rounding could make det(J J^T) negative here
    gram = np.dot(J, np.transpose(J))
    return math.sqrt(np.linalg.det(gram))
