# s18: object-oriented: small classes and dataclasses defined inside each function, methods and operator overloading
def jacobian_by_differentiation(x, q):
    # one row per variable first (the gradient of every entry), then transpose to rows of x
    return sp.Matrix([[entry.diff(var) for entry in sp.Matrix(x)] for var in q]).T


def p_in_vectors(dh, joint_types, q):
    class Frame:
        __array_ufunc__ = None          # so that ndarray - Frame asks Frame.__rsub__

        def __init__(self, T):
            self.T = T

        @property
        def origin(self):
            return self.T[:3, 3]

        def __rsub__(self, point):
            return point - self.origin

    frames = [Frame(T) for T in fk_all(dh, joint_types, q)]
    tip = frames[-1].origin
    return np.array([tip - f for f in frames])


def basic_jacobian(dh, joint_types, q):
    class Joint:
        def __init__(self, T, kind):
            self.axis, self.origin, self.kind = T[:3, 2], T[:3, 3], kind

        def column(self, point):
            if self.kind == "P":
                return np.concatenate([self.axis, np.zeros(3)])
            return np.concatenate([np.cross(self.axis, point - self.origin), self.axis])

    T = fk_all(dh, joint_types, q)
    joints = [Joint(T_i, kind) for T_i, kind in zip(T, joint_types)]
    return np.array([j.column(T[-1][:3, 3]) for j in joints]).T
