# s18: object-oriented: small classes and dataclasses defined inside each function, methods and operator overloading
def change_jacobian_frame(J_b, R_ab):
    class Jacobian:
        def __init__(self, M):
            M = np.asarray(M, dtype=float).reshape(6, -1)
            self.linear, self.angular = M[:3], M[3:]

        def rotated(self, R):
            return Jacobian(np.vstack([R @ self.linear, R @ self.angular]))

        def matrix(self):
            return np.vstack([self.linear, self.angular])

    return Jacobian(J_b).rotated(np.asarray(R_ab, dtype=float)).matrix()


def skew_in_frame(R_ab, S_b):
    class Operator:
        def __init__(self, S):
            self.S = np.asarray(S, dtype=float)

        def seen_from(self, R):
            return Operator(R @ self.S @ R.T)

    return Operator(S_b).seen_from(np.asarray(R_ab, dtype=float)).S


def end_effector_jacobian(J_n, p_ne):
    class Shift:
        """The 6x6 change of reference point [[I, -hat(p)], [0, I]]."""

        def __init__(self, p):
            x, y, z = (float(c) for c in p)
            self.M = np.eye(6)
            self.M[:3, 3:] = -np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])

        def __matmul__(self, J):
            return self.M @ J

    return Shift(p_ne) @ np.asarray(J_n, dtype=float).reshape(6, -1)


def tool_jacobian(dh, joint_types, q, p_tool):
    class Arm:
        def __init__(self, dh, joint_types, q):
            self.T = fk_all(dh, joint_types, q)
            self.kinds = joint_types

        def jacobian_at(self, point):
            cols = []
            for T_i, kind in zip(self.T, self.kinds):
                z = T_i[:3, 2]
                cols.append(np.concatenate([z, np.zeros(3)]) if kind == "P"
                            else np.concatenate([np.cross(z, point - T_i[:3, 3]), z]))
            return np.array(cols).T

        def tool_point(self, p_tool):
            return self.T[-1][:3, 3] + self.T[-1][:3, :3] @ np.asarray(p_tool, dtype=float)

    arm = Arm(dh, joint_types, q)
    return arm.jacobian_at(arm.tool_point(p_tool))
