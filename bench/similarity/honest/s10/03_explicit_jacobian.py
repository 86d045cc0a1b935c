# s10: functional style: comprehensions, map/zip/reduce, np.stack, and the .dot method instead of @
def jacobian_by_differentiation(x, q):
    q = list(q)
    return sp.Matrix([[entry.diff(s) for s in q] for entry in x]).reshape(len(x), len(q))


def p_in_vectors(dh, joint_types, q):
    frames = fk_all(dh, joint_types, q)
    tip = frames[-1][:3, 3]
    return np.stack(list(map(lambda T: tip - T[:3, 3], frames)))


def basic_jacobian(dh, joint_types, q):
    frames = fk_all(dh, joint_types, q)
    eps = np.zeros((3, 3, 3))
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        eps[i, j, k], eps[i, k, j] = 1.0, -1.0
    z = frames[:, :3, 2]
    lin = np.einsum("ijk,nj,nk->ni", eps, z, p_in_vectors(dh, joint_types, q))
    revolute = np.array([t == "R" for t in joint_types], dtype=float)[:, None]
    return np.concatenate([revolute * lin + (1 - revolute) * z, revolute * z], axis=1).T
