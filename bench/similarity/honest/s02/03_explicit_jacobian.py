# s02: terse vectorised numpy, one-liners, np.cross / np.block / broadcasting, @ everywhere
def jacobian_by_differentiation(x, q):
    return sp.Matrix(x).jacobian(sp.Matrix(list(q)))


def p_in_vectors(dh, joint_types, q):
    p = fk_all(dh, joint_types, q)[:, :3, 3]
    return p[-1] - p


def basic_jacobian(dh, joint_types, q):
    T = fk_all(dh, joint_types, q)
    z, rev = T[:, :3, 2], np.array([t == "R" for t in joint_types])[:, None]
    return np.vstack([np.where(rev, np.cross(z, T[-1, :3, 3] - T[:, :3, 3]), z).T, (rev * z).T])
