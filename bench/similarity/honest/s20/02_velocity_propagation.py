# s20: vectorizer: masks, lookup tables, broadcasting over stacks, cumulative sums; no per-element Python arithmetic
def propagate_velocities(dh, joint_types, q, qd):
    # work in frame 0 first, where velocities simply add up joint by joint, then rotate each into its own frame
    T = fk_all(dh, joint_types, q)                      # (n, 4, 4)
    R, p, z = T[:, :3, :3], T[:, :3, 3], T[:, :3, 2]
    rates = np.asarray(qd, dtype=float).ravel()[:, None]
    revolute = (np.array(list(joint_types)) == "R")[:, None]
    omega_0 = np.cumsum(np.where(revolute, rates * z, 0.0), axis=0)
    # v_0i = sum over j <= i of: qd_j z_j x (p_i - p_j) (revolute) or qd_j z_j (prismatic)
    lever = p[:, None, :] - p[None, :, :]               # [i, j] = p_i - p_j
    swing = np.cross(rates[None] * z[None], lever)       # [i, j]
    term = np.where(revolute[None], swing, rates[None] * z[None])
    lower = np.tril(np.ones((len(z), len(z))))[..., None]
    v_0 = np.sum(lower * term, axis=1)
    R_t = np.swapaxes(R, 1, 2)
    return (R_t @ omega_0[..., None])[..., 0], (R_t @ v_0[..., None])[..., 0]


def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[:, :3, :3]
    # rotate every link's velocities back to frame 0, keep the last
    both = R[:, None] @ np.stack([v, omega], axis=1)[..., None]      # (n, 2, 3, 1)
    return both[-1, :, :, 0].ravel()
