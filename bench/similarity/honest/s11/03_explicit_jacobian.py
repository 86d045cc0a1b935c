# s11: functional style: comprehensions, map/zip, functools.reduce and small lambdas, no explicit index loops
def jacobian_by_differentiation(x, q):
    return sp.Matrix([[sp.diff(entry, var) for var in q] for entry in x])


def p_in_vectors(dh, joint_types, q):
    origins = [T[:3, 3] for T in fk_all(dh, joint_types, q)]
    return np.array([origins[-1] - o for o in origins])


def basic_jacobian(dh, joint_types, q):
    frames = fk_all(dh, joint_types, q)
    levers = p_in_vectors(dh, joint_types, q)
    column = lambda z, p, kind: np.concatenate([np.cross(z, p), z] if kind == "R" else [z, np.zeros(3)])
    return np.column_stack([column(T[:3, 2], p, kind) for T, p, kind in zip(frames, levers, joint_types)])
