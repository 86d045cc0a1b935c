# s15: plain Python: floats, lists and the math module; nested helper functions for the linear algebra; returns lists
def propagate_velocities(dh, joint_types, q, qd):
    import math

    def mat_t_vec(R, u):                      # R^T u
        return [sum(R[j][i] * u[j] for j in range(3)) for i in range(3)]

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

    rows = [[float(c) for c in row] for row in dh]
    q = [float(c) for c in q]
    qd = [float(c) for c in qd]
    w, v = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    omegas, vels = [], []
    for (alpha, a, d, theta), kind, qi, rate in zip(rows, joint_types, q, qd):
        if kind == "R":
            theta += qi
        else:
            d += qi
        ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
        # ^{i}_{i+1}R and ^{i}P_{i+1} of RotX(alpha) TransX(a) RotZ(theta) TransZ(d), written out
        R = [[ct, -st, 0.0],
             [st * ca, ct * ca, -sa],
             [st * sa, ct * sa, ca]]
        P = [a, -sa * d, ca * d]
        carried = [v[k] + c for k, c in enumerate(cross(w, P))]
        w = mat_t_vec(R, w)
        v = mat_t_vec(R, carried)
        if kind == "R":
            w[2] += rate
        else:
            v[2] += rate
        omegas.append(w)
        vels.append(v)
    return omegas, vels


def tip_twist(dh, joint_types, q, qd):
    omegas, vels = propagate_velocities(dh, joint_types, q, qd)
    R = fk_all(dh, joint_types, q)[-1][:3, :3].tolist()
    rotate = lambda u: [sum(R[i][j] * u[j] for j in range(3)) for i in range(3)]
    return rotate(vels[-1]) + rotate(omegas[-1])
