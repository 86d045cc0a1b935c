# s08: builds small helper closures (hat, vee, cross, rotate, ...) inside every function and composes them
def jacobian_by_differentiation(x, q):
    entries = list(x)
    symbols = list(q)

    def partial(r, c):
        return sp.diff(entries[r], symbols[c])

    return sp.Matrix(len(entries), len(symbols), partial)


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)

    def origin(k):
        return T[k][:3, 3]

    tip = origin(len(T) - 1)
    return np.array([tip - origin(k) for k in range(len(T))])


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    arms = p_in_vectors(dh, joint_types, q)

    def axis(i):
        return T[i][:3, 2]

    def column(i):
        z = axis(i)
        if joint_types[i] == "R":
            return np.concatenate([np.cross(z, arms[i]), z])
        return np.concatenate([z, np.zeros(3)])

    return np.column_stack([column(i) for i in range(len(T))])
