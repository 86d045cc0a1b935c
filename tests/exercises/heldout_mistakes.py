"""A held-out bank of wrong answers to the course's graded functions, written as students would.

How it was written: on 2026-12-25, from the released student notebooks only (the output of
``jgrade release``: the six ``.ipynb`` files and their README), by someone who had not read the
course's code (``exercises/``, ``grader/``, ``reference/``, ``samples/``, ``tests/``) nor its list
of known mistakes, and who did not read the public-checks cell of the notebooks either. Each
entry is one complete answer cell, with the released signature, such as a student meeting
Jacobians for the first time might hand in; ``numpy as np``, ``sympy as sp`` and the notebook's
"Given helpers" cell (``dh_transform``, ``fk_all``, ...) are assumed, as in the notebooks.
Answers that need a function from another task (``tip_twist`` needs ``propagate_velocities``,
``tool_jacobian`` needs ``basic_jacobian``) carry a correct copy of it in the same source, so
that only the named mistake is wrong.

Every entry is meant to be wrong on general inputs under the notebooks' stated conventions
(modified DH, rows [v; omega], R_ab maps b- to a-coordinates, quaternion scalar first, ZYZ/ZYX
as defined in notebook 05, direction cosines as stacked columns).

Fields: ``notebook``, ``task`` (the graded function), ``mistake`` (what a TA would say),
``where`` (the entry, row, column, block, joint or case that is wrong, when the mistake is
local; empty otherwise) and ``source``.
"""

BANK = [
    # ------------------------------------------------------------------ 01_rigid_motion
    {
        "notebook": "01_rigid_motion",
        "task": "skew",
        "mistake": "transposed skew matrix (computes p x w, every sign flipped)",
        "where": "",
        "source": '''def skew(w):
    w1, w2, w3 = np.asarray(w, dtype=float)
    return np.array([[0.0, w3, -w2],
                     [-w3, 0.0, w1],
                     [w2, -w1, 0.0]])
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "skew",
        "mistake": "sign of one entry wrong (-w2 above the diagonal), matrix no longer skew-symmetric",
        "where": "entry [0, 2]",
        "source": '''def skew(w):
    w1, w2, w3 = np.asarray(w, dtype=float)
    return np.array([[0.0, -w3, -w2],
                     [w3, 0.0, -w1],
                     [-w2, w1, 0.0]])
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "skew",
        "mistake": "w1 and w3 swapped in the matrix",
        "where": "entries [0, 1], [1, 0], [1, 2], [2, 1]",
        "source": '''def skew(w):
    w = np.asarray(w, dtype=float)
    return np.array([[0.0, -w[0], w[1]],
                     [w[0], 0.0, -w[2]],
                     [-w[1], w[2], 0.0]])
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "skew",
        "mistake": "only the upper triangle filled in; the mirrored entries below the diagonal left zero",
        "where": "entries [1, 0], [2, 0], [2, 1]",
        "source": '''def skew(w):
    w = np.asarray(w, dtype=float)
    S = np.zeros((3, 3))
    S[0, 1] = -w[2]
    S[0, 2] = w[1]
    S[1, 2] = -w[0]
    return S
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "unskew",
        "mistake": "reads all three entries below the diagonal, so w2 comes out with the wrong sign",
        "where": "component 1 (w2, read from S[2, 0] instead of S[0, 2])",
        "source": '''def unskew(S):
    S = np.asarray(S, dtype=float)
    return np.array([S[2, 1], S[2, 0], S[1, 0]])
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "unskew",
        "mistake": "reads the mirrored entries: returns -w",
        "where": "",
        "source": '''def unskew(S):
    S = np.asarray(S, dtype=float)
    return np.array([S[1, 2], S[2, 0], S[0, 1]])
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "unskew",
        "mistake": "components in reversed order (w3, w2, w1)",
        "where": "components 0 and 2 swapped",
        "source": '''def unskew(S):
    S = np.asarray(S, dtype=float)
    return np.array([S[1, 0], S[0, 2], S[2, 1]])
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "unskew",
        "mistake": "wrong shape: returns a (3, 1) column instead of a (3,) vector",
        "where": "",
        "source": '''def unskew(S):
    S = np.asarray(S, dtype=float)
    return np.array([[S[2, 1]], [S[0, 2]], [S[1, 0]]])
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "point_velocity",
        "mistake": "cross product in the wrong order (p x omega)",
        "where": "",
        "source": '''def point_velocity(v_a, omega, p, v_rel=None):
    v_a, omega, p = (np.asarray(x, dtype=float) for x in (v_a, omega, p))
    v_rel = np.zeros(3) if v_rel is None else np.asarray(v_rel, dtype=float)
    return v_a + v_rel + np.cross(p, omega)
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "point_velocity",
        "mistake": "forgets the velocity of A's origin v_a",
        "where": "",
        "source": '''def point_velocity(v_a, omega, p, v_rel=None):
    omega, p = np.asarray(omega, dtype=float), np.asarray(p, dtype=float)
    v_rel = np.zeros(3) if v_rel is None else np.asarray(v_rel, dtype=float)
    return v_rel + np.cross(omega, p)
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "point_velocity",
        "mistake": "ignores v_rel (relative velocity never added)",
        "where": "",
        "source": '''def point_velocity(v_a, omega, p, v_rel=None):
    v_a, omega, p = (np.asarray(x, dtype=float) for x in (v_a, omega, p))
    return v_a + np.cross(omega, p)
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "point_velocity",
        "mistake": "subtracts v_rel instead of adding it",
        "where": "",
        "source": '''def point_velocity(v_a, omega, p, v_rel=None):
    v_a, omega, p = (np.asarray(x, dtype=float) for x in (v_a, omega, p))
    v_rel = np.zeros(3) if v_rel is None else np.asarray(v_rel, dtype=float)
    return v_a - v_rel + np.cross(omega, p)
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "point_velocity_in_base",
        "mistake": "p_a not rotated into B before the cross product",
        "where": "",
        "source": '''def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    v_a, omega, p_a = (np.asarray(x, dtype=float) for x in (v_a, omega, p_a))
    v_rel = np.zeros(3) if v_rel_a is None else R @ np.asarray(v_rel_a, dtype=float)
    return v_a + v_rel + np.cross(omega, p_a)
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "point_velocity_in_base",
        "mistake": "rotates with R^T (B to A) instead of R_ba",
        "where": "",
        "source": '''def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float).T
    v_a, omega, p_a = (np.asarray(x, dtype=float) for x in (v_a, omega, p_a))
    v_rel = np.zeros(3) if v_rel_a is None else R @ np.asarray(v_rel_a, dtype=float)
    return v_a + v_rel + np.cross(omega, R @ p_a)
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "point_velocity_in_base",
        "mistake": "v_rel_a added without rotating it into B",
        "where": "",
        "source": '''def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    v_a, omega, p_a = (np.asarray(x, dtype=float) for x in (v_a, omega, p_a))
    v_rel = np.zeros(3) if v_rel_a is None else np.asarray(v_rel_a, dtype=float)
    return v_a + v_rel + np.cross(omega, R @ p_a)
''',
    },
    {
        "notebook": "01_rigid_motion",
        "task": "point_velocity_in_base",
        "mistake": "also rotates omega, which is already given in B",
        "where": "",
        "source": '''def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    v_a, omega, p_a = (np.asarray(x, dtype=float) for x in (v_a, omega, p_a))
    v_rel = np.zeros(3) if v_rel_a is None else R @ np.asarray(v_rel_a, dtype=float)
    return v_a + v_rel + np.cross(R @ omega, R @ p_a)
''',
    },
    # ------------------------------------------------------------------ 02_velocity_propagation
    {
        "notebook": "02_velocity_propagation",
        "task": "propagate_velocities",
        "mistake": "converts with R instead of R^T (frame i+1 to i, the wrong way)",
        "where": "",
        "source": '''def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    z = np.array([0.0, 0.0, 1.0])
    w, v = np.zeros(3), np.zeros(3)
    omegas, vs = [], []
    for i in range(len(q)):
        alpha, a, d, theta = dh[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R, P = T[:3, :3], T[:3, 3]
        v_new = R @ (v + np.cross(w, P))
        w_new = R @ w
        if joint_types[i] == "R":
            w_new = w_new + qd[i] * z
        else:
            v_new = v_new + qd[i] * z
        w, v = w_new, v_new
        omegas.append(w)
        vs.append(v)
    return np.array(omegas), np.array(vs)
''',
    },
    {
        "notebook": "02_velocity_propagation",
        "task": "propagate_velocities",
        "mistake": "joint rate added along (0,0,1) before converting, i.e. about z_i, the previous joint's axis",
        "where": "",
        "source": '''def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    z = np.array([0.0, 0.0, 1.0])
    w, v = np.zeros(3), np.zeros(3)
    omegas, vs = [], []
    for i in range(len(q)):
        alpha, a, d, theta = dh[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R, P = T[:3, :3], T[:3, 3]
        if joint_types[i] == "R":
            w_new = R.T @ (w + qd[i] * z)
            v_new = R.T @ (v + np.cross(w, P))
        else:
            w_new = R.T @ w
            v_new = R.T @ (v + np.cross(w, P) + qd[i] * z)
        w, v = w_new, v_new
        omegas.append(w)
        vs.append(v)
    return np.array(omegas), np.array(vs)
''',
    },
    {
        "notebook": "02_velocity_propagation",
        "task": "propagate_velocities",
        "mistake": "carry term omega_i x P_{i+1} left out of the linear velocity",
        "where": "linear velocities v",
        "source": '''def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    z = np.array([0.0, 0.0, 1.0])
    w, v = np.zeros(3), np.zeros(3)
    omegas, vs = [], []
    for i in range(len(q)):
        alpha, a, d, theta = dh[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R = T[:3, :3]
        v_new = R.T @ v
        w_new = R.T @ w
        if joint_types[i] == "R":
            w_new = w_new + qd[i] * z
        else:
            v_new = v_new + qd[i] * z
        w, v = w_new, v_new
        omegas.append(w)
        vs.append(v)
    return np.array(omegas), np.array(vs)
''',
    },
    {
        "notebook": "02_velocity_propagation",
        "task": "propagate_velocities",
        "mistake": "prismatic joints do nothing: slide term d_dot z never added",
        "where": "prismatic joints (linear velocity)",
        "source": '''def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    z = np.array([0.0, 0.0, 1.0])
    w, v = np.zeros(3), np.zeros(3)
    omegas, vs = [], []
    for i in range(len(q)):
        alpha, a, d, theta = dh[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R, P = T[:3, :3], T[:3, 3]
        v_new = R.T @ (v + np.cross(w, P))
        w_new = R.T @ w
        if joint_types[i] == "R":
            w_new = w_new + qd[i] * z
        w, v = w_new, v_new
        omegas.append(w)
        vs.append(v)
    return np.array(omegas), np.array(vs)
''',
    },
    {
        "notebook": "02_velocity_propagation",
        "task": "tip_twist",
        "mistake": "twist stacked [omega; v] instead of [v; omega]",
        "where": "blocks swapped (entries 0-2 and 3-5)",
        "source": '''def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    z = np.array([0.0, 0.0, 1.0])
    w, v = np.zeros(3), np.zeros(3)
    omegas, vs = [], []
    for i in range(len(q)):
        alpha, a, d, theta = dh[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R, P = T[:3, :3], T[:3, 3]
        v_new = R.T @ (v + np.cross(w, P))
        w_new = R.T @ w
        if joint_types[i] == "R":
            w_new = w_new + qd[i] * z
        else:
            v_new = v_new + qd[i] * z
        w, v = w_new, v_new
        omegas.append(w)
        vs.append(v)
    return np.array(omegas), np.array(vs)


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R0n = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.concatenate([R0n @ omega[-1], R0n @ v[-1]])
''',
    },
    {
        "notebook": "02_velocity_propagation",
        "task": "tip_twist",
        "mistake": "answer left in frame n (not rotated into frame 0)",
        "where": "",
        "source": '''def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    z = np.array([0.0, 0.0, 1.0])
    w, v = np.zeros(3), np.zeros(3)
    omegas, vs = [], []
    for i in range(len(q)):
        alpha, a, d, theta = dh[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R, P = T[:3, :3], T[:3, 3]
        v_new = R.T @ (v + np.cross(w, P))
        w_new = R.T @ w
        if joint_types[i] == "R":
            w_new = w_new + qd[i] * z
        else:
            v_new = v_new + qd[i] * z
        w, v = w_new, v_new
        omegas.append(w)
        vs.append(v)
    return np.array(omegas), np.array(vs)


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    return np.concatenate([v[-1], omega[-1]])
''',
    },
    {
        "notebook": "02_velocity_propagation",
        "task": "tip_twist",
        "mistake": "rotated with R_0n^T instead of R_0n",
        "where": "",
        "source": '''def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    z = np.array([0.0, 0.0, 1.0])
    w, v = np.zeros(3), np.zeros(3)
    omegas, vs = [], []
    for i in range(len(q)):
        alpha, a, d, theta = dh[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R, P = T[:3, :3], T[:3, 3]
        v_new = R.T @ (v + np.cross(w, P))
        w_new = R.T @ w
        if joint_types[i] == "R":
            w_new = w_new + qd[i] * z
        else:
            v_new = v_new + qd[i] * z
        w, v = w_new, v_new
        omegas.append(w)
        vs.append(v)
    return np.array(omegas), np.array(vs)


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R0n = fk_all(dh, joint_types, q)[-1][:3, :3]
    return np.concatenate([R0n.T @ v[-1], R0n.T @ omega[-1]])
''',
    },
    {
        "notebook": "02_velocity_propagation",
        "task": "tip_twist",
        "mistake": "rotates with frame 1's rotation fk_all(...)[0] instead of frame n's",
        "where": "",
        "source": '''def propagate_velocities(dh, joint_types, q, qd):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    z = np.array([0.0, 0.0, 1.0])
    w, v = np.zeros(3), np.zeros(3)
    omegas, vs = [], []
    for i in range(len(q)):
        alpha, a, d, theta = dh[i]
        if joint_types[i] == "R":
            theta = theta + q[i]
        else:
            d = d + q[i]
        T = dh_transform(alpha, a, d, theta)
        R, P = T[:3, :3], T[:3, 3]
        v_new = R.T @ (v + np.cross(w, P))
        w_new = R.T @ w
        if joint_types[i] == "R":
            w_new = w_new + qd[i] * z
        else:
            v_new = v_new + qd[i] * z
        w, v = w_new, v_new
        omegas.append(w)
        vs.append(v)
    return np.array(omegas), np.array(vs)


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[0][:3, :3]
    return np.concatenate([R @ v[-1], R @ omega[-1]])
''',
    },
    # ------------------------------------------------------------------ 03_explicit_jacobian
    {
        "notebook": "03_explicit_jacobian",
        "task": "jacobian_by_differentiation",
        "mistake": "transposed Jacobian: (n, m), rows for joints",
        "where": "",
        "source": '''def jacobian_by_differentiation(x, q):
    return sp.Matrix([[sp.diff(x[r], qc) for r in range(x.shape[0])] for qc in q])
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "jacobian_by_differentiation",
        "mistake": "off-by-one loop over the joints: the first joint's column is missing",
        "where": "column 0 (joint 1) missing",
        "source": '''def jacobian_by_differentiation(x, q):
    m, n = x.shape[0], len(q)
    J = sp.zeros(m, n - 1)
    for r in range(m):
        for c in range(1, n):
            J[r, c - 1] = sp.diff(x[r], q[c])
    return J
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "jacobian_by_differentiation",
        "mistake": "columns in reversed joint order",
        "where": "columns reversed",
        "source": '''def jacobian_by_differentiation(x, q):
    return x.jacobian(list(q)[::-1])
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "jacobian_by_differentiation",
        "mistake": "returns the velocity for unit joint rates (sum of the columns) instead of the matrix",
        "where": "",
        "source": '''def jacobian_by_differentiation(x, q):
    xdot = sp.zeros(x.shape[0], 1)
    for qc in q:
        xdot += sp.diff(x, qc)
    return xdot
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "p_in_vectors",
        "mistake": "returns p_0i, the joint origins from the base, not the vectors to the tip",
        "where": "",
        "source": '''def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    return np.array([Ti[:3, 3] for Ti in T])
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "p_in_vectors",
        "mistake": "subtraction the wrong way round (p_0i - x_p)",
        "where": "",
        "source": '''def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    x_p = T[-1][:3, 3]
    return np.array([Ti[:3, 3] - x_p for Ti in T])
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "p_in_vectors",
        "mistake": "standard-DH habit: joint i placed at frame i-1's origin (base for joint 1), off by one frame",
        "where": "",
        "source": '''def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    x_p = T[-1][:3, 3]
    origins = [np.zeros(3)] + [Ti[:3, 3] for Ti in T[:-1]]
    return np.array([x_p - o for o in origins])
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "p_in_vectors",
        "mistake": "wrong frame: each p_in expressed in frame i instead of frame 0",
        "where": "",
        "source": '''def p_in_vectors(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    x_p = T[-1][:3, 3]
    return np.array([Ti[:3, :3].T @ (x_p - Ti[:3, 3]) for Ti in T])
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "basic_jacobian",
        "mistake": "z_{i-1} instead of z_i (standard-DH habit; z_0 for joint 1)",
        "where": "",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = np.array([0.0, 0.0, 1.0]) if i == 0 else T[i - 1][:3, 2]
        p_in = x_p - T[i][:3, 3]
        if joint_types[i] == "R":
            J[:3, i] = np.cross(z, p_in)
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "basic_jacobian",
        "mistake": "cross product in the wrong order (p_in x z_i)",
        "where": "linear rows of the revolute columns",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i][:3, 2]
        p_in = x_p - T[i][:3, 3]
        if joint_types[i] == "R":
            J[:3, i] = np.cross(p_in, z)
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "basic_jacobian",
        "mistake": "rows stacked [omega; v] instead of [v; omega]",
        "where": "row blocks 0-2 and 3-5 swapped",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i][:3, 2]
        p_in = x_p - T[i][:3, 3]
        if joint_types[i] == "R":
            J[:3, i] = z
            J[3:, i] = np.cross(z, p_in)
        else:
            J[3:, i] = z
    return J
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "basic_jacobian",
        "mistake": "prismatic columns built like revolute ones ([z x p_in; z])",
        "where": "prismatic joints' columns",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i][:3, 2]
        p_in = x_p - T[i][:3, 3]
        J[:3, i] = np.cross(z, p_in)
        J[3:, i] = z
    return J
''',
    },
    {
        "notebook": "03_explicit_jacobian",
        "task": "basic_jacobian",
        "mistake": "prismatic column's angular part set to z_i instead of zero",
        "where": "angular rows of the prismatic columns",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i][:3, 2]
        p_in = x_p - T[i][:3, 3]
        if joint_types[i] == "R":
            J[:3, i] = np.cross(z, p_in)
        else:
            J[:3, i] = z
        J[3:, i] = z
    return J
''',
    },
    # ------------------------------------------------------------------ 04_jacobian_frames
    {
        "notebook": "04_jacobian_frames",
        "task": "change_jacobian_frame",
        "mistake": "uses R_ab^T (rotates from a to b, the wrong way)",
        "where": "",
        "source": '''def change_jacobian_frame(J_b, R_ab):
    J_b = np.asarray(J_b, dtype=float)
    R = np.asarray(R_ab, dtype=float).T
    return np.vstack([R @ J_b[:3], R @ J_b[3:]])
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "change_jacobian_frame",
        "mistake": "rotates only the linear rows; omega left in frame b",
        "where": "angular rows 3-5",
        "source": '''def change_jacobian_frame(J_b, R_ab):
    J_b = np.asarray(J_b, dtype=float)
    R = np.asarray(R_ab, dtype=float)
    return np.vstack([R @ J_b[:3], J_b[3:]])
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "change_jacobian_frame",
        "mistake": "rotates only the angular rows; v left in frame b",
        "where": "linear rows 0-2",
        "source": '''def change_jacobian_frame(J_b, R_ab):
    J_b = np.asarray(J_b, dtype=float)
    R = np.asarray(R_ab, dtype=float)
    return np.vstack([J_b[:3], R @ J_b[3:]])
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "change_jacobian_frame",
        "mistake": "elementwise * instead of a matrix product (fails unless n == 3, wrong even then)",
        "where": "",
        "source": '''def change_jacobian_frame(J_b, R_ab):
    J_b = np.asarray(J_b, dtype=float)
    R = np.asarray(R_ab, dtype=float)
    return np.vstack([R * J_b[:3], R * J_b[3:]])
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "skew_in_frame",
        "mistake": "order reversed: R^T S R (moves the operator from a to b)",
        "where": "",
        "source": '''def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    S = np.asarray(S_b, dtype=float)
    return R.T @ S @ R
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "skew_in_frame",
        "mistake": "multiplies on one side only (R S), result not skew-symmetric",
        "where": "",
        "source": '''def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    S = np.asarray(S_b, dtype=float)
    return R @ S
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "skew_in_frame",
        "mistake": "transposes S_b (flips the sign of w)",
        "where": "",
        "source": '''def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    S = np.asarray(S_b, dtype=float)
    return R @ S.T @ R.T
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "skew_in_frame",
        "mistake": "forgets the transpose on the right: R S R",
        "where": "",
        "source": '''def skew_in_frame(R_ab, S_b):
    R = np.asarray(R_ab, dtype=float)
    S = np.asarray(S_b, dtype=float)
    return R @ S @ R
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "end_effector_jacobian",
        "mistake": "plus sign on the skew block (+p_hat: p x omega)",
        "where": "linear rows 0-2",
        "source": '''def end_effector_jacobian(J_n, p_ne):
    J_n = np.asarray(J_n, dtype=float)
    px, py, pz = np.asarray(p_ne, dtype=float)
    P = np.array([[0.0, -pz, py], [pz, 0.0, -px], [-py, px, 0.0]])
    A = np.block([[np.eye(3), P], [np.zeros((3, 3)), np.eye(3)]])
    return A @ J_n
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "end_effector_jacobian",
        "mistake": "skew block put in the lower-left corner: linear rows unchanged, angular rows changed",
        "where": "block [1, 0] instead of [0, 1] (rows 3-5 changed, rows 0-2 not)",
        "source": '''def end_effector_jacobian(J_n, p_ne):
    J_n = np.asarray(J_n, dtype=float)
    px, py, pz = np.asarray(p_ne, dtype=float)
    P = np.array([[0.0, -pz, py], [pz, 0.0, -px], [-py, px, 0.0]])
    A = np.block([[np.eye(3), np.zeros((3, 3))], [-P, np.eye(3)]])
    return A @ J_n
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "end_effector_jacobian",
        "mistake": "drops v_n: linear rows are only omega x p_ne (identity block missing)",
        "where": "linear rows 0-2",
        "source": '''def end_effector_jacobian(J_n, p_ne):
    J_n = np.asarray(J_n, dtype=float)
    p = np.asarray(p_ne, dtype=float)
    top = np.column_stack([np.cross(J_n[3:, c], p) for c in range(J_n.shape[1])])
    return np.vstack([top, J_n[3:]])
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "end_effector_jacobian",
        "mistake": "hand-written skew of p_ne with one wrong sign (entry [0, 2] typed -py instead of +py)",
        "where": "row 0 (v_x) of the linear rows",
        "source": '''def end_effector_jacobian(J_n, p_ne):
    J_n = np.asarray(J_n, dtype=float)
    px, py, pz = np.asarray(p_ne, dtype=float)
    P = np.array([[0.0, -pz, -py], [pz, 0.0, -px], [-py, px, 0.0]])
    J_e = J_n.copy()
    J_e[:3] = J_n[:3] - P @ J_n[3:]
    return J_e
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "tool_jacobian",
        "mistake": "p_tool used unrotated, as if it were in frame 0",
        "where": "",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i][:3, 2]
        if joint_types[i] == "R":
            J[:3, i] = np.cross(z, x_p - T[i][:3, 3])
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J


def tool_jacobian(dh, joint_types, q, p_tool):
    J = basic_jacobian(dh, joint_types, q)
    p = np.asarray(p_tool, dtype=float)
    J_t = J.copy()
    for c in range(J.shape[1]):
        J_t[:3, c] = J[:3, c] + np.cross(J[3:, c], p)
    return J_t
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "tool_jacobian",
        "mistake": "rotates p_tool with R_0n^T instead of R_0n",
        "where": "",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i][:3, 2]
        if joint_types[i] == "R":
            J[:3, i] = np.cross(z, x_p - T[i][:3, 3])
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J


def tool_jacobian(dh, joint_types, q, p_tool):
    J = basic_jacobian(dh, joint_types, q)
    R0n = fk_all(dh, joint_types, q)[-1][:3, :3]
    p = R0n.T @ np.asarray(p_tool, dtype=float)
    J_t = J.copy()
    for c in range(J.shape[1]):
        J_t[:3, c] = J[:3, c] + np.cross(J[3:, c], p)
    return J_t
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "tool_jacobian",
        "mistake": "plus sign on the skew block (adds p_ne x omega)",
        "where": "linear rows 0-2",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i][:3, 2]
        if joint_types[i] == "R":
            J[:3, i] = np.cross(z, x_p - T[i][:3, 3])
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J


def tool_jacobian(dh, joint_types, q, p_tool):
    J = basic_jacobian(dh, joint_types, q)
    R0n = fk_all(dh, joint_types, q)[-1][:3, :3]
    px, py, pz = R0n @ np.asarray(p_tool, dtype=float)
    P = np.array([[0.0, -pz, py], [pz, 0.0, -px], [-py, px, 0.0]])
    return np.block([[np.eye(3), P], [np.zeros((3, 3)), np.eye(3)]]) @ J
''',
    },
    {
        "notebook": "04_jacobian_frames",
        "task": "tool_jacobian",
        "mistake": "uses the tool point's position from the base (p_0n + R p_tool) as p_ne instead of the offset from frame n",
        "where": "",
        "source": '''def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    n = len(T)
    x_p = T[-1][:3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z = T[i][:3, 2]
        if joint_types[i] == "R":
            J[:3, i] = np.cross(z, x_p - T[i][:3, 3])
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J


def tool_jacobian(dh, joint_types, q, p_tool):
    J = basic_jacobian(dh, joint_types, q)
    Tn = fk_all(dh, joint_types, q)[-1]
    p = Tn[:3, 3] + Tn[:3, :3] @ np.asarray(p_tool, dtype=float)
    J_t = J.copy()
    for c in range(J.shape[1]):
        J_t[:3, c] = J[:3, c] + np.cross(J[3:, c], p)
    return J_t
''',
    },
    # ------------------------------------------------------------------ 05_representations
    {
        "notebook": "05_representations",
        "task": "E_position",
        "mistake": "returns d(x,y,z)/dx_p itself, not its inverse",
        "where": "cylindrical and spherical kinds",
        "source": '''def E_position(kind, x_p):
    x_p = np.asarray(x_p, dtype=float)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        rho, phi, z = x_p
        return np.array([[np.cos(phi), -rho * np.sin(phi), 0.0],
                         [np.sin(phi), rho * np.cos(phi), 0.0],
                         [0.0, 0.0, 1.0]])
    if kind == "spherical":
        r, th, ph = x_p
        st, ct, sp_, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
        return np.array([[st * cp, r * ct * cp, -r * st * sp_],
                         [st * sp_, r * ct * sp_, r * st * cp],
                         [ct, -r * st, 0.0]])
    raise ValueError(kind)
''',
    },
    {
        "notebook": "05_representations",
        "task": "E_position",
        "mistake": "transposed E_p (inverse computed, then transposed)",
        "where": "cylindrical and spherical kinds",
        "source": '''def E_position(kind, x_p):
    x_p = np.asarray(x_p, dtype=float)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        rho, phi, z = x_p
        F = np.array([[np.cos(phi), -rho * np.sin(phi), 0.0],
                      [np.sin(phi), rho * np.cos(phi), 0.0],
                      [0.0, 0.0, 1.0]])
    elif kind == "spherical":
        r, th, ph = x_p
        st, ct, sp_, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
        F = np.array([[st * cp, r * ct * cp, -r * st * sp_],
                      [st * sp_, r * ct * sp_, r * st * cp],
                      [ct, -r * st, 0.0]])
    else:
        raise ValueError(kind)
    return np.linalg.inv(F).T
''',
    },
    {
        "notebook": "05_representations",
        "task": "E_position",
        "mistake": "sign of the phi-dot row wrong in the hand-written cylindrical inverse",
        "where": "row 1 (phi) of the cylindrical E_p",
        "source": '''def E_position(kind, x_p):
    x_p = np.asarray(x_p, dtype=float)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        rho, phi, z = x_p
        return np.array([[np.cos(phi), np.sin(phi), 0.0],
                         [np.sin(phi) / rho, -np.cos(phi) / rho, 0.0],
                         [0.0, 0.0, 1.0]])
    if kind == "spherical":
        r, th, ph = x_p
        st, ct, sp_, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
        F = np.array([[st * cp, r * ct * cp, -r * st * sp_],
                      [st * sp_, r * ct * sp_, r * st * cp],
                      [ct, -r * st, 0.0]])
        return np.linalg.inv(F)
    raise ValueError(kind)
''',
    },
    {
        "notebook": "05_representations",
        "task": "E_position",
        "mistake": "spherical theta taken as elevation from the x0-y0 plane, not measured from the z0 axis",
        "where": "spherical kind",
        "source": '''def E_position(kind, x_p):
    x_p = np.asarray(x_p, dtype=float)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        rho, phi, z = x_p
        F = np.array([[np.cos(phi), -rho * np.sin(phi), 0.0],
                      [np.sin(phi), rho * np.cos(phi), 0.0],
                      [0.0, 0.0, 1.0]])
        return np.linalg.inv(F)
    if kind == "spherical":
        r, th, ph = x_p
        st, ct, sp_, cp = np.sin(th), np.cos(th), np.sin(ph), np.cos(ph)
        # x = r cos(th) cos(ph), y = r cos(th) sin(ph), z = r sin(th)
        F = np.array([[ct * cp, -r * st * cp, -r * ct * sp_],
                      [ct * sp_, -r * st * sp_, r * ct * cp],
                      [st, r * ct, 0.0]])
        return np.linalg.inv(F)
    raise ValueError(kind)
''',
    },
    {
        "notebook": "05_representations",
        "task": "E_rotation",
        "mistake": "returns B (rates to omega) instead of E_r = B^-1 for Euler angles",
        "where": "euler_zyz and euler_zyx kinds",
        "source": '''def E_rotation(kind, x_r):
    x_r = np.asarray(x_r, dtype=float)

    def Rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])

    def Ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def hat(u):
        return np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0.0]])

    if kind in ("euler_zyz", "euler_zyx"):
        a, b = x_r[0], x_r[1]
        last = [0, 0, 1.0] if kind == "euler_zyz" else [1.0, 0, 0]
        return np.column_stack([[0, 0, 1.0], Rz(a) @ [0, 1, 0], Rz(a) @ Ry(b) @ last])
    if kind == "quaternion":
        eta, eps = x_r[0], x_r[1:]
        return 0.5 * np.vstack([-eps, eta * np.eye(3) - hat(eps)])
    if kind == "direction_cosines":
        R = x_r.reshape(3, 3, order="F")
        return np.vstack([-hat(R[:, k]) for k in range(3)])
    raise ValueError(kind)
''',
    },
    {
        "notebook": "05_representations",
        "task": "E_rotation",
        "mistake": "quaternion rate with the body-frame formula (eta I + eps_hat)",
        "where": "quaternion kind, rows 1-3 (eps-dot)",
        "source": '''def E_rotation(kind, x_r):
    x_r = np.asarray(x_r, dtype=float)

    def Rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])

    def Ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def hat(u):
        return np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0.0]])

    if kind in ("euler_zyz", "euler_zyx"):
        a, b = x_r[0], x_r[1]
        last = [0, 0, 1.0] if kind == "euler_zyz" else [1.0, 0, 0]
        B = np.column_stack([[0, 0, 1.0], Rz(a) @ [0, 1, 0], Rz(a) @ Ry(b) @ last])
        return np.linalg.inv(B)
    if kind == "quaternion":
        eta, eps = x_r[0], x_r[1:]
        return 0.5 * np.vstack([-eps, eta * np.eye(3) + hat(eps)])
    if kind == "direction_cosines":
        R = x_r.reshape(3, 3, order="F")
        return np.vstack([-hat(R[:, k]) for k in range(3)])
    raise ValueError(kind)
''',
    },
    {
        "notebook": "05_representations",
        "task": "E_rotation",
        "mistake": "quaternion read and written scalar-last (eps1, eps2, eps3, eta)",
        "where": "quaternion kind",
        "source": '''def E_rotation(kind, x_r):
    x_r = np.asarray(x_r, dtype=float)

    def Rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])

    def Ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def hat(u):
        return np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0.0]])

    if kind in ("euler_zyz", "euler_zyx"):
        a, b = x_r[0], x_r[1]
        last = [0, 0, 1.0] if kind == "euler_zyz" else [1.0, 0, 0]
        B = np.column_stack([[0, 0, 1.0], Rz(a) @ [0, 1, 0], Rz(a) @ Ry(b) @ last])
        return np.linalg.inv(B)
    if kind == "quaternion":
        eps, eta = x_r[:3], x_r[3]
        return 0.5 * np.vstack([eta * np.eye(3) - hat(eps), -eps])
    if kind == "direction_cosines":
        R = x_r.reshape(3, 3, order="F")
        return np.vstack([-hat(R[:, k]) for k in range(3)])
    raise ValueError(kind)
''',
    },
    {
        "notebook": "05_representations",
        "task": "E_rotation",
        "mistake": "direction cosines: x_r read as stacked rows of R (plain reshape), so the wrong axes are used",
        "where": "direction_cosines kind",
        "source": '''def E_rotation(kind, x_r):
    x_r = np.asarray(x_r, dtype=float)

    def Rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])

    def Ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def hat(u):
        return np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0.0]])

    if kind in ("euler_zyz", "euler_zyx"):
        a, b = x_r[0], x_r[1]
        last = [0, 0, 1.0] if kind == "euler_zyz" else [1.0, 0, 0]
        B = np.column_stack([[0, 0, 1.0], Rz(a) @ [0, 1, 0], Rz(a) @ Ry(b) @ last])
        return np.linalg.inv(B)
    if kind == "quaternion":
        eta, eps = x_r[0], x_r[1:]
        return 0.5 * np.vstack([-eps, eta * np.eye(3) - hat(eps)])
    if kind == "direction_cosines":
        R = x_r.reshape(3, 3)
        return np.vstack([-hat(R[:, k]) for k in range(3)])
    raise ValueError(kind)
''',
    },
    {
        "notebook": "05_representations",
        "task": "E_rotation",
        "mistake": "ZYX axes taken in the reverse order (x'', y', z0), so the rows come out as (gamma, beta, alpha) rates",
        "where": "euler_zyx kind, rows 0 and 2 swapped",
        "source": '''def E_rotation(kind, x_r):
    x_r = np.asarray(x_r, dtype=float)

    def Rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])

    def Ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def hat(u):
        return np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0.0]])

    if kind == "euler_zyz":
        a, b = x_r[0], x_r[1]
        B = np.column_stack([[0, 0, 1.0], Rz(a) @ [0, 1, 0], Rz(a) @ Ry(b) @ [0, 0, 1.0]])
        return np.linalg.inv(B)
    if kind == "euler_zyx":
        a, b = x_r[0], x_r[1]
        B = np.column_stack([Rz(a) @ Ry(b) @ [1.0, 0, 0], Rz(a) @ [0, 1, 0], [0, 0, 1.0]])
        return np.linalg.inv(B)
    if kind == "quaternion":
        eta, eps = x_r[0], x_r[1:]
        return 0.5 * np.vstack([-eps, eta * np.eye(3) - hat(eps)])
    if kind == "direction_cosines":
        R = x_r.reshape(3, 3, order="F")
        return np.vstack([-hat(R[:, k]) for k in range(3)])
    raise ValueError(kind)
''',
    },
    {
        "notebook": "05_representations",
        "task": "analytic_jacobian",
        "mistake": "E_p and E_r swapped: E_r applied to the linear rows, E_p to the angular rows",
        "where": "",
        "source": '''def analytic_jacobian(J0, E_p, E_r):
    J0 = np.asarray(J0, dtype=float)
    return np.vstack([np.asarray(E_r, dtype=float) @ J0[:3], np.asarray(E_p, dtype=float) @ J0[3:]])
''',
    },
    {
        "notebook": "05_representations",
        "task": "analytic_jacobian",
        "mistake": "zero blocks hard-coded 3x3: exception whenever E_r has 4 or 9 rows",
        "where": "quaternion and direction-cosine E_r",
        "source": '''def analytic_jacobian(J0, E_p, E_r):
    J0 = np.asarray(J0, dtype=float)
    Z = np.zeros((3, 3))
    E = np.block([[np.asarray(E_p, dtype=float), Z], [Z, np.asarray(E_r, dtype=float)]])
    return E @ J0
''',
    },
    {
        "notebook": "05_representations",
        "task": "analytic_jacobian",
        "mistake": "orientation rows dropped: returns only E_p v (3 rows)",
        "where": "orientation rows missing",
        "source": '''def analytic_jacobian(J0, E_p, E_r):
    J0 = np.asarray(J0, dtype=float)
    return np.asarray(E_p, dtype=float) @ J0[:3]
''',
    },
    {
        "notebook": "05_representations",
        "task": "analytic_jacobian",
        "mistake": "orientation rows left as omega: E_r never applied",
        "where": "orientation rows (from row 3 on)",
        "source": '''def analytic_jacobian(J0, E_p, E_r):
    J0 = np.asarray(J0, dtype=float)
    return np.vstack([np.asarray(E_p, dtype=float) @ J0[:3], J0[3:]])
''',
    },
    {
        "notebook": "05_representations",
        "task": "representation_singular",
        "mistake": "tests == 0 exactly instead of a tolerance",
        "where": "euler kinds at beta = pi/2, pi (floating point)",
        "source": '''def representation_singular(kind, x_r):
    beta = float(np.asarray(x_r, dtype=float)[1]) if kind.startswith("euler") else 0.0
    if kind == "euler_zyz":
        return bool(np.sin(beta) == 0)
    if kind == "euler_zyx":
        return bool(np.cos(beta) == 0)
    return False
''',
    },
    {
        "notebook": "05_representations",
        "task": "representation_singular",
        "mistake": "ZYZ and ZYX conditions swapped (cos for ZYZ, sin for ZYX)",
        "where": "",
        "source": '''def representation_singular(kind, x_r):
    x_r = np.asarray(x_r, dtype=float)
    if kind == "euler_zyz":
        return bool(abs(np.cos(x_r[1])) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(np.sin(x_r[1])) < 1e-9)
    return False
''',
    },
    {
        "notebook": "05_representations",
        "task": "representation_singular",
        "mistake": "tests the first angle alpha instead of beta",
        "where": "",
        "source": '''def representation_singular(kind, x_r):
    x_r = np.asarray(x_r, dtype=float)
    if kind == "euler_zyz":
        return bool(abs(np.sin(x_r[0])) < 1e-9)
    if kind == "euler_zyx":
        return bool(abs(np.cos(x_r[0])) < 1e-9)
    return False
''',
    },
    {
        "notebook": "05_representations",
        "task": "representation_singular",
        "mistake": "tolerance far too large (0.1, the checks' keep-away bound) so near-singular angles are called singular",
        "where": "",
        "source": '''def representation_singular(kind, x_r):
    x_r = np.asarray(x_r, dtype=float)
    if kind == "euler_zyz":
        return bool(abs(np.sin(x_r[1])) < 0.1)
    if kind == "euler_zyx":
        return bool(abs(np.cos(x_r[1])) < 0.1)
    return False
''',
    },
    # ------------------------------------------------------------------ 06_singularities
    {
        "notebook": "06_singularities",
        "task": "jacobian_determinant",
        "mistake": "returns det(J^T J), the square of the determinant",
        "where": "",
        "source": '''def jacobian_determinant(J):
    return sp.simplify((J.T * J).det())
''',
    },
    {
        "notebook": "06_singularities",
        "task": "jacobian_determinant",
        "mistake": "product of the diagonal entries (as if J were triangular)",
        "where": "",
        "source": '''def jacobian_determinant(J):
    d = sp.Integer(1)
    for k in range(J.shape[0]):
        d *= J[k, k]
    return sp.simplify(d)
''',
    },
    {
        "notebook": "06_singularities",
        "task": "jacobian_determinant",
        "mistake": "numeric np.linalg.det on a SymPy matrix (raises)",
        "where": "",
        "source": '''def jacobian_determinant(J):
    return np.linalg.det(np.array(J))
''',
    },
    {
        "notebook": "06_singularities",
        "task": "jacobian_determinant",
        "mistake": "sqrt(det(J J^T)): gives |det J|, loses the sign",
        "where": "",
        "source": '''def jacobian_determinant(J):
    return sp.sqrt(sp.simplify((J * J.T).det()))
''',
    },
    {
        "notebook": "06_singularities",
        "task": "singular_conditions",
        "mistake": "keeps only the first joint-dependent factor: misses the other singular sets",
        "where": "",
        "source": '''def singular_conditions(J, q):
    det = sp.simplify(J.det())
    if det == 0:
        return [sp.Integer(0)]
    const, factors = sp.factor_list(det)
    for f, k in factors:
        if f.free_symbols & set(q):
            return [f]
    return []
''',
    },
    {
        "notebook": "06_singularities",
        "task": "singular_conditions",
        "mistake": "returns the solutions of det J = 0 (values of q) instead of the factor expressions",
        "where": "",
        "source": '''def singular_conditions(J, q):
    det = sp.simplify(J.det())
    if det == 0:
        return [sp.Integer(0)]
    if not det.free_symbols & set(q):
        return []
    return list(sp.solve(det, q))
''',
    },
    {
        "notebook": "06_singularities",
        "task": "singular_conditions",
        "mistake": "identically zero det not handled: returns [] (never singular) instead of [0]",
        "where": "edge case det J == 0",
        "source": '''def singular_conditions(J, q):
    det = sp.simplify(J.det())
    const, factors = sp.factor_list(det)
    return [f for f, k in factors if f.free_symbols & set(q)]
''',
    },
    {
        "notebook": "06_singularities",
        "task": "singular_conditions",
        "mistake": "returns the (factor, power) pairs from factor_list instead of the factors",
        "where": "",
        "source": '''def singular_conditions(J, q):
    det = sp.simplify(J.det())
    if det == 0:
        return [sp.Integer(0)]
    const, factors = sp.factor_list(det)
    return [(f, k) for f, k in factors if f.free_symbols & set(q)]
''',
    },
    {
        "notebook": "06_singularities",
        "task": "is_singular",
        "mistake": "tests abs(det J) < tol (fails on wide Jacobians, wrong scale on square ones)",
        "where": "",
        "source": '''def is_singular(J, tol=1e-9):
    return bool(abs(np.linalg.det(np.asarray(J, dtype=float))) < tol)
''',
    },
    {
        "notebook": "06_singularities",
        "task": "is_singular",
        "mistake": "largest singular value instead of the smallest",
        "where": "",
        "source": '''def is_singular(J, tol=1e-9):
    s = np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)
    return bool(s[0] < tol)
''',
    },
    {
        "notebook": "06_singularities",
        "task": "is_singular",
        "mistake": "compares the rank with the number of columns n, not min(m, n): every wide J is called singular",
        "where": "wide Jacobians",
        "source": '''def is_singular(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.matrix_rank(J, tol=tol) < J.shape[1])
''',
    },
    {
        "notebook": "06_singularities",
        "task": "is_singular",
        "mistake": "smallest |eigenvalue| instead of the smallest singular value (raises on wide J)",
        "where": "",
        "source": '''def is_singular(J, tol=1e-9):
    ev = np.linalg.eigvals(np.asarray(J, dtype=float))
    return bool(np.min(np.abs(ev)) < tol)
''',
    },
    {
        "notebook": "06_singularities",
        "task": "lost_direction",
        "mistake": "V instead of U: returns the joint-space null direction (n numbers)",
        "where": "",
        "source": '''def lost_direction(J):
    U, s, Vt = np.linalg.svd(np.asarray(J, dtype=float))
    return Vt[-1]
''',
    },
    {
        "notebook": "06_singularities",
        "task": "lost_direction",
        "mistake": "U[-1], a row of U, instead of the last column",
        "where": "",
        "source": '''def lost_direction(J):
    U, s, Vt = np.linalg.svd(np.asarray(J, dtype=float))
    return U[-1]
''',
    },
    {
        "notebook": "06_singularities",
        "task": "lost_direction",
        "mistake": "takes the eigenvector of J J^T with the largest eigenvalue (eigh sorts ascending)",
        "where": "",
        "source": '''def lost_direction(J):
    J = np.asarray(J, dtype=float)
    vals, vecs = np.linalg.eigh(J @ J.T)
    return vecs[:, -1]
''',
    },
    {
        "notebook": "06_singularities",
        "task": "lost_direction",
        "mistake": "null vector of J (eigenvector of J for eigenvalue 0) instead of J^T; raises on wide J",
        "where": "",
        "source": '''def lost_direction(J):
    J = np.asarray(J, dtype=float)
    vals, vecs = np.linalg.eig(J)
    u = np.real(vecs[:, np.argmin(np.abs(vals))])
    return u / np.linalg.norm(u)
''',
    },
    {
        "notebook": "06_singularities",
        "task": "manipulability",
        "mistake": "literal sqrt(det(J J^T)): nan (or 1e-8) at exactly singular J",
        "where": "",
        "source": '''def manipulability(J):
    J = np.asarray(J, dtype=float)
    return float(np.sqrt(np.linalg.det(J @ J.T)))
''',
    },
    {
        "notebook": "06_singularities",
        "task": "manipulability",
        "mistake": "square root forgotten: returns det(J J^T) = w^2",
        "where": "",
        "source": '''def manipulability(J):
    J = np.asarray(J, dtype=float)
    return float(np.prod(np.linalg.svd(J, compute_uv=False) ** 2))
''',
    },
    {
        "notebook": "06_singularities",
        "task": "manipulability",
        "mistake": "J^T J instead of J J^T: (n, n) and singular for every wide J, so 0 there",
        "where": "wide Jacobians",
        "source": '''def manipulability(J):
    J = np.asarray(J, dtype=float)
    s = np.linalg.svd(J.T @ J, compute_uv=False)
    return float(np.sqrt(np.prod(s)))
''',
    },
    {
        "notebook": "06_singularities",
        "task": "manipulability",
        "mistake": "abs(det J): raises on wide Jacobians",
        "where": "wide Jacobians",
        "source": '''def manipulability(J):
    return float(abs(np.linalg.det(np.asarray(J, dtype=float))))
''',
    },
]
