# s18: object-oriented: small classes and dataclasses defined inside each function, methods and operator overloading
def jacobian_determinant(J):
    return sp.simplify(sp.Matrix(J).det(method="laplace"))


def singular_conditions(J, q):
    class Determinant:
        def __init__(self, expr, joints):
            self.expr, self.joints = sp.simplify(expr), set(joints)

        def identically_zero(self):
            return self.expr == 0

        def constant(self):
            return not (self.expr.free_symbols & self.joints)

        def factors(self):
            return [base for base in sp.factor(self.expr).as_powers_dict() if base.free_symbols & self.joints]

    det = Determinant(jacobian_determinant(J), q)
    if det.identically_zero():
        return [0]
    if det.constant():
        return []
    return det.factors()


def is_singular(J, tol=1e-9):
    class Spectrum:
        def __init__(self, A):
            self.values = np.linalg.svd(np.asarray(A, dtype=float), compute_uv=False)

        @property
        def smallest(self):
            return float(self.values.min())

    return Spectrum(J).smallest < tol


def lost_direction(J):
    class SVD:
        def __init__(self, A):
            self.U, self.s, self.Vt = np.linalg.svd(np.asarray(A, dtype=float))

        def weakest_output(self):
            return self.U.T[len(self.s) - 1]

    return SVD(J).weakest_output()


def manipulability(J):
    s = np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)
    with np.errstate(divide="ignore"):
        # the product as exp of a sum of logs: log(0) = -inf gives exactly 0
        return float(np.exp(np.sum(np.log(s))))
