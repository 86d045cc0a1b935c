"""Answers a student with typical mistakes might hand in, for the demo's "typical mistakes" student.

Each entry replaces one answer cell of a solved notebook. They are written as a student would
write them, each with one of the mistakes the grader recognises (or a plain bug).
"""

MISTAKES = {
    "01_rigid_motion": {
        "skew": '''
def skew(w):
    w1, w2, w3 = w
    # signs swapped: this is the transpose of the cross-product matrix
    return np.array([[0.0, w3, -w2], [-w3, 0.0, w1], [w2, -w1, 0.0]])
''',
        "point_velocity_in_base": '''
def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R_ba, v_a, omega, p_a = (np.asarray(x, dtype=float) for x in (R_ba, v_a, omega, p_a))
    v_rel = np.zeros(3) if v_rel_a is None else R_ba @ np.asarray(v_rel_a, dtype=float)
    return v_a + v_rel + np.cross(omega, p_a)   # forgot to rotate p_a into B
''',
    },
    "02_velocity_propagation": {
        "tip_twist": '''
def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    return np.concatenate([v[-1], omega[-1]])   # still in frame n
''',
    },
    "03_explicit_jacobian": {
        "basic_jacobian": '''
def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    p_n = T[-1][:3, 3]
    cols = []
    for i, kind in enumerate(joint_types):
        z, p_i = T[i][:3, 2], T[i][:3, 3]
        if kind == "R":
            cols.append(np.concatenate([z, np.cross(z, p_n - p_i)]))   # [w; v]: rows swapped
        else:
            cols.append(np.concatenate([np.zeros(3), z]))
    return np.array(cols).T
''',
    },
    "04_jacobian_frames": {
        "end_effector_jacobian": '''
def end_effector_jacobian(J_n, p_ne):
    J_n = np.asarray(J_n, dtype=float).reshape(6, -1)
    p = np.asarray(p_ne, dtype=float)
    P = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    return np.vstack([J_n[:3] + P @ J_n[3:], J_n[3:]])   # + instead of -
''',
    },
    "05_representations": {
        "E_rotation": None,  # left unanswered: still raises NotImplementedError
    },
    "06_singularities": {
        "manipulability": '''
def manipulability(J):
    J = np.asarray(J, dtype=float)
    return float(np.sqrt(np.linalg.det(J @ J.T)))   # NaN where det(J J^T) rounds below zero
''',
        "lost_direction": '''
def lost_direction(J):
    U, s, Vt = np.linalg.svd(np.asarray(J, dtype=float))
    return Vt[-1]   # a joint-space direction, not a task-space one
''',
    },
}
