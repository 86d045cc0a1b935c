"""Notebook 05 declared: E_p, E_r and the analytic Jacobian."""

from __future__ import annotations

import math

import numpy as np

import reference as ref
from reference.representations import POSITION_KINDS, ROTATION_KINDS

from .cases import (
    random_position_coordinates,
    random_robot_case,
    random_rotation_coordinates,
    random_unit_vector,
    rotation_zyx,
)
from .common import as_form, dealt, pick_form
from .spec import Case, Exercise, Mistake, Task


def _position_hidden(rng, k):
    out = []
    for kind in dealt(rng, POSITION_KINDS, k):
        x = random_position_coordinates(rng, kind)
        out.append(Case(f"{kind} at x_p = {np.round(x, 4).tolist()}", (kind, as_form(x, pick_form(rng))),
                        shown={"kind": kind, "x_p": x.tolist()}))
    return out


def _rotation_hidden(rng, k):
    out = []
    for kind in dealt(rng, ROTATION_KINDS, k):
        x = random_rotation_coordinates(rng, kind)
        out.append(Case(f"{kind}", (kind, as_form(x, pick_form(rng))), shown={"kind": kind, "x_r": x.tolist()}))
    return out


def _analytic_hidden(rng, k):
    out = []
    for pk, rk in zip(dealt(rng, POSITION_KINDS, k), dealt(rng, ROTATION_KINDS, k)):
        rc = random_robot_case(rng)
        J0 = ref.basic_jacobian(rc.robot.dh, rc.robot.joint_types, rc.q)
        E_p = ref.E_position(pk, random_position_coordinates(rng, pk))
        E_r = ref.E_rotation(rk, random_rotation_coordinates(rng, rk))
        out.append(Case(f"{rc.robot.n}-joint J0, {pk} E_p, {rk} E_r",
                        (as_form(J0, pick_form(rng)), as_form(E_p, pick_form(rng)), as_form(E_r, pick_form(rng))),
                        shown={"J0": J0.tolist(), "E_p": E_p.tolist(), "E_r": E_r.tolist()}))
    return out


#: The cases of ``representation_singular``, by answer, the kinds every student must get first.
#: Besides exact singularities and regular angles: beta 2e-10 to 5e-10 off a singular value
#: (``hair``: still singular by the contract's ``abs(...) < 1e-9``, which a tighter tolerance or
#: ``== 0`` misses; below the singular value and above it in turn, which ``beta % pi < 1e-9``
#: gets wrong below), 4e-9 to 9e-9 off (``close``: regular, which any tolerance of 1e-8 or more,
#: ``np.isclose``'s among them, calls singular) and 1e-6 to 1e-4 off (``near``: regular, which a
#: tolerance like 1e-3 calls singular); and a quaternion whose scalar part is exactly 0 (a half
#: turn: no singularity of the quaternion representation, which has none); and each Euler family
#: at the other family's singular beta (``crossed``: regular, where swapping ZYZ and ZYX says
#: singular).
SINGULAR_KINDS = ("zyz-exact", "zyx-exact", "zyz-hair", "zyx-hair")
REGULAR_KINDS = ("quaternion-eta0", "zyz-crossed", "zyx-crossed", "zyz-near", "zyx-near", "zyz-close", "zyx-close", "quaternion",
                 "direction_cosines", "zyz-regular", "zyx-regular")
#: How far from the singular value beta is put, as a range of log10 of the distance.
_OFFSETS = {"hair": (-9.7, -9.3), "close": (-8.4, -8.05), "near": (-6.0, -4.0)}


def _singular_hidden(rng, k):
    """Half singular, half regular (the odd one either way), in an order drawn from ``rng``."""
    n_singular = k // 2 + int(k % 2 == 1 and rng.random() < 0.5)
    plan = [SINGULAR_KINDS[j % len(SINGULAR_KINDS)] for j in range(n_singular)]
    plan += [REGULAR_KINDS[j % len(REGULAR_KINDS)] for j in range(k - n_singular)]
    plan = [plan[i] for i in rng.permutation(k)]
    # each family's singular values in turn (ZYZ: 0, pi; ZYX: pi/2, -pi/2) for the cases at or near
    # one, so that both branches come up
    count = {f: sum(kd.startswith(f + "-") and not kd.endswith(("-regular", "-crossed")) for kd in plan)
             for f in _BRANCHES}
    branches = {f: iter(dealt(rng, (0, 1), count[f])) for f in _BRANCHES}
    # the hair cases of each family from below and from above in turn (below first, when there is
    # one only): a test such as ``beta % pi < 1e-9`` is right above a singular value, wrong below
    for f in _BRANCHES:
        hair = sum(kd == f + "-hair" for kd in plan)
        branches[f + "-side"] = iter(dealt(rng, (-1.0, 1.0), hair))
    # half the exact cases with beta a turn away (beta + 2 pi or - 2 pi): singular all the same
    exact = sum(kd.endswith("-exact") for kd in plan)
    branches["turns"] = iter(dealt(rng, (1, 0), exact))
    return [_singular_case(rng, kind, branches) for kind in plan]


_BRANCHES = {"zyz": (0.0, math.pi), "zyx": (math.pi / 2, -math.pi / 2)}


def _singular_case(rng, plan_kind: str, branches: dict) -> Case:
    family, _, how = plan_kind.partition("-")
    kind = {"zyz": "euler_zyz", "zyx": "euler_zyx"}.get(family, family)
    singular = how in ("exact", "hair")
    if kind == "quaternion" and how == "eta0":
        x = np.concatenate([[0.0], random_unit_vector(rng)])
        label = "quaternion with eta = 0 (a half turn)"
    elif how == "crossed":
        x = random_rotation_coordinates(rng, kind)
        x[1] = _BRANCHES["zyx" if family == "zyz" else "zyz"][int(rng.integers(2))]
        label = kind
    elif kind in ("quaternion", "direction_cosines") or how == "regular":
        x = random_rotation_coordinates(rng, kind)
        label = kind
    else:
        x = random_rotation_coordinates(rng, kind, singular=True)
        x[1] = _BRANCHES[family][next(branches[family])]
        if how == "exact" and next(branches["turns"]):
            x[1] += float(rng.choice([-2.0, 2.0])) * math.pi
        label = f"{kind} at a representation singularity"
        if how != "exact":
            lo, hi = _OFFSETS[how]
            side = next(branches[family + "-side"]) if how == "hair" else float(rng.choice([-1.0, 1.0]))
            offset = side * 10.0 ** rng.uniform(lo, hi)
            x[1] += offset
            size = f"beta about 1e{round(math.log10(abs(offset)))} from it"
            label = (f"{kind} at a representation singularity to within 1e-9 ({size})" if singular
                     else f"{kind} near a representation singularity ({size})")
    tags = ("singular" if singular else "regular", f"kind={plan_kind}")
    return Case(label, (kind, as_form(x, pick_form(rng))), shown={"kind": kind, "x_r": x.tolist()}, tags=tags)


def _dp_dx(kind, x_p):
    """d(x, y, z)/d(x_p): the matrix E_p inverts."""
    a, b, c = np.asarray(x_p, dtype=float).reshape(3)
    if kind == "cartesian":
        return np.eye(3)
    if kind == "cylindrical":
        return np.array([[np.cos(b), -a * np.sin(b), 0], [np.sin(b), a * np.cos(b), 0], [0, 0, 1.0]])
    r, th, ph = a, b, c
    return np.array([
        [np.sin(th) * np.cos(ph), r * np.cos(th) * np.cos(ph), -r * np.sin(th) * np.sin(ph)],
        [np.sin(th) * np.sin(ph), r * np.cos(th) * np.sin(ph), r * np.sin(th) * np.cos(ph)],
        [np.cos(th), -r * np.sin(th), 0.0],
    ])


def _E_r_wrong(kind, x_r, *, mistake):
    E = ref.E_rotation(kind, x_r)
    if mistake == "inverse" and E.shape == (3, 3):
        return np.linalg.inv(E)
    if mistake == "body" and kind == "quaternion":
        x = np.asarray(x_r, dtype=float).reshape(4)
        return 0.5 * np.vstack([-x[1:], x[0] * np.eye(3) + ref.skew(x[1:])])
    if mistake == "rows" and kind == "direction_cosines":
        x = np.asarray(x_r, dtype=float).reshape(-1)
        return ref.E_rotation(kind, x.reshape(3, 3).ravel(order="F"))  # stacked rows read as columns
    if mistake == "transposed" and E.shape == (3, 3):
        return E.T
    return E


def _singular_swapped(kind, x_r):
    swap = {"euler_zyz": "euler_zyx", "euler_zyx": "euler_zyz"}
    return ref.representation_singular(swap.get(kind, kind), x_r)


#: For the public cases (fixed numbers; the hidden cases draw theirs at random): a rotation about
#: no coordinate axis, a 3-D arm with mixed joints, twisted links and offsets.
R_GENERAL = rotation_zyx(0.5, -0.7, 0.3)
ARM_RPRR = [[0.0, 0.0, 0.3, 0.4], [-np.pi / 2, 0.2, 0.1, 0.0], [0.6, 0.5, -0.15, -0.3], [np.pi / 2, 0.1, 0.25, 0.2]]


def _public_position():
    return [Case("cylindrical at (2, pi/2, 0.5), the worked example", ("cylindrical", [2.0, np.pi / 2, 0.5])),
            Case("cylindrical at (1.5, 0.7, -0.3)", ("cylindrical", np.array([1.5, 0.7, -0.3]))),
            Case("spherical at (1.5, 1.0, 0.6)", ("spherical", [1.5, 1.0, 0.6])),
            Case("cartesian", ("cartesian", [0.1, 0.2, 0.3]))]


def _public_rotation():
    axis = np.array([2.0, -1.0, 2.0]) / 3.0
    return [Case("ZYX at (0.3, 0.2, 0.1)", ("euler_zyx", [0.3, 0.2, 0.1])),
            Case("ZYZ at (0.3, 1.0, -0.4), as an ndarray", ("euler_zyz", np.array([0.3, 1.0, -0.4]))),
            Case("quaternion of 1.2 rad about (2, -1, 2)/3",
                 ("quaternion", np.concatenate([[np.cos(0.6)], np.sin(0.6) * axis]))),
            Case("quaternion with eta = 0: a half turn about (1, 2, -2)/3",
                 ("quaternion", [0.0, 1.0 / 3.0, 2.0 / 3.0, -2.0 / 3.0])),
            Case("direction cosines of R = Rz(0.5) Ry(-0.7) Rx(0.3), its columns stacked, as an ndarray",
                 ("direction_cosines", np.array(R_GENERAL, dtype=float).ravel(order="F")))]


def _public_analytic():
    J0 = ref.basic_jacobian(ARM_RPRR, "RPRR", [0.5, 0.2, -0.7, 1.1])
    return [Case("one revolute joint about z, cylindrical and quaternion",
                 ([[0.0], [1.0], [0.0], [0.0], [0.0], [1.0]], ref.E_position("cylindrical", [1.0, 0.0, 0.0]).tolist(),
                  ref.E_rotation("quaternion", [1.0, 0.0, 0.0, 0.0]).tolist())),
            Case("a 3-D arm's 6x4 J0, spherical E_p and ZYX E_r",
                 (J0, ref.E_position("spherical", [1.5, 1.0, 0.6]), ref.E_rotation("euler_zyx", [0.3, 0.2, 0.1]))),
            Case("a 3-D arm's 6x4 J0, cylindrical E_p and direction-cosine E_r (9 x 3)",
                 (J0.tolist(), ref.E_position("cylindrical", [1.5, 0.7, -0.3]).tolist(),
                  ref.E_rotation("direction_cosines", R_GENERAL.ravel(order="F")).tolist()))]


def _public_singular():
    return [Case("ZYZ at beta = pi, as an ndarray", ("euler_zyz", np.array([0.3, np.pi, -0.8]))),
            Case("ZYX at beta = -pi/2, as an ndarray", ("euler_zyx", np.array([0.3, -np.pi / 2, 0.5]))),
            Case("ZYX at beta = 3 pi/2 (cos beta = 0 there too)", ("euler_zyx", [0.2, 3 * np.pi / 2, -0.4])),
            Case("ZYX with beta 5e-9 from pi/2: |cos beta| = 5e-9, not below 1e-9, so not singular",
                 ("euler_zyx", [-0.6, np.pi / 2 + 5e-9, 0.2])),
            Case("ZYZ at beta = 4e-10: |sin beta| is below 1e-9, so singular", ("euler_zyz", [1.1, 4e-10, 0.4])),
            Case("ZYZ at beta = -1e-12, just below 0: singular", ("euler_zyz", [0.7, -1e-12, -0.2])),
            Case("ZYZ at beta = pi - 1e-12, just below pi: singular", ("euler_zyz", [-0.4, np.pi - 1e-12, 0.9])),
            Case("ZYX at beta = pi/2 - 1e-12, just below pi/2: singular", ("euler_zyx", [0.5, np.pi / 2 - 1e-12, -0.3])),
            Case("a quaternion with eta = 0 (a half turn)", ("quaternion", [0.0, 1.0 / 3.0, 2.0 / 3.0, -2.0 / 3.0]))]


EXERCISE = Exercise(
    name="05_representations",
    title="Representations: E_p, E_r and the analytic Jacobian",
    tasks=(
        Task(reference=ref.E_position, points=1, hidden=_position_hidden, public=_public_position,
             mistakes=(
            Mistake("inverse", "E_p maps v to the coordinate rates: it is the inverse of d(x, y, z)/d(x_p)",
                    lambda kind, x: _dp_dx(kind, x)),
            Mistake("transposed", "your matrix is the transpose of E_p", lambda kind, x: ref.E_position(kind, x).T),
        )),
        Task(reference=ref.E_rotation, points=2, hidden=_rotation_hidden, public=_public_rotation,
             mistakes=(
            Mistake("inverse", "E_r maps w to the angle rates; yours maps the rates to w (it is the inverse)",
                    lambda kind, x: _E_r_wrong(kind, x, mistake="inverse")),
            Mistake("body-frame quaternion rate", "with w in frame 0, epsdot = (eta I - skew(eps)) w / 2; "
                    "+ skew(eps) is the rate for w in the body frame", lambda kind, x: _E_r_wrong(kind, x, mistake="body")),
            Mistake("direction cosines stacked by rows", "x_r stacks the columns r1, r2, r3 of R",
                    lambda kind, x: _E_r_wrong(kind, x, mistake="rows")),
            Mistake("transposed", "your matrix is the transpose of E_r", lambda kind, x: _E_r_wrong(kind, x, mistake="transposed")),
        )),
        Task(reference=ref.analytic_jacobian, points=1, hidden=_analytic_hidden, public=_public_analytic,
             mistakes=(
            Mistake("[w; v] order", "J0's rows are [v; w]: E_p multiplies the first three rows, E_r the last three",
                    lambda J, E_p, E_r: np.vstack([np.asarray(E_p, float) @ np.asarray(J, float).reshape(6, -1)[3:],
                                                   np.asarray(E_r, float) @ np.asarray(J, float).reshape(6, -1)[:3]])),
        )),
        Task(reference=ref.representation_singular, points=1, hidden=_singular_hidden, public=_public_singular,
             compare="bool", mistakes=(
            Mistake("ZYZ and ZYX swapped", "ZYZ loses a degree of freedom where sin(beta) = 0, ZYX where cos(beta) = 0",
                    _singular_swapped),
        )),
    ),
)
