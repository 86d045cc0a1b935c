# s06: defensive programmer: np.asarray with dtype, shape checks, asserts and ValueErrors before any maths
def skew(w):
    w = np.asarray(w, dtype=np.float64)
    if w.size != 3:
        raise ValueError(f"skew needs a 3-vector, got shape {w.shape}")
    w = w.reshape(3)
    S = np.cross(w, np.eye(3)).T  # column j is w x e_j
    assert np.allclose(S, -S.T), "a cross-product matrix must be skew-symmetric"
    return S


def unskew(S):
    S = np.asarray(S, dtype=np.float64)
    if S.shape != (3, 3):
        raise ValueError(f"unskew needs a (3, 3) matrix, got shape {S.shape}")
    if not np.allclose(S, -S.T, atol=1e-9 * max(1.0, float(np.abs(S).max()))):
        raise ValueError("unskew needs a skew-symmetric matrix (S.T == -S)")
    w = np.array([S[2, 1], S[0, 2], S[1, 0]], dtype=np.float64)
    return w


def point_velocity(v_a, omega, p, v_rel=None):
    def vec3(x, name):
        x = np.asarray(x, dtype=np.float64)
        if x.size != 3:
            raise ValueError(f"{name} must have 3 components, got shape {x.shape}")
        return x.reshape(3)

    v_a = vec3(v_a, "v_a")
    omega = vec3(omega, "omega")
    p = vec3(p, "p")
    v_rel = np.zeros(3) if v_rel is None else vec3(v_rel, "v_rel")
    v_p = v_a + v_rel + np.cross(omega, p)
    assert v_p.shape == (3,)
    return v_p


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    R_ba = np.asarray(R_ba, dtype=np.float64)
    if R_ba.shape != (3, 3):
        raise ValueError(f"R_ba must be (3, 3), got shape {R_ba.shape}")
    p_a = np.asarray(p_a, dtype=np.float64)
    if p_a.size != 3:
        raise ValueError(f"p_a must have 3 components, got shape {p_a.shape}")
    p_b = R_ba @ p_a.reshape(3)
    if v_rel_a is None:
        v_rel_b = None
    else:
        v_rel_a = np.asarray(v_rel_a, dtype=np.float64)
        if v_rel_a.size != 3:
            raise ValueError(f"v_rel_a must have 3 components, got shape {v_rel_a.shape}")
        v_rel_b = R_ba @ v_rel_a.reshape(3)
    return point_velocity(v_a, omega, p_b, v_rel_b)
