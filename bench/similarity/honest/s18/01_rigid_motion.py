# s18: object-oriented: small classes and dataclasses defined inside each function, methods and operator overloading
def skew(w):
    class Vector:
        def __init__(self, xyz):
            self.x, self.y, self.z = (float(c) for c in xyz)

        def hat(self):
            return np.array([[0.0, -self.z, self.y],
                             [self.z, 0.0, -self.x],
                             [-self.y, self.x, 0.0]])

    return Vector(w).hat()


def unskew(S):
    class SkewMatrix:
        # where each component of w sits (with a plus sign) in hat(w)
        PLACES = {0: (2, 1), 1: (0, 2), 2: (1, 0)}

        def __init__(self, entries):
            self.entries = np.array(entries, dtype=float)

        @property
        def vector(self):
            return np.array([self.entries[self.PLACES[k]] for k in range(3)])

    return SkewMatrix(S).vector


def point_velocity(v_a, omega, p, v_rel=None):
    from dataclasses import dataclass

    @dataclass
    class FrameMotion:
        linear: np.ndarray
        angular: np.ndarray

        def velocity_of(self, point, relative=None):
            v = self.linear + np.cross(self.angular, point)
            return v if relative is None else v + relative

    motion = FrameMotion(np.asarray(v_a, dtype=float), np.asarray(omega, dtype=float))
    return motion.velocity_of(np.asarray(p, dtype=float), None if v_rel is None else np.asarray(v_rel, dtype=float))


def point_velocity_in_base(R_ba, v_a, omega, p_a, v_rel_a=None):
    class Rotation:
        def __init__(self, matrix):
            self.matrix = np.asarray(matrix, dtype=float)

        def __mul__(self, vector):
            return None if vector is None else self.matrix @ np.asarray(vector, dtype=float)

    R = Rotation(R_ba)
    return point_velocity(v_a, omega, R * p_a, R * v_rel_a)
