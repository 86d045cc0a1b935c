# s12: tensor person: Levi-Civita symbol and np.einsum for every product, np.kron for blocks
def E_position(kind, x_p):
    # E_p = inverse of d(x, y, z)/d(x_p); the forward Jacobian comes from SymPy, once per call
    a, b, c = sp.symbols("a b c")
    maps = {"cartesian": [a, b, c],
            "cylindrical": [a * sp.cos(b), a * sp.sin(b), c],
            "spherical": [a * sp.sin(b) * sp.cos(c), a * sp.sin(b) * sp.sin(c), a * sp.cos(b)]}
    F = sp.Matrix(maps[kind]).jacobian([a, b, c])
    values = dict(zip((a, b, c), [float(t) for t in np.ravel(x_p)]))
    return np.linalg.inv(np.array(F.subs(values).evalf(), dtype=float))


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).reshape(-1)
    eps = np.zeros((3, 3, 3))
    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0
    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0
    hat = lambda u: np.einsum("ijk,j->ik", eps, u)
    if kind == "quaternion":
        # x_r_dot = 1/2 [0; w] (x) q = 1/2 R(q) [0; w], R(q) the right-multiplication matrix of q
        eta, e = x[0], x[1:]
        Rq = np.block([[np.array([[eta]]), -e[None, :]], [e[:, None], eta * np.eye(3) - hat(e)]])
        return 0.5 * Rq[:, 1:]
    if kind == "direction_cosines":
        cols = x.reshape(3, 3)                               # row k = column r_k of R
        return -np.einsum("ijk,nj->nik", eps, cols).reshape(9, 3)
    a, b = x[0], x[1]
    Rz = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[np.cos(b), 0.0, np.sin(b)], [0.0, 1.0, 0.0], [-np.sin(b), 0.0, np.cos(b)]])
    third = {"euler_zyz": [0.0, 0.0, 1.0], "euler_zyx": [1.0, 0.0, 0.0]}[kind]
    B = np.column_stack([[0.0, 0.0, 1.0], Rz[:, 1], np.einsum("ij,jk,k->i", Rz, Ry, third)])
    return np.linalg.inv(B)


def analytic_jacobian(J0, E_p, E_r):
    J = np.asarray(J0, dtype=float).reshape(6, -1)
    position_rates = np.einsum("ij,jn->in", np.asarray(E_p, dtype=float), J[:3])
    orientation_rates = np.einsum("ij,jn->in", np.asarray(E_r, dtype=float), J[3:])
    return np.concatenate([position_rates, orientation_rates])


def representation_singular(kind, x_r):
    beta = np.asarray(x_r, dtype=float).reshape(-1)[1]
    if kind == "euler_zyz":
        return abs(np.sin(beta)) < 1e-9
    if kind == "euler_zyx":
        return abs(np.cos(beta)) < 1e-9
    return False
