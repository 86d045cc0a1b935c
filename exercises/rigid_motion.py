"""Notebook 01 declared: skew matrices and the velocity of a point on a moving body."""

from __future__ import annotations

import numpy as np

import reference as ref

from .cases import random_rotation, rotation_zyx
from .common import as_form, pick_form
from .spec import Case, Exercise, Mistake, Task


def _vector(rng: np.random.Generator, j: int) -> np.ndarray:
    """Random vectors, with a unit axis and the zero vector among them."""
    if j % 10 == 3:
        return np.eye(3)[j % 3] * rng.choice([-1.0, 1.0])
    if j % 10 == 7:
        return np.zeros(3)
    return rng.uniform(-2.0, 2.0, size=3)


def _skew_hidden(rng, k):
    out = []
    for j in range(k):
        w = _vector(rng, j)
        out.append(Case(f"w = {np.round(w, 4).tolist()}", (as_form(w, pick_form(rng)),), shown={"w": w.tolist()}))
    return out


def _unskew_hidden(rng, k):
    out = []
    for j in range(k):
        S = ref.skew(_vector(rng, j))
        out.append(Case("S = skew of a random vector", (as_form(S, pick_form(rng)),), shown={"S": S.tolist()}))
    return out


def _point_velocity_hidden(rng, k):
    out = []
    for j in range(k):
        v_a, omega, p = (rng.uniform(-1.5, 1.5, size=3) for _ in range(3))
        args = [as_form(v_a, pick_form(rng)), as_form(omega, pick_form(rng)), as_form(p, pick_form(rng))]
        shown = {"v_a": v_a.tolist(), "omega": omega.tolist(), "p": p.tolist()}
        if j % 2 == 0:
            v_rel = rng.uniform(-1.0, 1.0, size=3)
            args.append(as_form(v_rel, pick_form(rng)))
            shown["v_rel"] = v_rel.tolist()
        label = "random motion" + (" with v_rel" if j % 2 == 0 else ", v_rel = None")
        out.append(Case(label, tuple(args), shown=shown))
    return out


def _point_velocity_in_base_hidden(rng, k):
    out = []
    kinds = ("uniform", "uniform", "identity", "uniform", "half_turn")
    for j in range(k):
        kind = kinds[j % len(kinds)]
        R_ba = random_rotation(rng, kind)
        v_a, omega, p_a = (rng.uniform(-1.5, 1.5, size=3) for _ in range(3))
        args = [as_form(R_ba, pick_form(rng)), as_form(v_a, pick_form(rng)), as_form(omega, pick_form(rng)),
                as_form(p_a, pick_form(rng))]
        shown = {"R_ba": R_ba.tolist(), "v_a": v_a.tolist(), "omega": omega.tolist(), "p_a": p_a.tolist()}
        if j % 2 == 1:
            v_rel_a = rng.uniform(-1.0, 1.0, size=3)
            args.append(as_form(v_rel_a, pick_form(rng)))
            shown["v_rel_a"] = v_rel_a.tolist()
        rotation = {"uniform": "a random rotation", "identity": "R_ba = I", "half_turn": "a half turn"}[kind]
        label = f"{rotation}" + (", with v_rel_a" if j % 2 == 1 else ", v_rel_a = None")
        out.append(Case(label, tuple(args), shown=shown))
    return out


def _public_skew():
    return [Case("w = [1, 2, 3]", ([1.0, 2.0, 3.0],)),
            Case("w = z axis", ((0.0, 0.0, 1.0),)),
            Case("w = [-0.5, 0.25, 2] as an ndarray", (np.array([-0.5, 0.25, 2.0]),))]


def _public_unskew():
    return [Case("S = skew([1, 2, 3])", ([[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]],)),
            Case("S = skew([-0.4, 1.5, 0.7]) as an ndarray", (ref.skew([-0.4, 1.5, 0.7]),))]


def _public_point_velocity():
    return [
        Case("spin about z, P on the x axis", ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])),
        Case("the worked example: moving, spinning frame with v_rel",
             ([0.5, 0.0, 0.0], [0.0, 0.0, 2.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.3])),
        Case("a general 3-D motion, v_rel = None", ([0.5, -0.2, 0.1], [0.3, -1.0, 2.0], [1.0, 0.5, -0.4])),
        Case("a general 3-D motion, every input an ndarray (v_rel too)",
             (np.array([-0.3, 0.4, 0.2]), np.array([1.2, 0.5, -0.7]), np.array([0.2, -0.6, 0.9]),
              np.array([0.1, 0.3, -0.2]))),
    ]


def _public_point_velocity_in_base():
    R_ba = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]  # A turned 90 degrees about z
    R_general = rotation_zyx(0.5, -0.7, 0.3)
    return [
        Case("A turned 90 degrees about z", (R_ba, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])),
        Case("A turned by Rz(0.5) Ry(-0.7) Rx(0.3), a general 3-D motion, v_rel_a = None",
             (R_general.tolist(), [0.2, -0.1, 0.3], [0.4, 0.9, -0.6], [1.0, 2.0, 0.5])),
        Case("A turned by Rz(0.5) Ry(-0.7) Rx(0.3), every input an ndarray (v_rel_a too)",
             (R_general, np.array([-0.3, 0.0, 0.4]), np.array([-0.8, 0.3, 1.1]), np.array([0.5, -1.0, 0.7]),
              np.array([0.6, 0.2, -0.4]))),
    ]


def _v(x):
    return np.asarray(x, dtype=float).reshape(3)


def _rel(v_rel):
    return np.zeros(3) if v_rel is None else _v(v_rel)


EXERCISE = Exercise(
    name="01_rigid_motion",
    title="Skew matrices and rigid motion",
    tasks=(
        Task(reference=ref.skew, points=1, hidden=_skew_hidden, public=_public_skew, mistakes=(
            Mistake("skew transposed", "skew(w) @ p must equal w x p; yours gives p x w: the matrix is transposed "
                    "(check the signs above the diagonal: row 0 is [0, -w3, w2])", lambda w: ref.skew(w).T),
        )),
        Task(reference=ref.unskew, points=1, hidden=_unskew_hidden, public=_public_unskew, mistakes=(
            Mistake("sign of w flipped", "w = (S[2,1], S[0,2], S[1,0]); yours has the opposite sign, as if read "
                    "from S transposed: (S[1,2], S[2,0], S[0,1])", lambda S: -ref.unskew(S)),
        )),
        Task(reference=ref.point_velocity, points=1, hidden=_point_velocity_hidden, public=_public_point_velocity,
             mistakes=(
            Mistake("cross product reversed", "the rotation adds omega x p, not p x omega",
                    lambda v_a, omega, p, v_rel=None: _v(v_a) + _rel(v_rel) + np.cross(_v(p), _v(omega))),
            Mistake("v_rel left out", "when v_rel is given, P also moves relative to A: add v_rel",
                    lambda v_a, omega, p, v_rel=None: _v(v_a) + np.cross(_v(omega), _v(p))),
            Mistake("v_a left out", "the whole frame A moves with v_a: add it",
                    lambda v_a, omega, p, v_rel=None: _rel(v_rel) + np.cross(_v(omega), _v(p))),
        )),
        Task(reference=ref.point_velocity_in_base, points=1, hidden=_point_velocity_in_base_hidden,
             public=_public_point_velocity_in_base, mistakes=(
            Mistake("p_a not rotated into B", "p_a is in A's coordinates: rotate it into B with R_ba before "
                    "the cross product (omega is in B already)", lambda R, v_a, w, p_a, v_rel_a=None:
                    _v(v_a) + np.asarray(R, float) @ _rel(v_rel_a) + np.cross(_v(w), _v(p_a))),
            Mistake("R for R^T", "R_ba maps A-coordinates to B; you used its transpose, which maps B to A",
                    lambda R, v_a, w, p_a, v_rel_a=None: ref.point_velocity_in_base(np.asarray(R, float).T, v_a, w, p_a, v_rel_a)),
            Mistake("cross product reversed", "the rotation adds omega x (R_ba p_a), not (R_ba p_a) x omega",
                    lambda R, v_a, w, p_a, v_rel_a=None: _v(v_a) + np.asarray(R, float) @ _rel(v_rel_a)
                    + np.cross(np.asarray(R, float) @ _v(p_a), _v(w))),
            Mistake("v_rel_a not rotated into B", "v_rel_a is in A's coordinates: rotate it into B with R_ba too",
                    lambda R, v_a, w, p_a, v_rel_a=None: _v(v_a) + _rel(v_rel_a) + np.cross(_v(w), np.asarray(R, float) @ _v(p_a))),
        )),
    ),
)
