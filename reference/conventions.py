"""Shapes, tolerances and argument checks shared by every reference module.

The course's conventions (see ``docs/CURRICULUM.md``) in one place:

* arrays are ``float64``; a vector is ``(3,)``, a rotation ``(3, 3)``, a homogeneous transform
  ``(4, 4)``, a Jacobian ``(6, n)`` with rows ``[v; omega]`` (linear first, angular second);
* a robot is a modified (Craig) Denavit-Hartenberg table, one row ``[alpha_{i-1}, a_{i-1}, d_i,
  theta_i]`` per joint, and a string of joint types, ``'R'`` or ``'P'``;
* ``R_ab`` maps coordinates in frame b to coordinates in frame a.

The aliases below only name shapes for readers; NumPy does not check them. The ``as_*``
helpers do: they turn array-likes into ``float64`` arrays and raise a ``ValueError`` that
names the argument when a shape or a value is wrong.
"""

from __future__ import annotations

from typing import Any, TypeAlias

import numpy as np
from numpy.typing import NDArray

FloatArray: TypeAlias = NDArray[np.float64]
Vector3: TypeAlias = FloatArray  # (3,)
Rotation: TypeAlias = FloatArray  # (3, 3)
Transform: TypeAlias = FloatArray  # (4, 4)
Jacobian: TypeAlias = FloatArray  # (6, n), rows [v; omega]
DHTable: TypeAlias = FloatArray  # (n, 4), rows [alpha_{i-1}, a_{i-1}, d_i, theta_i]

#: Tolerances a graded value is compared with, unless a task says otherwise.
RTOL = 1e-6
ATOL = 1e-8
#: Below this, a singular value (or sin/cos of an Euler angle) counts as zero.
SINGULAR_TOL = 1e-9
#: How far a robot file's tool may be from a rigid transform.
RIGID_TOL = 1e-9

JOINT_TYPES = ("R", "P")


def as_array(x: Any, name: str, shape: tuple[int | None, ...]) -> FloatArray:
    """Return ``x`` as a finite ``float64`` array of ``shape``; ``None`` in ``shape`` is any size.

    Axes of length one are dropped before the shape is checked when that makes the shape fit,
    so a column ``(3, 1)`` is accepted where ``(3,)`` is asked for.

    Examples
    --------
    >>> as_array([1, 2, 3], "p", (3,))
    array([1., 2., 3.])
    >>> as_array([[1], [2]], "p", (3,))
    Traceback (most recent call last):
    ...
    ValueError: p: expected shape (3,), got (2, 1)
    """
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected an array of numbers, got {type(x).__name__} ({exc})") from None
    if not _fits(arr.shape, shape):
        fitted = _drop_unit_axes(arr, shape)
        if fitted is None:
            want = tuple("n" if s is None else s for s in shape)
            raise ValueError(f"{name}: expected shape {_fmt(want)}, got {arr.shape}")
        arr = fitted
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite numbers, got {arr.tolist()!r}")
    return arr


def as_vector(x: Any, name: str, size: int = 3) -> FloatArray:
    """Return ``x`` as a finite ``(size,)`` ``float64`` vector.

    Examples
    --------
    >>> as_vector((0, 0, 1), "w")
    array([0., 0., 1.])
    """
    return as_array(x, name, (size,))


def as_rotation(x: Any, name: str) -> Rotation:
    """Return ``x`` as a ``(3, 3)`` rotation matrix, checking ``R.T @ R == I`` and ``det R == 1``.

    Examples
    --------
    >>> as_rotation(np.eye(3), "R_ab").shape
    (3, 3)
    >>> as_rotation(2 * np.eye(3), "R_ab")
    Traceback (most recent call last):
    ...
    ValueError: R_ab: not a rotation matrix (|R^T R - I| = 3, det R = 8)
    """
    R = as_array(x, name, (3, 3))
    err = float(np.abs(R.T @ R - np.eye(3)).max())
    det = float(np.linalg.det(R))
    if err > 1e-6 or abs(det - 1.0) > 1e-6:
        raise ValueError(f"{name}: not a rotation matrix (|R^T R - I| = {err:.3g}, det R = {det:.3g})")
    return R


def as_jacobian(x: Any, name: str, rows: int | None = 6) -> FloatArray:
    """Return ``x`` as a finite ``(rows, n)`` matrix; a single column may come as a flat vector.

    Examples
    --------
    >>> as_jacobian([1, 0, 0, 0, 0, 1], "J").shape
    (6, 1)
    >>> as_jacobian([[1, 2], [3, 4]], "J", rows=None).shape
    (2, 2)
    """
    if _ndim(x) == 1:
        x = np.reshape(x, (-1, 1))
    return as_array(x, name, (rows, None))


def as_chain(dh: Any, joint_types: Any, q: Any) -> tuple[DHTable, str, FloatArray]:
    """Check a robot's arguments together: ``dh`` ``(n, 4)``, ``joint_types`` n letters, ``q`` ``(n,)``.

    Examples
    --------
    >>> dh, jt, q = as_chain([[0, 0, 0, 0], [0, 1, 0, 0]], "RR", [0, 0])
    >>> dh.shape, jt, q.shape
    ((2, 4), 'RR', (2,))
    >>> as_chain([[0, 0, 0, 0]], "X", [0])
    Traceback (most recent call last):
    ...
    ValueError: joint_types: expected only 'R' or 'P', got 'X'
    """
    if _ndim(dh) == 1:  # a single row
        dh = [dh]
    dh_arr = as_array(dh, "dh", (None, 4))
    n = dh_arr.shape[0]
    if n == 0:
        raise ValueError("dh: expected at least one joint, got an empty table")
    if not isinstance(joint_types, str):
        try:
            joint_types = "".join(joint_types)
        except TypeError:
            raise ValueError(f"joint_types: expected a string of 'R'/'P', got {joint_types!r}") from None
    jt = joint_types.upper()
    if any(c not in JOINT_TYPES for c in jt):
        raise ValueError(f"joint_types: expected only 'R' or 'P', got {joint_types!r}")
    if len(jt) != n:
        raise ValueError(f"joint_types: expected {n} letters (one per dh row), got {len(jt)} ({joint_types!r})")
    q_arr = as_array(np.atleast_1d(q) if _ndim(q) == 0 else q, "q", (n,))
    return dh_arr, jt, q_arr


def _ndim(x: Any) -> int:
    try:
        return int(np.ndim(x))
    except (TypeError, ValueError):  # ragged or not numeric: as_array reports it
        return -1


def _drop_unit_axes(arr: FloatArray, shape: tuple[int | None, ...]) -> FloatArray | None:
    """``arr`` reshaped to ``shape`` when the two differ only by axes of length one, else ``None``."""
    actual = [s for s in arr.shape if s != 1]
    wanted = [s for s in shape if s != 1]
    if len(actual) != len(wanted) or not all(w is None or w == a for w, a in zip(wanted, actual)):
        return None
    sizes = iter(actual)
    return arr.reshape([1 if s == 1 else next(sizes) for s in shape])


def _fits(actual: tuple[int, ...], wanted: tuple[int | None, ...]) -> bool:
    return len(actual) == len(wanted) and all(w is None or a == w for a, w in zip(actual, wanted))


def _fmt(shape: tuple) -> str:
    inner = ", ".join(str(s) for s in shape)
    return f"({inner},)" if len(shape) == 1 else f"({inner})"
