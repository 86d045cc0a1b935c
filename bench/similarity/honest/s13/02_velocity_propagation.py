# s13: structural pattern matching (match/case), guard clauses, annotated locals, closed-form formulas
def propagate_velocities(dh, joint_types, q, qd):
    rows: np.ndarray = np.asarray(dh, dtype=float).reshape(-1, 4)
    n: int = len(rows)
    omegas: list = []
    vs: list = []
    w_prev: np.ndarray = np.zeros(3)
    v_prev: np.ndarray = np.zeros(3)
    for i in range(n):
        alpha, a, d, theta = rows[i]
        rate = float(np.ravel(qd)[i])
        match joint_types[i]:
            case "R":
                T = dh_transform(alpha, a, d, theta + float(np.ravel(q)[i]))
                spin, slide = rate, 0.0
            case "P":
                T = dh_transform(alpha, a, d + float(np.ravel(q)[i]), theta)
                spin, slide = 0.0, rate
            case other:
                raise ValueError(f"joint type {other!r} is neither 'R' nor 'P'")
        R_next_prev = T[:3, :3].T
        w_next = R_next_prev @ w_prev + np.array([0.0, 0.0, spin])
        v_next = R_next_prev @ (v_prev + np.cross(w_prev, T[:3, 3])) + np.array([0.0, 0.0, slide])
        omegas.append(w_next)
        vs.append(v_next)
        w_prev, v_prev = w_next, v_next
    return np.array(omegas), np.array(vs)


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R: np.ndarray = fk_all(dh, joint_types, q)[-1][:3, :3]
    twist: np.ndarray = np.empty(6)
    twist[:3] = R @ v[-1]
    twist[3:] = R @ omega[-1]
    return twist
