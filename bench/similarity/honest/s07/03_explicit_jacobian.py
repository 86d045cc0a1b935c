# s07: reaches for SymPy whenever it can (symbolic matrices, .cross, lambdify), converts back to floats at the end
def jacobian_by_differentiation(x, q):
    # derive_by_array gives d x_j / d q_i with the symbol first; transpose to rows of x
    table = sp.derive_by_array(list(x), list(q))
    return sp.Matrix(table.tolist()).T


def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    origins = sp.Matrix(T[:, :3, 3].tolist())
    tip = origins[origins.rows - 1, :]
    return np.array((sp.ones(origins.rows, 1) * tip - origins).tolist(), dtype=float)


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    p = p_in_vectors(dh, joint_types, q)
    columns = []
    for i in range(len(T)):
        z = sp.Matrix(T[i][:3, 2].tolist())
        if joint_types[i] == "R":
            columns.append(sp.Matrix.vstack(z.cross(sp.Matrix(p[i].tolist())), z))
        else:
            columns.append(sp.Matrix.vstack(z, sp.zeros(3, 1)))
    return np.array(sp.Matrix.hstack(*columns).tolist(), dtype=float)
