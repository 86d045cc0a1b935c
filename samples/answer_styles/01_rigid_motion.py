"""Right answers to notebook 01 (skew matrices and rigid motion), four styles per task, as four
different students would write them."""

import numpy as np
import sympy as sp


# --- skew ------------------------------------------------------------------------------------


def skew__by_cross(w):
    # column j of the matrix is what it does to the unit vector e_j, i.e. w x e_j
    return np.column_stack([np.cross(w, e) for e in np.eye(3)])


def skew__zeros_and_assign(w):
    w = np.asarray(w, dtype=float).flatten()
    S = np.zeros((3, 3))
    S[0, 1] = -w[2]
    S[0, 2] = w[1]
    S[1, 0] = w[2]
    S[1, 2] = -w[0]
    S[2, 0] = -w[1]
    S[2, 1] = w[0]
    return S


def skew__generators(w):
    # hat(w) = w1*Gx + w2*Gy + w3*Gz, the generators of rotations about x, y and z
    Gx = np.array([[0, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)
    Gy = np.array([[0, 0, 1], [0, 0, 0], [-1, 0, 0]], dtype=float)
    Gz = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 0]], dtype=float)
    x, y, z = [float(c) for c in w]
    return x * Gx + y * Gy + z * Gz


def skew__upper_minus_transpose(w):
    a, b, c = map(float, w)
    # only fill the part above the diagonal, the rest follows from S = -S^T
    upper = np.triu([[0.0, -c, b], [0.0, 0.0, -a], [0.0, 0.0, 0.0]])
    return upper - upper.T


# --- unskew ----------------------------------------------------------------------------------


def unskew__flat_index(S):
    # row-major positions of S[2,1], S[0,2], S[1,0] in the 9 entries
    return np.ravel(S)[[7, 2, 3]].astype(float)


def unskew__cyclic_loop(S):
    # w_i sits in row i+2, column i+1 (indices mod 3)
    return np.array([float(S[(i + 2) % 3][(i + 1) % 3]) for i in range(3)])


def unskew__frobenius_projection(S):
    M = np.array(S, dtype=float)
    basis = [
        np.array([[0, 0, 0], [0, 0, -1], [0, 1, 0]]),
        np.array([[0, 0, 1], [0, 0, 0], [-1, 0, 0]]),
        np.array([[0, -1, 0], [1, 0, 0], [0, 0, 0]]),
    ]
    # each generator has squared Frobenius norm 2, and they are orthogonal
    return np.array([np.trace(G.T @ M) / 2 for G in basis])


def unskew__levi_civita(S):
    eps = np.zeros((3, 3, 3))
    for a, b, c in [(0, 1, 2), (1, 2, 0), (2, 0, 1)]:
        eps[a, b, c] = 1.0
        eps[a, c, b] = -1.0
    # S_ij = -eps_ijk w_k  =>  w_k = -1/2 eps_ijk S_ij
    return -0.5 * np.einsum("ijk,ij->k", eps, np.asarray(S, dtype=float))


# --- point_velocity --------------------------------------------------------------------------


def point_velocity__skew_matrix(v_a, omega, p, v_rel=None):
    if v_rel is None:
        v_rel = [0.0, 0.0, 0.0]
    return np.asarray(v_a, float) + np.asarray(v_rel, float) + skew(omega) @ np.asarray(p, float)


def point_velocity__components(v_a, omega, p, v_rel=None):
    wx, wy, wz = omega
    px, py, pz = p
    ux, uy, uz = (0.0, 0.0, 0.0) if v_rel is None else v_rel
    vx, vy, vz = v_a
    return np.array([
        vx + ux + wy * pz - wz * py,
        vy + uy + wz * px - wx * pz,
        vz + uz + wx * py - wy * px,
    ], dtype=float)


def point_velocity__terms_sum(v_a, omega, p, v_rel=None):
    terms = [np.asarray(v_a, dtype=float), np.cross(omega, p)]
    if v_rel is not None:
        terms.append(np.asarray(v_rel, dtype=float))
    return np.sum(terms, axis=0)


def point_velocity__index_loop(v_a, omega, p, v_rel=None):
    result = np.empty(3)
    for i in range(3):
        j = (i + 1) % 3
        k = (i + 2) % 3
        spin = omega[j] * p[k] - omega[k] * p[j]
        slide = 0.0 if v_rel is None else v_rel[i]
        result[i] = v_a[i] + slide + spin
    return result


# --- point_velocity_in_base ------------------------------------------------------------------


def point_velocity_in_base__via_frame_a(R_ba, v_a, omega, p_a, v_rel_a=None):
    # do the whole computation in A, where p_a and v_rel_a already live, then rotate back to B
    def into_a(vec_b):
        return np.dot(vec_b, R_ba)  # row vector times R == R^T times the vector

    v_in_a = point_velocity(into_a(v_a), into_a(omega), p_a, v_rel_a)
    return np.dot(R_ba, v_in_a)


def point_velocity_in_base__skew_matrix(R_ba, v_a, omega, p_a, v_rel_a=None):
    w1, w2, w3 = np.asarray(omega, dtype=float)
    W = np.array([[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]])
    R = np.array(R_ba, dtype=float)
    rel = np.zeros(3) if v_rel_a is None else np.array(v_rel_a, dtype=float)
    # omega x (R p) = W R p
    return np.array(v_a, dtype=float) + R @ rel + W @ R @ np.array(p_a, dtype=float)


def point_velocity_in_base__axis_columns(R_ba, v_a, omega, p_a, v_rel_a=None):
    R = np.asarray(R_ba, dtype=float)
    # the columns of R_ba are A's axes written in B: a vector in A is a mix of those columns
    def to_b(vec):
        return sum(vec[k] * R[:, k] for k in range(3))

    p_b = to_b(p_a)
    out = np.asarray(v_a, dtype=float) + np.cross(omega, p_b)
    if v_rel_a is not None:
        out = out + to_b(v_rel_a)
    return out


def point_velocity_in_base__stacked_matmul(R_ba, v_a, omega, p_a, v_rel_a=None):
    rel = [0, 0, 0] if v_rel_a is None else v_rel_a
    both = np.asarray(R_ba, float) @ np.column_stack((p_a, rel)).astype(float)  # rotate both at once
    p_b, rel_b = both.T
    return np.add(v_a, rel_b) + np.cross(omega, p_b)
