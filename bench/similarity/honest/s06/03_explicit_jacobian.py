# s06: defensive programmer: np.asarray with dtype, shape checks, asserts and ValueErrors before any maths
def jacobian_by_differentiation(x, q):
    if not isinstance(x, sp.MatrixBase):
        raise TypeError(f"x must be a SymPy Matrix, got {type(x).__name__}")
    symbols = list(q)
    if not all(isinstance(s, sp.Symbol) for s in symbols):
        raise TypeError("q must be a list of SymPy symbols")
    if len(set(symbols)) != len(symbols):
        raise ValueError("q lists a symbol twice")
    column = x.copy()
    if column.cols != 1:
        column = column.reshape(len(column), 1)
    J = column.jacobian(symbols)
    assert J.shape == (column.rows, len(symbols))
    return J


def p_in_vectors(dh, joint_types, q):
    dh = np.asarray(dh, dtype=np.float64).reshape(-1, 4)
    if len(joint_types) != dh.shape[0]:
        raise ValueError("joint_types must have one letter per DH row")
    T = fk_all(dh, joint_types, q)
    origins = T[:, :3, 3]
    p_in = origins[-1][np.newaxis, :] - origins
    assert p_in.shape == (dh.shape[0], 3) and np.allclose(p_in[-1], 0.0)
    return p_in


def basic_jacobian(dh, joint_types, q):
    dh = np.asarray(dh, dtype=np.float64).reshape(-1, 4)
    n = dh.shape[0]
    if len(joint_types) != n or any(t not in "RP" for t in joint_types):
        raise ValueError("joint_types must have one letter 'R' or 'P' per DH row")
    T = fk_all(dh, joint_types, q)
    p_in = p_in_vectors(dh, joint_types, q)
    J = np.zeros((6, n), dtype=np.float64)
    for i in range(n):
        z_i = T[i, :3, 2]
        if joint_types[i] == "R":
            J[:3, i] = np.cross(z_i, p_in[i])
            J[3:, i] = z_i
        else:
            J[:3, i] = z_i
    assert np.all(np.isfinite(J))
    return J
