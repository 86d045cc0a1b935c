# s14: recursion and while loops: recursive helpers instead of for loops, counters, sums built up term by term
def jacobian_by_differentiation(x, q):
    x = sp.Matrix(x)
    symbols = list(q)

    def columns(k):
        # the derivative columns for q[k:], joined left to right
        if k == len(symbols) - 1:
            return sp.diff(x, symbols[k])
        return sp.Matrix.hstack(sp.diff(x, symbols[k]), columns(k + 1))

    return columns(0)


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    out = np.zeros((n, 3))
    i = n - 1
    while i >= 0:
        out[i] = T[n - 1][:3, 3] - T[i][:3, 3]
        i -= 1
    return out


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    p = p_in_vectors(dh, joint_types, q)

    def build(i):
        if i == len(T):
            return np.zeros((6, 0))
        z = T[i][:3, 2]
        if joint_types[i] == "R":
            col = np.hstack((np.cross(z, p[i]), z))
        else:
            col = np.hstack((z, np.zeros(3)))
        return np.column_stack((col, build(i + 1)))

    return build(0)
