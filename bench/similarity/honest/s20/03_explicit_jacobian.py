# s20: vectorizer: masks, lookup tables, broadcasting over stacks, cumulative sums; no per-element Python arithmetic
def jacobian_by_differentiation(x, q):
    x, q = list(sp.Matrix(x)), list(q)
    flat = [sp.diff(e, v) for v in q for e in x]          # variable-major
    return sp.Matrix(len(q), len(x), flat).T


def p_in_vectors(dh, joint_types, q):
    origins = fk_all(dh, joint_types, q)[:, :3, 3]
    return origins[-1:] - origins


def basic_jacobian(dh, joint_types, q):
    z = fk_all(dh, joint_types, q)[:, :3, 2]
    revolute = (np.array(list(joint_types)) == "R")[:, None]
    linear = np.where(revolute, np.cross(z, p_in_vectors(dh, joint_types, q)), z)
    angular = np.where(revolute, z, 0.0)
    return np.hstack([linear, angular]).T
