"""Right answers to notebook 02 (velocity propagation), four styles per task, as four different
students would write them."""

import numpy as np
import sympy as sp


# --- propagate_velocities --------------------------------------------------------------------


def propagate_velocities__base_frame(dh, joint_types, q, qd):
    # work in frame 0 with the poses from fk_all, and only at the end write each result in its own frame
    T = fk_all(dh, joint_types, q)
    rates = np.asarray(qd, dtype=float).ravel()
    w0 = np.zeros(3)  # base at rest
    v0 = np.zeros(3)
    p_prev = np.zeros(3)
    omega_out, v_out = [], []
    for Ti, kind, rate in zip(T, joint_types, rates):
        R0i, p_i = Ti[:3, :3], Ti[:3, 3]
        z_i = R0i[:, 2]
        v0 = v0 + np.cross(w0, p_i - p_prev)  # carried along by the previous link
        if kind == "R":
            w0 = w0 + rate * z_i
        else:
            v0 = v0 + rate * z_i
        p_prev = p_i
        omega_out.append(R0i.T @ w0)
        v_out.append(R0i.T @ v0)
    return np.array(omega_out), np.array(v_out)


def propagate_velocities__recursive(dh, joint_types, q, qd):
    import math

    table = [[float(x) for x in row] for row in dh]
    q = [float(x) for x in q]
    qd = [float(x) for x in qd]

    def link(i, w, v):
        # frame i -> frame i+1 (0-based), Craig's modified DH rotation and offset written out
        alpha, a, d, theta = table[i]
        if joint_types[i] == "R":
            theta += q[i]
        else:
            d += q[i]
        ca, sa = math.cos(alpha), math.sin(alpha)
        ct, st = math.cos(theta), math.sin(theta)
        R = np.array([[ct, -st, 0.0], [st * ca, ct * ca, -sa], [st * sa, ct * sa, ca]])
        P = np.array([a, -sa * d, ca * d])
        w_new = R.T.dot(w)
        v_new = R.T.dot(v + np.cross(w, P))
        if joint_types[i] == "R":
            w_new[2] += qd[i]  # z of the new frame is (0, 0, 1)
        else:
            v_new[2] += qd[i]
        if i + 1 == len(table):
            return [w_new], [v_new]
        ws, vs = link(i + 1, w_new, v_new)
        return [w_new] + ws, [v_new] + vs

    ws, vs = link(0, np.zeros(3), np.zeros(3))
    return np.vstack(ws), np.vstack(vs)


def propagate_velocities__twist_adjoint(dh, joint_types, q, qd):
    rows = np.array(dh, dtype=float)
    n = rows.shape[0]
    twists = np.zeros((n, 6))  # row i: [v, w] of frame i+1 in its own coordinates
    V = np.zeros(6)
    for i in range(n):
        kind = joint_types[i]
        shift = np.zeros(4)
        shift[3 if kind == "R" else 2] = q[i]
        T = dh_transform(*(rows[i] + shift))
        Rt, P = T[:3, :3].T, T[:3, 3]
        P_hat = np.array([[0, -P[2], P[1]], [P[2], 0, -P[0]], [-P[1], P[0], 0]])
        # twist transform: v' = R^T v - R^T P^ w, w' = R^T w
        Ad = np.block([[Rt, -Rt @ P_hat], [np.zeros((3, 3)), Rt]])
        V = Ad @ V
        V[5 if kind == "R" else 2] += qd[i]
        twists[i] = V
    return twists[:, 3:], twists[:, :3]


def propagate_velocities__vectorised_cumsum(dh, joint_types, q, qd):
    frames = fk_all(dh, joint_types, q)
    Rs, origins = frames[:, :3, :3], frames[:, :3, 3]
    axes = Rs[:, :, 2]
    rate = np.asarray(qd, dtype=float).reshape(-1, 1)
    revolute = np.array([[c == "R"] for c in joint_types])
    spin = np.where(revolute, rate * axes, 0.0)  # each joint's own contribution, in frame 0
    slide = np.where(revolute, 0.0, rate * axes)
    w = np.cumsum(spin, axis=0)
    # v_i = sum_j<=i slide_j + spin_j x (o_i - o_j)
    v = np.cumsum(slide, axis=0) + np.cross(w, origins) - np.cumsum(np.cross(spin, origins), axis=0)
    # R_0i^T applied to every row at once
    return np.einsum("kji,kj->ki", Rs, w), np.einsum("kji,kj->ki", Rs, v)


# --- tip_twist -------------------------------------------------------------------------------


def tip_twist__block_rotation(dh, joint_types, q, qd):
    w_n, v_n = (arr[-1] for arr in propagate_velocities(dh, joint_types, q, qd))
    R = fk_all(dh, joint_types, q)[-1, :3, :3]
    big = np.kron(np.eye(2), R)  # diag(R, R) rotates both halves of the twist
    return big @ np.hstack([v_n, w_n])


def tip_twist__base_loop(dh, joint_types, q, qd):
    T = np.eye(4)
    w = np.zeros(3)
    v = np.zeros(3)
    for row, kind, qi, qdi in zip(np.asarray(dh, dtype=float), joint_types, q, qd):
        alpha, a, d, theta = row
        if kind == "R":
            theta = theta + qi
        else:
            d = d + qi
        T_next = T @ dh_transform(alpha, a, d, theta)
        v = v + np.cross(w, T_next[:3, 3] - T[:3, 3])
        if kind == "R":
            w = w + qdi * T_next[:3, 2]
        else:
            v = v + qdi * T_next[:3, 2]
        T = T_next
    return np.r_[v, w]


def tip_twist__jacobian_columns(dh, joint_types, q, qd):
    frames = fk_all(dh, joint_types, q)
    n = len(frames)
    tip = frames[n - 1][:3, 3]
    J = np.zeros((6, n))
    for j in range(n):
        z = frames[j][:3, 2]
        if joint_types[j] == "R":
            J[:3, j] = np.cross(z, tip - frames[j][:3, 3])
            J[3:, j] = z
        else:
            J[:3, j] = z
    return J @ np.asarray(qd, dtype=float)


def tip_twist__spatial_twist(dh, joint_types, q, qd):
    poses = fk_all(dh, joint_types, q)
    screws = []
    for pose, kind in zip(poses, joint_types):
        z, p = pose[:3, 2], pose[:3, 3]
        screws.append(np.r_[np.cross(p, z), z] if kind == "R" else np.r_[z, 0.0, 0.0, 0.0])
    v_s, w = np.split(np.array(screws).T @ np.ravel(qd), 2)
    # v_s is the velocity of the body point now at the base origin; shift it to frame n's origin
    return np.concatenate((v_s + np.cross(w, poses[-1][:3, 3]), w))
