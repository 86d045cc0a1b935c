"""Seeded generators of the hidden cases: random robots, configurations, rotations, coordinates.

Every generator takes a ``numpy.random.Generator`` and draws only from it, so the same seed
gives the same cases on any machine (NumPy's ``default_rng`` streams are stable across
platforms). Nothing here reads global random state.

The robots cover what the curriculum promises: n from 2 to 7; all-revolute, all-prismatic and
mixed chains; alpha in {0, +-pi/2} and general; zero and non-zero a, d and offsets; a tool or
none; configurations at random, at zero, and exactly singular on a known singular set.

Exactly singular configurations come from a motif built into the robot, so the singular set is
known in closed form:

* ``"aligned-wrist"``: three revolute joints j, j+1, j+2 whose rows j+1 and j+2 have
  ``alpha = +-pi/2`` and ``a = 0`` (and ``d = 0`` for the middle one) meet in one point. When the
  middle joint's angle is 0 or pi, axes j and j+2 lie on one line and the two columns of the
  Jacobian are parallel. Seven joints get two such wrists, so the rank drops below six.
* ``"coincident-axes"``: two revolute joints on one line (``alpha = 0``, ``a = 0``), or two
  prismatic joints along parallel axes (``alpha = 0``): singular at every configuration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from reference.robot import Robot

__all__ = [
    "RobotCase",
    "JOINT_MIXES",
    "CONFIGURATIONS",
    "random_robot",
    "random_configuration",
    "random_robot_case",
    "robot_cases",
    "random_rotation",
    "random_unit_vector",
    "random_rigid_transform",
    "random_position_coordinates",
    "random_rotation_coordinates",
    "random_matrix_of_rank",
    "rotation_zyx",
]

N_MIN, N_MAX = 2, 7
JOINT_MIXES = ("R", "P", "mixed")
CONFIGURATIONS = ("random", "zero", "singular")
SPECIAL_ALPHAS = (0.0, math.pi / 2, -math.pi / 2)
#: How ``random_rotation`` draws a rotation matrix (not how a rotation is written down: the
#: representations of notebook 05 are ``reference.representations.ROTATION_KINDS``).
ROTATION_SAMPLINGS = ("uniform", "identity", "half_turn")


@dataclass(frozen=True)
class RobotCase:
    """A robot, a configuration and a joint velocity, with tags saying what kind of case it is.

    ``tags`` holds ``"n=4"``, the joint mix (``"R"``, ``"P"`` or ``"mixed"``), the
    configuration kind (``"random"``, ``"zero"``, ``"singular"``), ``"tool"`` or ``"no-tool"``,
    and for singular cases the motif (``"aligned-wrist"``, ``"coincident-axes"``).
    """

    robot: Robot
    q: np.ndarray
    qd: np.ndarray
    tags: tuple[str, ...]


def random_robot(
    rng: np.random.Generator,
    *,
    n: int | None = None,
    joints: str = "mixed",
    tool: bool | None = None,
    name: str = "random",
) -> Robot:
    """A random robot with ``n`` joints (2 to 7 when ``None``) of the given mix.

    ``joints`` is ``"R"`` (all revolute), ``"P"`` (all prismatic) or ``"mixed"`` (at least one
    of each when ``n >= 2``). Each row's alpha is 0 or +-pi/2 about two times in three, else
    general; a, d and the offset theta are zero about a third of the time. ``tool=None`` draws
    a tool half of the time.

    Examples
    --------
    >>> r = random_robot(np.random.default_rng(0), n=4, joints="mixed")
    >>> r.n, sorted(set(r.joint_types))
    (4, ['P', 'R'])
    """
    n = int(rng.integers(N_MIN, N_MAX + 1)) if n is None else n
    types = _joint_types(rng, n, joints)
    dh = np.array([_random_row(rng) for _ in range(n)])
    if tool is None:
        tool = bool(rng.random() < 0.5)
    T = random_rigid_transform(rng) if tool else np.eye(4)
    return Robot(name=f"{name}-{n}{joints.lower()}", dh=dh, joint_types=types, tool=T)


def random_configuration(rng: np.random.Generator, robot: Robot, kind: str = "random") -> np.ndarray:
    """Joint values for ``robot``: ``"random"`` (angles in [-pi, pi], slides in [-0.5, 0.5]) or ``"zero"``.

    Examples
    --------
    >>> r = Robot("rp", [[0, 0, 0, 0], [0, 1, 0, 0]], "RP")
    >>> random_configuration(np.random.default_rng(1), r, "zero")
    array([0., 0.])
    """
    if kind == "zero":
        return np.zeros(robot.n)
    if kind != "random":
        raise ValueError(f"kind: expected 'random' or 'zero' (singular configurations come with their robot), got {kind!r}")
    return np.array([rng.uniform(-math.pi, math.pi) if t == "R" else rng.uniform(-0.5, 0.5) for t in robot.joint_types])


def random_robot_case(
    rng: np.random.Generator,
    *,
    joints: str = "mixed",
    configuration: str = "random",
    n: int | None = None,
    tool: bool | None = None,
) -> RobotCase:
    """One hidden case: a robot of the given joint mix in the given kind of configuration.

    For ``configuration="singular"`` the robot carries a singular motif and ``q`` lies on its
    singular set, so ``basic_jacobian`` loses rank there exactly (up to rounding).

    Examples
    --------
    >>> case = random_robot_case(np.random.default_rng(2), joints="R", configuration="singular", n=5)
    >>> "singular" in case.tags, case.robot.n
    (True, 5)
    """
    if joints not in JOINT_MIXES:
        raise ValueError(f"joints: expected one of {JOINT_MIXES}, got {joints!r}")
    if configuration not in CONFIGURATIONS:
        raise ValueError(f"configuration: expected one of {CONFIGURATIONS}, got {configuration!r}")
    n = int(rng.integers(N_MIN, N_MAX + 1)) if n is None else n
    motif: tuple[str, ...] = ()
    if configuration == "singular":
        robot, q, motif = _singular_robot(rng, n, joints, tool)
    else:
        robot = random_robot(rng, n=n, joints=joints, tool=tool)
        q = random_configuration(rng, robot, configuration)
    qd = rng.uniform(-1.0, 1.0, size=n)
    has_tool = not np.array_equal(robot.tool, np.eye(4))
    mix = robot.joint_types[0] if len(set(robot.joint_types)) == 1 else "mixed"
    tags = (f"n={n}", mix, configuration, "tool" if has_tool else "no-tool", *motif)
    return RobotCase(robot=robot, q=q, qd=qd, tags=tags)


#: The order in which ``robot_cases`` cycles through joint mixes and configurations, so that
#: every student's K cases cover each kind (with K >= 9).
ROBOT_PLAN: tuple[tuple[str, str], ...] = (
    ("mixed", "random"),
    ("R", "random"),
    ("P", "random"),
    ("mixed", "zero"),
    ("R", "singular"),
    ("mixed", "random"),
    ("R", "zero"),
    ("mixed", "singular"),
    ("P", "singular"),
    ("R", "random"),
)


def robot_cases(rng: np.random.Generator, k: int) -> list[RobotCase]:
    """``k`` robot cases cycling through ``ROBOT_PLAN``; n from 2 to 7 cycles too, shuffled.

    Examples
    --------
    >>> cases = robot_cases(np.random.default_rng(3), 12)
    >>> sorted({c.robot.n for c in cases}) == list(range(2, 8))
    True
    """
    ns = []
    while len(ns) < k:
        ns.extend(rng.permutation(np.arange(N_MIN, N_MAX + 1)).tolist())
    cases = []
    for j in range(k):
        joints, configuration = ROBOT_PLAN[j % len(ROBOT_PLAN)]
        cases.append(random_robot_case(rng, joints=joints, configuration=configuration, n=int(ns[j])))
    return cases


def random_unit_vector(rng: np.random.Generator) -> np.ndarray:
    """A direction drawn uniformly on the unit sphere, ``(3,)``."""
    while True:
        v = rng.normal(size=3)
        norm = np.linalg.norm(v)
        if norm > 1e-6:
            return v / norm


def random_rotation(rng: np.random.Generator, kind: str = "uniform") -> np.ndarray:
    """A ``(3, 3)`` rotation: ``"uniform"`` (Haar measure), ``"identity"`` or ``"half_turn"``.

    A half turn is a rotation by pi about a random axis (one of x, y, z a third of the time),
    where ``R == R.T`` and so mistakes of transposition go unseen unless other cases catch them.

    Examples
    --------
    >>> R = random_rotation(np.random.default_rng(4))
    >>> bool(np.allclose(R.T @ R, np.eye(3))), round(float(np.linalg.det(R)), 12)
    (True, 1.0)
    """
    if kind == "identity":
        return np.eye(3)
    if kind == "half_turn":
        if rng.random() < 1 / 3:
            axis = np.eye(3)[int(rng.integers(3))]
        else:
            axis = random_unit_vector(rng)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    if kind != "uniform":
        raise ValueError(f"kind: expected one of {ROTATION_SAMPLINGS}, got {kind!r}")
    quat = rng.normal(size=4)
    return _quaternion_to_rotation(quat / np.linalg.norm(quat))


def random_rigid_transform(rng: np.random.Generator, reach: float = 0.3) -> np.ndarray:
    """A ``(4, 4)`` rigid transform: a uniform rotation and a translation in ``[-reach, reach]^3``."""
    T = np.eye(4)
    T[:3, :3] = random_rotation(rng)
    T[:3, 3] = rng.uniform(-reach, reach, size=3)
    return T


def random_position_coordinates(rng: np.random.Generator, kind: str) -> np.ndarray:
    """Position coordinates ``x_p`` for notebook 05, kept where ``E_p`` exists.

    Cylindrical ``(rho, phi, z)`` with ``rho >= 0.1``; spherical ``(r, theta, phi)`` with
    ``r >= 0.1`` and ``|sin theta| >= 0.1``; Cartesian ``(x, y, z)`` anywhere in a 2 m cube.
    """
    if kind == "cartesian":
        return rng.uniform(-1.0, 1.0, size=3)
    if kind == "cylindrical":
        return np.array([rng.uniform(0.1, 2.0), rng.uniform(-math.pi, math.pi), rng.uniform(-1.0, 1.0)])
    if kind == "spherical":
        theta_min = math.asin(0.1)
        return np.array(
            [rng.uniform(0.1, 2.0), rng.uniform(theta_min, math.pi - theta_min), rng.uniform(-math.pi, math.pi)]
        )
    raise ValueError(f"kind: expected 'cartesian', 'cylindrical' or 'spherical', got {kind!r}")


def random_rotation_coordinates(rng: np.random.Generator, kind: str, *, singular: bool = False) -> np.ndarray:
    """Orientation coordinates ``x_r`` for notebook 05.

    Euler angles keep ``|sin beta| >= 0.1`` (ZYZ) or ``|cos beta| >= 0.1`` (ZYX) unless
    ``singular``, which puts beta exactly on the representation singularity (ZYZ: 0 or pi;
    ZYX: +-pi/2). A quaternion is a uniform unit quaternion, scalar first; direction cosines
    are the columns of a uniform rotation, stacked.
    """
    if kind in ("euler_zyz", "euler_zyx"):
        alpha, gamma = rng.uniform(-math.pi, math.pi, size=2)
        if kind == "euler_zyz":
            lo = math.asin(0.1)
            beta = float(rng.choice([0.0, math.pi])) if singular else rng.uniform(lo, math.pi - lo)
        else:
            hi = math.acos(0.1)
            beta = float(rng.choice([math.pi / 2, -math.pi / 2])) if singular else rng.uniform(-hi, hi)
        return np.array([alpha, beta, gamma])
    if singular:
        raise ValueError(f"kind: {kind!r} has no representation singularity")
    if kind == "quaternion":
        quat = rng.normal(size=4)
        return quat / np.linalg.norm(quat)
    if kind == "direction_cosines":
        return random_rotation(rng).ravel(order="F")
    raise ValueError(f"kind: expected 'euler_zyz', 'euler_zyx', 'quaternion' or 'direction_cosines', got {kind!r}")


def rotation_zyx(alpha: float, beta: float, gamma: float) -> np.ndarray:
    """``Rz(alpha) Ry(beta) Rx(gamma)``: a fixed rotation for the public cases, about no coordinate
    axis when the three angles are general (the hidden cases draw theirs at random).

    Examples
    --------
    >>> bool(np.allclose(rotation_zyx(0.0, 0.0, math.pi / 2) @ [0, 1, 0], [0, 0, 1]))
    True
    """
    ca, sa, cb, sb, cg, sg = (f(x) for x in (alpha, beta, gamma) for f in (math.cos, math.sin))
    Rz = np.array([[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cg, -sg], [0.0, sg, cg]])
    return Rz @ Ry @ Rx


def random_matrix_of_rank(rng: np.random.Generator, m: int, n: int, rank: int) -> np.ndarray:
    """An ``(m, n)`` matrix with exactly ``rank`` non-zero singular values (in [0.5, 2]).

    Examples
    --------
    >>> J = random_matrix_of_rank(np.random.default_rng(5), 3, 4, 2)
    >>> int(np.sum(np.linalg.svd(J, compute_uv=False) > 1e-9))
    2
    """
    U, _ = np.linalg.qr(rng.normal(size=(m, m)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    s = np.zeros(min(m, n))
    s[:rank] = rng.uniform(0.5, 2.0, size=rank)
    S = np.zeros((m, n))
    S[: len(s), : len(s)] = np.diag(s)
    return U @ S @ V.T


# --- internals ----------------------------------------------------------------------------


def _joint_types(rng: np.random.Generator, n: int, joints: str) -> str:
    if joints in ("R", "P"):
        return joints * n
    if joints != "mixed":
        raise ValueError(f"joints: expected one of {JOINT_MIXES}, got {joints!r}")
    while True:
        types = "".join(rng.choice(["R", "P"], size=n, p=[0.65, 0.35]))
        if n < 2 or ("R" in types and "P" in types):
            return types


def _random_row(rng: np.random.Generator) -> list[float]:
    alpha = float(rng.choice(SPECIAL_ALPHAS)) if rng.random() < 0.65 else rng.uniform(-math.pi, math.pi)
    a = 0.0 if rng.random() < 0.35 else rng.uniform(0.1, 1.0)
    d = 0.0 if rng.random() < 0.35 else rng.uniform(-0.5, 0.5)
    theta = 0.0 if rng.random() < 0.4 else rng.uniform(-math.pi, math.pi)
    return [alpha, a, d, theta]


def _singular_robot(
    rng: np.random.Generator, n: int, joints: str, tool: bool | None
) -> tuple[Robot, np.ndarray, tuple[str, ...]]:
    """A robot of mix ``joints`` with a singular motif, and a configuration on its singular set."""
    robot = random_robot(rng, n=n, joints=joints, tool=tool)
    dh = robot.dh.copy()
    types = list(robot.joint_types)
    q = random_configuration(rng, robot)
    if joints == "P" or n == 2 or (joints == "mixed" and n == 3):
        # Two joints on one line: revolute (alpha = a = 0) or prismatic (alpha = 0, parallel).
        j = int(rng.integers(0, n - 1))
        kind = "P" if joints == "P" else ("R" if joints == "R" else str(rng.choice(["R", "P"])))
        types[j] = types[j + 1] = kind
        dh[j + 1, 0] = 0.0
        if kind == "R":
            dh[j + 1, 1] = 0.0
        free = [i for i in range(n) if i not in (j, j + 1)]
        if joints == "mixed" and free and len(set(types)) == 1:
            types[int(rng.choice(free))] = "P" if kind == "R" else "R"
        motif = ("coincident-axes",)
    else:
        starts = _wrist_starts(rng, n)
        for j in starts:
            types[j] = types[j + 1] = types[j + 2] = "R"
            dh[j + 1, :3] = [float(rng.choice([math.pi / 2, -math.pi / 2])), 0.0, 0.0]
            dh[j + 2, :2] = [float(rng.choice([math.pi / 2, -math.pi / 2])), 0.0]
        if joints == "mixed" and "P" not in types:
            free = [i for i in range(n) if not any(s <= i <= s + 2 for s in starts)]
            if free:
                types[int(rng.choice(free))] = "P"
        motif = ("aligned-wrist",)
    fixed = Robot(name=robot.name + "-singular", dh=dh, joint_types="".join(types), tool=robot.tool)
    for i, t in enumerate(fixed.joint_types):  # re-draw joints whose type changed
        if t != robot.joint_types[i]:
            q[i] = rng.uniform(-0.5, 0.5) if t == "P" else rng.uniform(-math.pi, math.pi)
    if motif == ("aligned-wrist",):
        for j in starts:
            # the middle joint's total angle is 0 or pi: axes j and j+2 on one line
            q[j + 1] = float(rng.choice([0.0, math.pi])) - dh[j + 1, 3]
    return fixed, q, motif


def _wrist_starts(rng: np.random.Generator, n: int) -> list[int]:
    """Where the aligned wrists start: one for n <= 6, two (not overlapping) for n = 7."""
    if n < 7:
        return [int(rng.integers(0, n - 2))]
    first = int(rng.integers(0, 2))  # 0 or 1, leaving room for a second at >= first + 3
    second = int(rng.integers(first + 3, n - 2))
    return [first, second]


def _quaternion_to_rotation(quat: np.ndarray) -> np.ndarray:
    w, x, y, z = quat
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )

