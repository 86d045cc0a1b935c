# s18: object-oriented: small classes and dataclasses defined inside each function, methods and operator overloading
def propagate_velocities(dh, joint_types, q, qd):
    from dataclasses import dataclass

    @dataclass
    class Link:
        alpha: float
        a: float
        d: float
        theta: float
        kind: str

        def transform(self, q_i):
            if self.kind == "R":
                return dh_transform(self.alpha, self.a, self.d, self.theta + q_i)
            return dh_transform(self.alpha, self.a, self.d + q_i, self.theta)

    @dataclass
    class LinkVelocity:
        omega: np.ndarray
        v: np.ndarray

        def next(self, link, q_i, qd_i):
            T = link.transform(q_i)
            R_t, P = T[:3, :3].T, T[:3, 3]
            omega = R_t @ self.omega
            v = R_t @ (self.v + np.cross(self.omega, P))
            axis = np.array([0.0, 0.0, qd_i])
            return LinkVelocity(omega + axis, v) if link.kind == "R" else LinkVelocity(omega, v + axis)

    links = [Link(*map(float, row), kind) for row, kind in zip(np.asarray(dh, dtype=float).reshape(-1, 4), joint_types)]
    state = LinkVelocity(np.zeros(3), np.zeros(3))
    history = []
    for link, q_i, qd_i in zip(links, np.ravel(q), np.ravel(qd)):
        state = state.next(link, float(q_i), float(qd_i))
        history.append(state)
    return np.array([s.omega for s in history]), np.array([s.v for s in history])


def tip_twist(dh, joint_types, q, qd):
    class Twist:
        def __init__(self, v, omega):
            self.v, self.omega = v, omega

        def rotated(self, R):
            return Twist(R @ self.v, R @ self.omega)

        def as_array(self):
            return np.concatenate([self.v, self.omega])

    omega, v = propagate_velocities(dh, joint_types, q, qd)
    return Twist(v[-1], omega[-1]).rotated(fk_all(dh, joint_types, q)[-1][:3, :3]).as_array()
