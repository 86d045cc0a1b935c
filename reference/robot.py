"""Robots: modified Denavit-Hartenberg tables, robot files, and forward kinematics.

A robot is a chain of ``n`` joints. Row ``i - 1`` of its table describes joint ``i`` in Craig's
*modified* convention, ``[alpha_{i-1}, a_{i-1}, d_i, theta_i]``, and the transform from frame
``i - 1`` to frame ``i`` is::

    T_{i-1,i} = RotX(alpha_{i-1}) @ TransX(a_{i-1}) @ RotZ(theta_i) @ TransZ(d_i)

A revolute joint adds its ``q`` to ``theta_i``; a prismatic joint adds its ``q`` to ``d_i`` and
keeps its ``theta_i``. Joint ``i`` moves about (or along) ``z_i``, the z axis of frame ``i``.

This is *not* the standard (distal) convention of Spong or of robotics-toolbox's ``DHRobot``:
there ``T = RotZ(theta) TransZ(d) TransX(a) RotX(alpha)`` and the same numbers describe a
different robot. Converting a table between the two moves frame n, so a Jacobian "of frame n"
changes with it.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .conventions import JOINT_TYPES, RIGID_TOL, DHTable, FloatArray, Transform, as_chain

__all__ = [
    "Robot",
    "RobotFileError",
    "load_robot",
    "dump_robot",
    "fk_all",
    "link_transform",
    "rot_x",
    "rot_y",
    "rot_z",
]

CONVENTION = "modified_dh"
_JOINT_KEYS = ("type", "alpha", "a", "d", "theta")
_REQUIRED_KEYS = ("convention", "joints")
_OPTIONAL_KEYS = ("name", "tool")


class RobotFileError(ValueError):
    """A robot file (or mapping) that does not follow the robot file format.

    The message names the offending field and the value found, e.g.
    ``joints[2].type: expected 'R' or 'P', got 'X'``.
    """


@dataclass(frozen=True)
class Robot:
    """A serial robot in modified DH form.

    Attributes
    ----------
    name : str
        A label for people; it plays no part in the kinematics.
    dh : (n, 4) ndarray
        Rows ``[alpha_{i-1}, a_{i-1}, d_i, theta_i]``, radians and metres.
    joint_types : str
        ``n`` letters, ``'R'`` (revolute) or ``'P'`` (prismatic).
    tool : (4, 4) ndarray
        ``^nT_e``, the end-effector frame in frame n (identity when there is no tool).

    Examples
    --------
    >>> r = Robot("planar-2r", [[0, 0, 0, 0], [0, 1, 0, 0]], "RR")
    >>> r.n, r.tool[:3, 3]
    (2, array([0., 0., 0.]))
    """

    name: str
    dh: DHTable
    joint_types: str
    tool: Transform = field(default_factory=lambda: np.eye(4))

    def __post_init__(self) -> None:
        dh, jt, _ = as_chain(self.dh, self.joint_types, np.zeros(len(self.joint_types)))
        tool = np.array(self.tool, dtype=np.float64)
        problem = _rigid_problem(tool)
        if problem:
            raise ValueError(f"tool: {problem}")
        dh.setflags(write=False)
        tool.setflags(write=False)
        object.__setattr__(self, "dh", dh)
        object.__setattr__(self, "joint_types", jt)
        object.__setattr__(self, "tool", tool)

    @property
    def n(self) -> int:
        """The number of joints."""
        return len(self.joint_types)

    def to_mapping(self) -> dict[str, Any]:
        """The robot in the robot file format, ready for ``json.dump``."""
        return {
            "name": self.name,
            "convention": CONVENTION,
            "joints": [
                {"type": t, "alpha": float(r[0]), "a": float(r[1]), "d": float(r[2]), "theta": float(r[3])}
                for t, r in zip(self.joint_types, self.dh)
            ],
            "tool": self.tool.tolist(),
        }

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Robot):
            return NotImplemented
        return (
            self.name == other.name
            and self.joint_types == other.joint_types
            and np.array_equal(self.dh, other.dh)
            and np.array_equal(self.tool, other.tool)
        )

    __hash__ = None  # type: ignore[assignment]  # holds arrays


def load_robot(path_or_mapping: str | os.PathLike | Mapping[str, Any]) -> Robot:
    """Read a robot from a robot file (JSON) or from an already-parsed mapping.

    Parameters
    ----------
    path_or_mapping : path or mapping
        A path to a ``.json`` robot file, or the mapping such a file holds.

    Returns
    -------
    Robot

    Raises
    ------
    RobotFileError
        For anything that is not exactly the robot file format: invalid JSON, missing or
        unknown keys, wrong types (a JSON ``true`` is not a number), non-finite numbers, a
        convention other than ``modified_dh``, a joint type other than ``R``/``P``, an empty
        joint list, or a tool that is not a 4x4 rigid transform. The message names the field.

    Examples
    --------
    >>> r = load_robot({"convention": "modified_dh",
    ...                 "joints": [{"type": "R", "alpha": 0, "a": 0, "d": 0, "theta": 0},
    ...                            {"type": "P", "alpha": 0, "a": 1, "d": 0, "theta": 0}]})
    >>> r.joint_types, r.dh.shape
    ('RP', (2, 4))
    >>> load_robot({"convention": "modified_dh",
    ...             "joints": [{"type": "X", "alpha": 0, "a": 0, "d": 0, "theta": 0}]})
    Traceback (most recent call last):
    ...
    reference.robot.RobotFileError: joints[0].type: expected 'R' or 'P', got 'X'
    """
    if isinstance(path_or_mapping, Mapping):
        return _parse(path_or_mapping, default_name="robot")
    path = Path(path_or_mapping)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise RobotFileError(f"{path}: not a text file (expected UTF-8 JSON)") from None
    except OSError as exc:
        raise RobotFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
    try:
        data = json.loads(text, object_pairs_hook=_no_duplicate_keys)  # NaN/Infinity: _number names the field
    except RobotFileError as exc:
        raise RobotFileError(f"{path}: {exc}") from None
    except json.JSONDecodeError as exc:
        raise RobotFileError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})") from None
    try:
        return _parse(data, default_name=path.stem)
    except RobotFileError as exc:
        raise RobotFileError(f"{path}: {exc}") from None


def dump_robot(robot: Robot, path: str | os.PathLike) -> None:
    """Write ``robot`` to ``path`` in the robot file format; ``load_robot`` reads it back equal.

    Examples
    --------
    >>> import tempfile, os
    >>> r = Robot("planar-2r", [[0, 0, 0, 0], [0, 1, 0, 0]], "RR")
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     dump_robot(r, os.path.join(tmp, "r.json"))
    ...     load_robot(os.path.join(tmp, "r.json")) == r
    True
    """
    text = json.dumps(robot.to_mapping(), indent=2, allow_nan=False)
    Path(path).write_text(text + "\n", encoding="utf-8")


def rot_x(angle: float) -> FloatArray:
    """``(3, 3)`` rotation by ``angle`` radians about x.

    Examples
    --------
    >>> rot_x(np.pi / 2) @ [0.0, 1.0, 0.0]
    array([0., 0., 1.])
    """
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> FloatArray:
    """``(3, 3)`` rotation by ``angle`` radians about y.

    Examples
    --------
    >>> rot_y(np.pi / 2) @ [0.0, 0.0, 1.0]
    array([1., 0., 0.])
    """
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> FloatArray:
    """``(3, 3)`` rotation by ``angle`` radians about z.

    Examples
    --------
    >>> rot_z(np.pi / 2) @ [1.0, 0.0, 0.0]
    array([0., 1., 0.])
    """
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def link_transform(alpha: float, a: float, d: float, theta: float) -> Transform:
    """``T_{i-1,i} = RotX(alpha) TransX(a) RotZ(theta) TransZ(d)``, a ``(4, 4)`` transform.

    Examples
    --------
    >>> link_transform(0.0, 1.0, 0.0, np.pi / 2)[:3, 3]   # a = 1 along x_{i-1}
    array([1., 0., 0.])
    """
    ca, sa = math.cos(alpha), math.sin(alpha)
    ct, st = math.cos(theta), math.sin(theta)
    return np.array(
        [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    ) + 0.0  # + 0.0 turns -0.0 into 0.0


def fk_all(dh: DHTable, joint_types: str, q: FloatArray) -> FloatArray:
    """Forward kinematics of every frame: the ``(n, 4, 4)`` stack of ``^0_iT``, i = 1..n.

    Parameters
    ----------
    dh : (n, 4) array_like
        Modified DH rows ``[alpha_{i-1}, a_{i-1}, d_i, theta_i]``.
    joint_types : str
        ``n`` letters, ``'R'`` or ``'P'``.
    q : (n,) array_like
        Joint values: added to ``theta_i`` (revolute) or to ``d_i`` (prismatic).

    Returns
    -------
    (n, 4, 4) ndarray
        ``T[i - 1]`` is ``^0_iT``; its rotation columns are frame i's axes in frame 0 and
        ``T[i - 1][:3, 3]`` is ``p_0i``. The tool, if any, is not included.

    Examples
    --------
    >>> T = fk_all([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [np.pi / 2, 0.0])
    >>> T.shape, T[1][:3, 3].round(12)
    ((2, 4, 4), array([0., 1., 0.]))
    """
    dh, joint_types, q = as_chain(dh, joint_types, q)
    T = np.empty((len(q), 4, 4))
    T_0i = np.eye(4)
    for i, (kind, (alpha, a, d, theta), qi) in enumerate(zip(joint_types, dh, q)):
        if kind == "R":
            theta = theta + qi
        else:
            d = d + qi
        T_0i = T_0i @ link_transform(alpha, a, d, theta)
        T[i] = T_0i
    return T


# --- robot file parsing -------------------------------------------------------------------


def _parse(data: Any, default_name: str) -> Robot:
    if not isinstance(data, Mapping):
        raise RobotFileError(f"top level: expected a JSON object, got {_json_type(data)}")
    _check_duplicates(data, "")
    for key in data:
        if key not in _REQUIRED_KEYS + _OPTIONAL_KEYS:
            allowed = ", ".join(_REQUIRED_KEYS + _OPTIONAL_KEYS)
            raise RobotFileError(f"{key}: unknown key (allowed: {allowed})")
    for key in _REQUIRED_KEYS:
        if key not in data:
            raise RobotFileError(f"{key}: missing required key")

    convention = data["convention"]
    if convention != CONVENTION:
        raise RobotFileError(f"convention: expected {CONVENTION!r}, got {convention!r}")

    name = data.get("name", default_name)
    if not isinstance(name, str):
        raise RobotFileError(f"name: expected a string, got {_json_type(name)} {name!r}")

    joints = data["joints"]
    if not isinstance(joints, list):
        raise RobotFileError(f"joints: expected a list of joints, got {_json_type(joints)}")
    if not joints:
        raise RobotFileError("joints: expected at least one joint, got an empty list")
    rows, types = [], []
    for i, joint in enumerate(joints):
        where = f"joints[{i}]"
        if not isinstance(joint, Mapping):
            raise RobotFileError(f"{where}: expected an object, got {_json_type(joint)}")
        _check_duplicates(joint, f"{where}.")
        for key in joint:
            if key not in _JOINT_KEYS:
                raise RobotFileError(f"{where}.{key}: unknown key (allowed: {', '.join(_JOINT_KEYS)})")
        for key in _JOINT_KEYS:
            if key not in joint:
                raise RobotFileError(f"{where}.{key}: missing required key")
        kind = joint["type"]
        if kind not in JOINT_TYPES or not isinstance(kind, str):
            raise RobotFileError(f"{where}.type: expected 'R' or 'P', got {kind!r}")
        types.append(kind)
        rows.append([_number(joint[k], f"{where}.{k}") for k in ("alpha", "a", "d", "theta")])

    tool = np.eye(4)
    if "tool" in data:
        tool = _tool(data["tool"])
    return Robot(name=name, dh=np.array(rows), joint_types="".join(types), tool=tool)


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RobotFileError(f"{where}: expected a number, got {_json_type(value)} {value!r}")
    try:
        x = float(value)
    except OverflowError:
        raise RobotFileError(f"{where}: expected a finite number, got {value!r}") from None
    if not math.isfinite(x):  # spelled as JSON spells it: NaN, Infinity, -Infinity
        raise RobotFileError(f"{where}: expected a finite number, got {json.dumps(x)}")
    return x


def _tool(value: Any) -> FloatArray:
    if not isinstance(value, list) or len(value) != 4:
        raise RobotFileError(f"tool: expected a 4x4 list of rows, got {_json_type(value)} {_short(value)}")
    rows = []
    for r, row in enumerate(value):
        if not isinstance(row, list) or len(row) != 4:
            raise RobotFileError(f"tool[{r}]: expected a row of 4 numbers, got {_short(row)}")
        rows.append([_number(x, f"tool[{r}][{c}]") for c, x in enumerate(row)])
    tool = np.array(rows)
    problem = _rigid_problem(tool)
    if problem:
        raise RobotFileError(f"tool: {problem}")
    return tool


def _rigid_problem(T: FloatArray) -> str | None:
    """Why ``T`` is not a rigid transform within ``RIGID_TOL``, or ``None`` when it is one."""
    if T.shape != (4, 4):
        return f"expected a 4x4 transform, got shape {T.shape}"
    if not np.all(np.isfinite(T)):
        return "expected finite numbers"
    if np.abs(T[3] - [0.0, 0.0, 0.0, 1.0]).max() > RIGID_TOL:
        return f"last row must be [0, 0, 0, 1], got {T[3].tolist()}"
    R = T[:3, :3]
    err = float(np.abs(R.T @ R - np.eye(3)).max())
    if err > RIGID_TOL:
        return f"rotation part is not orthonormal (largest error in R^T R - I is {err:.3g})"
    det = float(np.linalg.det(R))
    if abs(det - 1.0) > RIGID_TOL:
        return f"rotation part has determinant {det:.6g}, expected +1 (a reflection is not rigid)"
    return None


class _JSONObject(dict):
    """A parsed JSON object that remembers keys it saw twice, so the error can say where."""

    duplicates: tuple[str, ...] = ()


def _no_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out = _JSONObject()
    twice = []
    for key, value in pairs:
        if key in out:
            twice.append(key)
        out[key] = value
    out.duplicates = tuple(twice)
    return out


def _check_duplicates(mapping: Any, where: str) -> None:
    for key in getattr(mapping, "duplicates", ()):
        raise RobotFileError(f"{where}{key}: key appears twice")


def _json_type(value: Any) -> str:
    if isinstance(value, dict):
        return "an object"
    names = {bool: "a boolean", int: "a number", float: "a number", str: "a string", list: "a list",
             type(None): "null", dict: "an object"}
    return names.get(type(value), type(value).__name__)


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
