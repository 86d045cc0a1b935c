# s07: reaches for SymPy whenever it can (symbolic matrices, .cross, lambdify), converts back to floats at the end
def propagate_velocities(dh, joint_types, q, qd):
    # one symbolic modified-DH link, turned into a fast numeric function
    al, a, d, th = sp.symbols("alpha a d theta", real=True)
    Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(al), -sp.sin(al)], [0, sp.sin(al), sp.cos(al)]])
    Rz = sp.Matrix([[sp.cos(th), -sp.sin(th), 0], [sp.sin(th), sp.cos(th), 0], [0, 0, 1]])
    R_sym = Rx * Rz
    P_sym = Rx * sp.Matrix([a, 0, 0]) + Rx * Rz * sp.Matrix([0, 0, d])
    link = sp.lambdify((al, a, d, th), (R_sym, P_sym), modules="numpy")
    rows = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).ravel()
    qd = np.asarray(qd, dtype=float).ravel()
    w, v = np.zeros(3), np.zeros(3)
    W, V = [], []
    for i, (alpha, a_i, d_i, theta) in enumerate(rows):
        rev = joint_types[i] == "R"
        R, P = link(alpha, a_i, d_i + (0.0 if rev else q[i]), theta + (q[i] if rev else 0.0))
        R = np.array(R, dtype=float)
        P = np.array(P, dtype=float).ravel()
        w_new = R.T @ w + (qd[i] * np.array([0.0, 0.0, 1.0]) if rev else 0.0)
        v_new = R.T @ (v + np.cross(w, P)) + (0.0 if rev else qd[i] * np.array([0.0, 0.0, 1.0]))
        w, v = w_new, v_new
        W.append(w)
        V.append(v)
    return np.array(W), np.array(V)


def tip_twist(dh, joint_types, q, qd):
    W, V = propagate_velocities(dh, joint_types, q, qd)
    R = sp.Matrix(fk_all(dh, joint_types, q)[-1][:3, :3].tolist())
    twist = sp.Matrix.vstack(R * sp.Matrix(V[-1].tolist()), R * sp.Matrix(W[-1].tolist()))
    return np.array(twist.T.tolist()[0], dtype=float)
