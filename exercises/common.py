"""Pieces the notebook declarations share: argument forms, labels and shown inputs for robot cases."""

from __future__ import annotations

import numpy as np

from .cases import RobotCase, robot_cases
from .spec import Case

FORMS = ("list", "tuple", "ndarray")


def as_form(value: np.ndarray, form: str):
    """``value`` as a nested list, a nested tuple or an ndarray: graded functions accept all three."""
    arr = np.asarray(value, dtype=float)
    if form == "ndarray":
        return arr.copy()
    as_list = arr.tolist()
    if form == "tuple":
        return _tuplify(as_list)
    return as_list


def dealt(rng: np.random.Generator, kinds, k: int) -> list:
    """``k`` kinds, each of ``kinds`` in turn (the first ones when ``k`` is short), in an order
    drawn from ``rng``: every student gets each kind, and no position tells which kind it holds.

    Examples
    --------
    >>> sorted(dealt(np.random.default_rng(0), ("a", "b"), 4))
    ['a', 'a', 'b', 'b']
    """
    plan = [kinds[j % len(kinds)] for j in range(k)]
    return [plan[i] for i in rng.permutation(k)]


def pick_form(rng: np.random.Generator) -> str:
    """Mostly lists and arrays, sometimes tuples."""
    return str(rng.choice(FORMS, p=[0.45, 0.15, 0.40]))


def robot_label(case: RobotCase) -> str:
    n = case.robot.n
    mix = {"R": "all-revolute", "P": "all-prismatic", "mixed": "mixed"}[case.tags[1]]
    config = {"random": "a random configuration", "zero": "q = 0", "singular": "a singular configuration"}[case.tags[2]]
    tool = ", with a tool" if "tool" in case.tags else ""
    return f"{mix} {n}-joint robot {case.robot.joint_types} at {config}{tool}"


def robot_shown(case: RobotCase, **more) -> dict:
    shown = {
        "dh": np.round(case.robot.dh, 12).tolist(),
        "joint_types": case.robot.joint_types,
        "q": np.round(case.q, 12).tolist(),
    }
    shown.update(more)
    return shown


def robot_task_cases(rng: np.random.Generator, k: int, *, with_qd: bool = False, with_tool: bool = False) -> list[Case]:
    """``k`` cases ``(dh, joint_types, q[, qd][, p_tool])`` over the random robots of ``cases``."""
    out = []
    for rc in robot_cases(rng, k):
        form = pick_form(rng)
        args = [as_form(rc.robot.dh, form), rc.robot.joint_types, as_form(rc.q, pick_form(rng))]
        shown = robot_shown(rc)
        if with_qd:
            args.append(as_form(rc.qd, pick_form(rng)))
            shown["qd"] = np.round(rc.qd, 12).tolist()
        if with_tool:
            p_tool = rc.robot.tool[:3, 3] if "tool" in rc.tags else rng.uniform(-0.3, 0.3, size=3)
            args.append(as_form(p_tool, pick_form(rng)))
            shown["p_tool"] = np.round(p_tool, 12).tolist()
        out.append(Case(label=robot_label(rc), args=tuple(args), shown=shown, tags=rc.tags))
    return out


def _tuplify(x):
    return tuple(_tuplify(v) for v in x) if isinstance(x, list) else x
