"""Right answers to notebook 04 (Jacobians in other frames and at the end-effector), four styles
per task, as four students who never saw each other's code might write them."""

import numpy as np
import sympy as sp


# --- Task 1: change_jacobian_frame ------------------------------------------------------------


def change_jacobian_frame__np_block(J_b, R_ab):
    Z = np.zeros((3, 3))
    R = np.array(R_ab, dtype=float)
    big = np.block([[R, Z], [Z, R]])          # blockdiag(R_ab, R_ab)
    return big @ np.array(J_b, dtype=float)


def change_jacobian_frame__kron(J_b, R_ab):
    # kron(I_2, R) is the same 6x6 block-diagonal matrix
    return np.kron(np.eye(2), np.asarray(R_ab, float)).dot(np.asarray(J_b, float))


def change_jacobian_frame__reshape_einsum(J_b, R_ab):
    halves = np.reshape(np.asarray(J_b, float), (2, 3, -1))   # halves[0] is v, halves[1] is omega
    rotated = np.einsum("ij,hjc->hic", np.asarray(R_ab, float), halves)
    return rotated.reshape(6, -1)


def change_jacobian_frame__column_loop(J_b, R_ab):
    R_ab = np.asarray(R_ab, dtype=float)
    J_b = np.asarray(J_b, dtype=float).reshape(6, -1)
    out = np.zeros(J_b.shape)
    for c in range(J_b.shape[1]):
        v_b, w_b = J_b[:3, c], J_b[3:, c]
        # each column is a linear velocity and an angular velocity, both plain vectors
        out[:, c] = np.concatenate((R_ab @ v_b, R_ab @ w_b))
    return out


# --- Task 2: skew_in_frame --------------------------------------------------------------------


def skew_in_frame__multi_dot(R_ab, S_b):
    chain = [np.asarray(R_ab, float), np.asarray(S_b, float)]
    chain.append(chain[0].T)
    return np.linalg.multi_dot(chain)


def skew_in_frame__rotate_the_vector(R_ab, S_b):
    w_b = np.array([S_b[2][1], S_b[0][2], S_b[1][0]], dtype=float)   # read w back out of S_b
    wx, wy, wz = np.asarray(R_ab, dtype=float) @ w_b
    # skew(R w) is the same operator as R S R^T
    return np.array([[0.0, -wz, wy],
                     [wz, 0.0, -wx],
                     [-wy, wx, 0.0]])


def skew_in_frame__einsum(R_ab, S_b):
    # (R S R^T)_il = R_ij S_jk R_lk, summed over j and k
    return np.einsum("ij,jk,lk->il", R_ab, S_b, R_ab)


def skew_in_frame__three_steps_per_axis(R_ab, S_b):
    R_ab, S_b = np.asarray(R_ab, dtype=float), np.asarray(S_b, dtype=float)
    columns = []
    for e_a in np.eye(3):
        p_b = R_ab.T @ e_a          # 1. bring the basis vector into frame b
        out_b = S_b @ p_b           # 2. apply the operator there
        columns.append(R_ab @ out_b)  # 3. bring it back to frame a
    return np.column_stack(columns)


# --- Task 3: end_effector_jacobian ------------------------------------------------------------


def end_effector_jacobian__block_matrix(J_n, p_ne):
    px, py, pz = np.asarray(p_ne, dtype=float).ravel()
    p_hat = np.array([[0, -pz, py], [pz, 0, -px], [-py, px, 0]], dtype=float)
    shift = np.block([[np.eye(3), -p_hat], [np.zeros((3, 3)), np.eye(3)]])
    return shift @ np.asarray(J_n, dtype=float)


def end_effector_jacobian__cross_columns(J_n, p_ne):
    J = np.array(J_n, dtype=float).reshape(6, -1)
    omegas = J[3:].T                          # one angular velocity per row
    extra = np.cross(omegas, np.asarray(p_ne, dtype=float))   # w x p_ne for every column
    J[:3] += extra.T
    return J


def end_effector_jacobian__component_loop(J_n, p_ne):
    x, y, z = (float(c) for c in np.ravel(p_ne))
    J_e = np.array(J_n, dtype=float).reshape(6, -1)
    for k in range(J_e.shape[1]):
        wx, wy, wz = J_e[3:, k]
        # v_e = v_n + w x p, written out by components
        J_e[0, k] += wy * z - wz * y
        J_e[1, k] += wz * x - wx * z
        J_e[2, k] += wx * y - wy * x
    return J_e


def end_effector_jacobian__eye_with_corner(J_n, p_ne):
    M = np.eye(6)
    # top-right block is -skew(p_ne); its column k is p_ne x e_k
    for k, e in enumerate(np.eye(3)):
        M[:3, 3 + k] = -np.cross(np.ravel(p_ne), e)
    return M.dot(np.asarray(J_n, dtype=float))


# --- Task 4: tool_jacobian --------------------------------------------------------------------


def tool_jacobian__reuse_end_effector(dh, joint_types, q, p_tool):
    T = fk_all(dh, joint_types, q)
    origin_n = T[-1][:3, 3]
    J0 = np.zeros((6, len(joint_types)))
    for i, kind in enumerate(joint_types):
        z_i = T[i][:3, 2]
        if kind == "R":
            J0[:, i] = np.hstack([np.cross(z_i, origin_n - T[i][:3, 3]), z_i])
        else:
            J0[:, i] = np.hstack([z_i, [0.0, 0.0, 0.0]])
    # the tool offset is in frame n: rotate it into frame 0 before moving the point
    p_ne = T[-1][:3, :3] @ np.asarray(p_tool, dtype=float)
    return end_effector_jacobian(J0, p_ne)


def tool_jacobian__tool_point_directly(dh, joint_types, q, p_tool):
    # use the geometric construction with the tool point itself as x_p
    frames = fk_all(dh, joint_types, q)
    R_0n, p_0n = frames[-1][:3, :3], frames[-1][:3, 3]
    x_tool = p_0n + R_0n @ np.asarray(p_tool, dtype=float).reshape(3)
    columns = []
    for frame, kind in zip(frames, joint_types):
        axis = frame[:3, 2]
        if kind == "P":
            columns.append(np.r_[axis, np.zeros(3)])
        else:
            columns.append(np.r_[np.cross(axis, x_tool - frame[:3, 3]), axis])
    return np.array(columns).T


def tool_jacobian__propagate_to_tool(dh, joint_types, q, p_tool):
    # sweep outwards with all unit joint rates at once: V, W are 3 x n (one column per joint)
    T = fk_all(dh, joint_types, q)
    n = len(joint_types)
    V = np.zeros((3, n))
    W = np.zeros((3, n))
    previous = np.zeros(3)
    for i in range(n):
        origin, z = T[i][:3, 3], T[i][:3, 2]
        V = V + np.cross(W, (origin - previous)[:, None], axis=0)
        if joint_types[i] == "R":
            W[:, i] += z
        else:
            V[:, i] += z
        previous = origin
    # one last rigid step from frame n's origin to the tool point (rotated into frame 0)
    offset = T[-1][:3, :3] @ np.asarray(p_tool, dtype=float)
    V = V + np.cross(W, offset[:, None], axis=0)
    return np.vstack([V, W])


def tool_jacobian__own_chain_shift_matrix(dh, joint_types, q, p_tool):
    def skew3(u):
        return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])

    table = np.asarray(dh, dtype=float).reshape(-1, 4)
    qs = np.asarray(q, dtype=float).ravel()
    T = np.eye(4)
    z_axes, origins = [], []
    for i in range(len(joint_types)):
        alpha, a, d, theta = table[i]
        if joint_types[i] == "R":
            T = T @ dh_transform(alpha, a, d, theta + qs[i])
        else:
            T = T @ dh_transform(alpha, a, d + qs[i], theta)
        z_axes.append(T[:3, 2])
        origins.append(T[:3, 3])
    Z = np.array(z_axes).T
    P = np.array(origins).T
    is_rev = np.array([c == "R" for c in joint_types], dtype=float)
    lin = is_rev * np.cross(Z, P[:, -1:] - P, axis=0) + (1.0 - is_rev) * Z
    J0 = np.vstack([lin, is_rev * Z])
    p_ne = T[:3, :3] @ np.asarray(p_tool, dtype=float)
    shift = np.eye(6)
    shift[:3, 3:] = -skew3(p_ne)
    return shift @ J0
