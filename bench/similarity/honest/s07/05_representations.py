# s07: reaches for SymPy whenever it can (symbolic matrices, .cross, lambdify), converts back to floats at the end
def E_position(kind, x_p):
    u, v, w = sp.symbols("u v w", real=True)
    maps = {
        "cartesian": sp.Matrix([u, v, w]),
        "cylindrical": sp.Matrix([u * sp.cos(v), u * sp.sin(v), w]),
        "spherical": sp.Matrix([u * sp.sin(v) * sp.cos(w), u * sp.sin(v) * sp.sin(w), u * sp.cos(v)]),
    }
    forward = maps[kind].jacobian([u, v, w])
    values = dict(zip((u, v, w), np.asarray(x_p, dtype=float).ravel().tolist()))
    return np.array(forward.subs(values).evalf().inv().tolist(), dtype=float)


def E_rotation(kind, x_r):
    x = np.asarray(x_r, dtype=float).ravel().tolist()
    if kind in ("euler_zyz", "euler_zyx"):
        a, b = sp.symbols("a b", real=True)
        Rz = sp.rot_axis3(-a)   # SymPy's rot_axis3(t) is the passive rotation, Rz(-t) in our sense
        Ry = sp.rot_axis2(-b)
        last = sp.Matrix([0, 0, 1]) if kind == "euler_zyz" else sp.Matrix([1, 0, 0])
        B = sp.Matrix.hstack(sp.Matrix([0, 0, 1]), Rz * sp.Matrix([0, 1, 0]), Rz * Ry * last)
        return np.array(B.subs({a: x[0], b: x[1]}).evalf().inv().tolist(), dtype=float)
    if kind == "quaternion":
        eta, e1, e2, e3 = x
        E = sp.Rational(1, 2) * sp.Matrix([[-e1, -e2, -e3], [eta, e3, -e2], [-e3, eta, e1], [e2, -e1, eta]])
        return np.array(E.tolist(), dtype=float)
    blocks = []
    for k in range(3):
        r = sp.Matrix(x[3 * k:3 * k + 3])
        # r_dot = omega x r: the derivative of (omega x r) with respect to omega
        om = sp.Matrix(sp.symbols("o1:4"))
        blocks.append(om.cross(r).jacobian(om))
    return np.array(sp.Matrix.vstack(*blocks).tolist(), dtype=float)


def analytic_jacobian(J0, E_p, E_r):
    Ep = sp.Matrix(np.asarray(E_p, dtype=float).tolist())
    Er = sp.Matrix(np.atleast_2d(np.asarray(E_r, dtype=float)).tolist())
    J = sp.Matrix(np.asarray(J0, dtype=float).reshape(6, -1).tolist())
    return np.array((sp.diag(Ep, Er) * J).tolist(), dtype=float)


def representation_singular(kind, x_r):
    beta = sp.Float(float(np.asarray(x_r, dtype=float).ravel()[1]))
    lock = {"euler_zyz": sp.sin, "euler_zyx": sp.cos}
    if kind not in lock:
        return False
    return bool(abs(lock[kind](beta)) < sp.Float(1e-9))
