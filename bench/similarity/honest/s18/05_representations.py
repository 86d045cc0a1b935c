# s18: object-oriented: small classes and dataclasses defined inside each function, methods and operator overloading
def E_position(kind, x_p):
    class OrthogonalCoordinates:
        """Coordinates with orthogonal unit directions e_k and scale factors h_k: x_p_dot[k] = e_k . v / h_k."""

        def __init__(self, units, scales):
            self.units, self.scales = np.array(units, dtype=float), np.array(scales, dtype=float)

        def E(self):
            return self.units / self.scales[:, None]

    a, b, c = (float(t) for t in np.ravel(x_p))
    if kind == "cartesian":
        coords = OrthogonalCoordinates(np.eye(3), [1.0, 1.0, 1.0])
    elif kind == "cylindrical":
        coords = OrthogonalCoordinates([[np.cos(b), np.sin(b), 0.0], [-np.sin(b), np.cos(b), 0.0], [0.0, 0.0, 1.0]],
                                       [1.0, a, 1.0])
    elif kind == "spherical":
        coords = OrthogonalCoordinates([[np.sin(b) * np.cos(c), np.sin(b) * np.sin(c), np.cos(b)],
                                        [np.cos(b) * np.cos(c), np.cos(b) * np.sin(c), -np.sin(b)],
                                        [-np.sin(c), np.cos(c), 0.0]],
                                       [1.0, a, a * np.sin(b)])
    else:
        raise ValueError(f"no position coordinates called {kind!r}")
    return coords.E()


def E_rotation(kind, x_r):
    class Quaternion:
        def __init__(self, s, v):
            self.s, self.v = float(s), np.asarray(v, dtype=float)

        def __mul__(self, other):
            return Quaternion(self.s * other.s - self.v @ other.v,
                              self.s * other.v + other.s * self.v + np.cross(self.v, other.v))

        def as_array(self):
            return np.concatenate([[self.s], self.v])

    class Elementary:
        def __init__(self, axis, angle):
            self.axis, self.angle = axis, angle

        def matrix(self):
            c, s = np.cos(self.angle), np.sin(self.angle)
            i, j = [k for k in range(3) if k != self.axis]
            M = np.eye(3)
            M[i, i], M[j, j] = c, c
            sign = 1.0 if self.axis != 1 else -1.0     # about y the sine signs swap
            M[j, i], M[i, j] = sign * s, -sign * s
            return M

    x = np.asarray(x_r, dtype=float).ravel()
    if kind in ("euler_zyz", "euler_zyx"):
        first, second = Elementary(2, x[0]).matrix(), Elementary(1, x[1]).matrix()
        third_axis = np.eye(3)[2 if kind == "euler_zyz" else 0]
        B = np.column_stack([np.eye(3)[2], first @ np.eye(3)[1], first @ second @ third_axis])
        return np.linalg.inv(B)
    if kind == "quaternion":
        q = Quaternion(x[0], x[1:])
        # x_r_dot = 1/2 [0; omega] * q, linear in omega: one column per unit omega
        return np.column_stack([0.5 * (Quaternion(0.0, e) * q).as_array() for e in np.eye(3)])
    if kind == "direction_cosines":
        columns = x.reshape(3, 3)
        return np.vstack([np.column_stack([np.cross(e, r) for e in np.eye(3)]) for r in columns])
    raise ValueError(f"no orientation representation called {kind!r}")


def analytic_jacobian(J0, E_p, E_r):
    class BlockDiagonal:
        def __init__(self, *blocks):
            self.blocks = [np.asarray(b, dtype=float) for b in blocks]

        def __matmul__(self, J):
            out, col = [], 0
            for b in self.blocks:
                out.append(b @ J[col:col + b.shape[1]])
                col += b.shape[1]
            return np.vstack(out)

    return BlockDiagonal(E_p, E_r) @ np.asarray(J0, dtype=float).reshape(6, -1)


def representation_singular(kind, x_r):
    class EulerSet:
        def __init__(self, beta_test):
            self.beta_test = beta_test

        def singular(self, beta):
            return bool(abs(self.beta_test(beta)) < 1e-9)

    sets = {"euler_zyz": EulerSet(np.sin), "euler_zyx": EulerSet(np.cos)}
    if kind in sets:
        return sets[kind].singular(float(np.ravel(x_r)[1]))
    return False
