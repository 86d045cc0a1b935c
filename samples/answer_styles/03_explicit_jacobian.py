"""Right answers to notebook 03 (the explicit Jacobian and the p_in trick), four styles per task,
as four students who never saw each other's code might write them."""

import numpy as np
import sympy as sp


# --- Task 1: jacobian_by_differentiation ------------------------------------------------------


def jacobian_by_differentiation__entry_loop(x, q):
    rows, cols = len(x), len(q)
    J = sp.zeros(rows, cols)
    for r in range(rows):
        for c in range(cols):
            # partial of the r-th coordinate with respect to the c-th joint variable
            J[r, c] = sp.diff(x[r], q[c])
    return J


def jacobian_by_differentiation__row_comprehension(x, q):
    # one row per expression, one derivative per symbol
    return sp.Matrix([[expr.diff(var) for var in q] for expr in list(x)])


def jacobian_by_differentiation__sympy_method(x, q):
    column = x if x.shape[1] == 1 else x.T   # accept a row vector too
    # SymPy knows how to do this already
    return column.jacobian(q)


def jacobian_by_differentiation__stacked_columns(x, q):
    # column c is the whole vector x differentiated by q[c]
    x_col = sp.Matrix(x)
    columns = [x_col.diff(joint) for joint in q]
    return sp.Matrix.hstack(*columns)


# --- Task 2: p_in_vectors ---------------------------------------------------------------------


def p_in_vectors__frame_loop(dh, joint_types, q):
    frames = fk_all(dh, joint_types, q)
    x_p = frames[len(frames) - 1][0:3, 3]
    rows = []
    for T_0i in frames:
        p_0i = T_0i[0:3, 3]
        rows.append(x_p - p_0i)
    return np.array(rows)


def p_in_vectors__homogeneous_points(dh, joint_types, q):
    table = np.asarray(dh, dtype=float).reshape(-1, 4)
    angles = np.asarray(q, dtype=float).ravel()
    origin = np.array([0.0, 0.0, 0.0, 1.0])   # the origin of a frame, as a homogeneous point
    T = np.eye(4)
    points = []
    for k in range(len(joint_types)):
        alpha, a, d, theta = table[k]
        if joint_types[k] == "P":
            d += angles[k]
        else:
            theta += angles[k]
        T = T.dot(dh_transform(alpha, a, d, theta))
        points.append(T.dot(origin)[:3])
    tip = points[-1]
    return np.array([tip - pt for pt in points])


def p_in_vectors__rotation_recursion(dh, joint_types, q):
    # no 4x4 matrices: keep R_0i and p_0i apart and update them row by row
    def rot_x(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    def rot_z(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    table = np.asarray(dh, dtype=float).reshape(-1, 4)
    qv = np.asarray(q, dtype=float).ravel()
    R = np.eye(3)
    p = np.zeros(3)
    origins = np.zeros((len(joint_types), 3))
    for i, kind in enumerate(joint_types):
        alpha, a, d, theta = table[i]
        theta = theta + qv[i] if kind == "R" else theta
        d = d + qv[i] if kind == "P" else d
        # frame i's origin seen from frame i-1: a along x, then d along the twisted z
        p = p + R @ np.array([a, -np.sin(alpha) * d, np.cos(alpha) * d])
        R = R @ rot_x(alpha) @ rot_z(theta)
        origins[i] = p
    return origins[-1][None, :] - origins


def p_in_vectors__relative_transforms(dh, joint_types, q):
    stack = list(fk_all(dh, joint_types, q))
    T_0n = stack[-1]
    result = []
    for T_0i in stack:
        # where frame n's origin is as seen from frame i, then rotated back into frame 0
        T_in = np.linalg.inv(T_0i) @ T_0n
        result.append(T_0i[:3, :3] @ T_in[:3, 3])
    return np.vstack(result)


# --- Task 3: basic_jacobian -------------------------------------------------------------------


def basic_jacobian__masked_vectorised(dh, joint_types, q):
    levers = p_in_vectors(dh, joint_types, q)
    axes = fk_all(dh, joint_types, q)[:, :3, 2]     # z_i of every frame, one per row
    revolute = (np.array(list(joint_types)) == "R")[:, None]
    linear = np.where(revolute, np.cross(axes, levers), axes)
    angular = axes * revolute
    return np.vstack((linear.T, angular.T))


def basic_jacobian__skew_columns(dh, joint_types, q):
    def hat(w):
        return np.array([[0, -w[2], w[1]],
                         [w[2], 0, -w[0]],
                         [-w[1], w[0], 0]])

    poses = fk_all(dh, joint_types, q)
    end = poses[-1][:3, 3]
    cols = []
    for pose, jt in zip(poses, joint_types):
        z_i = pose[:3, 2]
        if jt == "P":
            col = np.concatenate([z_i, np.zeros(3)])
        else:
            col = np.concatenate([hat(z_i) @ (end - pose[:3, 3]), z_i])
        cols.append(col)
    return np.column_stack(cols)


def basic_jacobian__epsilon_formula(dh, joint_types, q):
    # walk the chain myself with dh_transform, then use J_i = [eps z + (1-eps) z x p; (1-eps) z]
    rows = np.asarray(dh, dtype=float).reshape(-1, 4)
    joints = np.asarray(q, dtype=float).reshape(-1)
    zs, ps = [], []
    T = np.eye(4)
    for row, kind, value in zip(rows, joint_types, joints):
        extra = np.array([0.0, 0.0, value, 0.0]) if kind == "P" else np.array([0.0, 0.0, 0.0, value])
        T = T @ dh_transform(*(row + extra))
        zs.append(T[:3, 2].copy())
        ps.append(T[:3, 3].copy())
    x_p = ps[-1]
    J = []
    for z, p, kind in zip(zs, ps, joint_types):
        eps = 1.0 if kind == "P" else 0.0
        top = eps * z + (1 - eps) * np.cross(z, x_p - p)
        bottom = (1 - eps) * z
        J.append(list(top) + list(bottom))
    return np.array(J).T


def basic_jacobian__unit_rate_propagation(dh, joint_types, q):
    # column j = velocity of frame n's origin when only joint j turns at unit rate,
    # found by sweeping v and w outwards link by link as in notebook 02
    frames = fk_all(dh, joint_types, q)
    n = len(joint_types)
    J = np.empty((6, n))
    for j in range(n):
        rates = np.eye(n)[j]
        v, w = np.zeros(3), np.zeros(3)
        prev = np.zeros(3)
        for i in range(n):
            here, z = frames[i][:3, 3], frames[i][:3, 2]
            v = v + np.cross(w, here - prev)
            if joint_types[i] == "R":
                w = w + rates[i] * z
            else:
                v = v + rates[i] * z
            prev = here
        J[:3, j], J[3:, j] = v, w
    return J
