# Part of the checks (exercises/checks/): shipped as source into each notebook's checks cell, so
# it imports only numpy, sympy, mpmath and the standard library, and its siblings.
"""Naming what is wrong with an answer, for a task as a whole: ``name_mistake``.

Generic diagnoses any numeric or symbolic answer can be tested for: hypotheses built from the
right answer (``generic_hypotheses``: negated, transposed, halves swapped, in the other
frame...), what a wrong answer shows on one case (``findings``: only one half right, scaled,
rows or columns missing...), why a case raised (``explain_raised``, from ``RAISED``), and what a
passed case rules out (``ruled_out``); one case's record of them (``case_record``), and the name
that fits every case, never a wrong one (``name_mistake``, where ``PLAIN`` names win).
"""

import itertools
import math

import numpy as np

from .comparisons import (_as_float_array, _is_numeric_array_like, _squeeze, allclose, compare, sympy_equal,
                          unit_left_null)
from .symbolic import SEED
from .wording import TINY, _one_line
from .wrong_values import AnyOf, UnitVectors


# --- naming what is wrong: known mistakes and generic diagnoses ------------------------------
#
# A name is given for a task as a whole, never from one case: a known mistake (or a generic
# diagnosis, such as "transposed") is named only when the answer matches it on every case it
# fails, and passes every case where that mistake would give the right answer too (for a bool
# answer: it fails exactly where the mistake differs from the right answer). Two known mistakes
# that fit equally well are both left unnamed: a wrong name is worse than none.


#: What an answer that is the same on every case looks like, and where to look: no guess at why.
_ALWAYS = {
    False: ("your function answers False on every case, also where the right answer is True: what it tests to "
            "answer True did not hold on any of them. On a case that expects True, print the value your test "
            "looks at and what it is compared with, and make sure your function can return True at all"),
    True: ("your function answers True on every case, also where the right answer is False: what it tests to "
           "answer True held on every one of them. On a case that expects False, print the value your test "
           "looks at and what it is compared with, and make sure your function can return False at all"),
}


def generic_hypotheses(kind, expected, args=(), names=None, **knobs):
    """Wrong answers built from the right one that a student often returns, for a numeric task.

    Parameters
    ----------
    kind : str
        The task's comparison: ``"allclose"`` answers get the hypotheses below, ``"bool"`` ones
        "always False" and "always True", the others none.
    expected : array_like or tuple of array_like
        The right answer of one case.
    args : sequence
        The case's arguments: a rotation among them (a ``(3, 3)`` orthonormal matrix with
        determinant 1) gives the hypotheses "the right answer in the other frame".
    names : sequence of str, optional
        The arguments' names, for the words (``R_ab``); ``argument 1`` and so on without them.
    **knobs
        The comparison's knobs (``rtol``, ``atol``).

    Returns
    -------
    list of (name, hint, value)
        Only the hypotheses whose value differs from ``expected`` on this case.

    Examples
    --------
    >>> [name for name, _, _ in generic_hypotheses("allclose", [[1.0, 2.0], [3.0, 4.0]])]
    ['negated', 'transposed', 'columns reversed', 'the inverse map']
    >>> [name for name, _, _ in generic_hypotheses("allclose", -2.5)]
    ['negated', 'squared', 'reciprocal', 'sign lost']
    """
    if kind == "bool":
        return [(f"always {v}", _ALWAYS[v], v)
                for v in (False, True) if isinstance(expected, (bool, np.bool_)) and bool(expected) != v]
    try:
        if kind == "allclose":
            return _generic_hypotheses(expected, args, names, knobs)
        if kind == "sympy_equal":
            return _symbolic_hypotheses(expected, knobs)
        if kind == "unit_left_null":
            return _direction_hypotheses(expected)
    except (TypeError, ValueError, IndexError, ArithmeticError, np.linalg.LinAlgError):
        pass
    return []


def _generic_hypotheses(expected, args, names, knobs):
    tol = {k: knobs[k] for k in ("rtol", "atol") if k in knobs}
    out = []
    if _several(expected):
        items = [np.asarray(v, dtype=float) for v in expected]
        out.append(("negated", "every sign of your answer is flipped: it is the negative of the right one",
                    tuple(-v for v in items)))
        if len(items) == 2 and _squeeze(items[0]).shape == _squeeze(items[1]).shape:
            out.append(("results swapped", "you return the two results in the opposite order",
                        (items[1], items[0])))
    else:
        e = _squeeze(np.asarray(expected, dtype=float))
        out.append(("negated", "every sign of your answer is flipped: it is the negative of the right one", -e))
        if e.ndim == 0 and np.isfinite(e):
            out += _scalar_hypotheses(float(e))
        if e.ndim == 2:
            out.append(("transposed", "your matrix is the transpose of the right one (rows and columns swapped)",
                        e.T))
            if e.shape[1] > 1:
                out.append(("columns reversed", "your columns are in reverse order: column i belongs to joint i "
                            "(or to the i-th variable)", e[:, ::-1]))
            if np.all(np.isfinite(e)) and min(e.shape) > 1:
                s_e = np.linalg.svd(e, compute_uv=False)
                if s_e[-1] > 1e-6 * s_e[0]:  # full rank, well conditioned: one (pseudo-)inverse, whatever the machine
                    out.append(("the inverse map", "your matrix maps the other way: it is the "
                                + ("inverse" if e.shape[0] == e.shape[1] else "pseudo-inverse")
                                + " of the right one (check which quantity the matrix takes and which it gives)",
                                np.linalg.pinv(e)))
        elif e.ndim == 1 and e.size > 1:
            out.append(("entries reversed", "your entries are in reverse order", e[::-1]))
        if e.ndim in (1, 2) and e.shape[0] == 6:
            out.append(("halves swapped", "your two halves are swapped: the first three rows must be the linear "
                        "part v and the last three the angular part w ([v; w])", np.concatenate([e[3:], e[:3]])))
        for k, a in enumerate(args):
            R = _rotation(a)
            if R is None:
                continue
            label = str(names[k]) if names is not None and k < len(names) else f"argument {k + 1}"
            label = _one_line(label, 30)
            for M, mark in ((R, ""), (R.T, "^T")):
                other = f"as if in the other frame; check which frame each vector is in, and which way {label} maps"
                if e.shape == (3, 3):
                    value = M @ e @ M.T
                    hint = f"your matrix is {label}{mark} M {label}{mark}^T, with M the right one, {other}"
                    hint = hint.replace("^T^T", "")
                elif e.ndim in (1, 2) and e.shape[0] in (3, 6):
                    B = M if e.shape[0] == 3 else np.block([[M, np.zeros((3, 3))], [np.zeros((3, 3)), M]])
                    value = B @ e
                    hint = f"your answer is {label}{mark} times the right one, {other}"
                else:
                    continue
                out.append((f"rotated by {label}{mark}", hint, value))
    seen, kept = set(), []
    for name, hint, value in out:
        if name in seen or compare("allclose", expected, value, **tol)[0]:
            continue
        seen.add(name)
        kept.append((name, hint, value))
    return kept


def _scalar_hypotheses(e):
    """The right number squared, its square root, its reciprocal, its absolute value (where
    each differs from it and is a real number)."""
    out = [("squared", "your answer is the square of the right one (a square root forgotten?)", e * e)]
    if e > 0:
        out.append(("square root", "your answer is the square root of the right one (a square root taken once "
                    "too often?)", math.sqrt(e)))
    if abs(e) > 1e-9:
        out.append(("reciprocal", "your answer is 1 over the right one", 1.0 / e))
    if e < 0:
        out.append(("sign lost", "your answer is the absolute value of the right one: its sign is lost", -e))
    return out


def _symbolic_hypotheses(expected, knobs):
    """For a SymPy answer: a matrix negated, transposed, with its columns reversed; an expression
    negated, squared, its absolute value, its reciprocal. Kept where they differ from it."""
    import sympy as sp

    out = []
    if isinstance(expected, sp.MatrixBase):
        out.append(("negated", "every sign of your answer is flipped: it is the negative of the right one", -expected))
        out.append(("transposed", "your matrix is the transpose of the right one (rows and columns swapped)",
                    expected.T))
        if expected.shape[1] > 1:
            out.append(("columns reversed", "your columns are in reverse order: column i belongs to joint i "
                        "(or to the i-th variable)", expected[:, ::-1]))
    elif isinstance(expected, sp.Expr) and not expected.is_zero:
        out.append(("negated", "your expression is the negative of the right one", -expected))
        out.append(("squared", "your expression is the square of the right one (a square root forgotten, or "
                    "det(J^T J) = det(J)^2 for det(J)?)", expected ** 2))
        out.append(("sign lost", "your expression is the absolute value of the right one: its sign is lost "
                    "(sqrt(x^2) = |x|)", sp.Abs(expected)))
        out.append(("reciprocal", "your expression is 1 over the right one", 1 / expected))
    seed = knobs.get("seed", SEED)
    kept = {k: knobs[k] for k in ("rtol", "atol", "points") if k in knobs}
    return [(n, h, v) for n, h, v in out if not sympy_equal(expected, v, seed=seed, **kept)[0]]


def _direction_hypotheses(expected):
    """For a lost direction (``unit_left_null``): the direction ``J`` produces most, the first
    left singular vector, when it is one line (the largest singular value alone); the last row of
    U for its last column, where every column of U is one line (``_last_rows_of_U``)."""
    J = np.asarray(expected["J"], dtype=float)
    if J.ndim != 2 or min(J.shape) < 1 or not np.all(np.isfinite(J)):
        return []
    U, s, _ = np.linalg.svd(J)
    out = []
    if not (s.size > 1 and s[0] - s[1] <= 1e-6 * max(1.0, s[0])):  # else which first direction is the machine's
        out.append(("the largest singular value's direction", "your direction is the one J produces most (the first "
                    "column of U, for the largest singular value), not the one it cannot produce (the last column, "
                    "for the smallest)", UnitVectors.spanned_by(U[:, 0])))
    row = _last_rows_of_U(J, U, s)
    if row is not None:
        out.append(("a row of U for a column", "your direction is the last row of U, U[-1], not its last column, "
                    "U[:, -1]: the singular vectors are the columns of U", row))
    return out


def _last_rows_of_U(J, U, s):
    """``U[-1]`` of J's SVD as the set of what any machine's SVD gives, when that is a few values:
    every column of U is one line (J's singular values, a tall J's missing ones counted as 0,
    all apart), its sign the machine's, so the row is known up to the sign of each entry.
    ``None`` where the columns are not lines, or where one of those values would pass."""
    m = J.shape[0]
    padded = np.concatenate([s, np.zeros(max(m - s.size, 0))])
    if m < 2 or m > 6 or np.min(np.abs(np.diff(padded))) <= 1e-6 * max(1.0, float(padded[0])):
        return None
    values = []
    for signs in itertools.product((1.0, -1.0), repeat=m - 1):  # the row's own sign: matched up to sign anyway
        values.append(U[-1] * np.array((1.0, *signs)))
    if any(unit_left_null({"J": J}, v)[0] for v in values):
        return None
    return AnyOf(values)


def _rotation(a):
    """``a`` as a rotation matrix, or ``None`` when it is not one (within 1e-9)."""
    if isinstance(a, (str, bytes, bool)) or a is None:
        return None
    try:
        R = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        return None
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        return None
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or abs(np.linalg.det(R) - 1.0) > 1e-9:
        return None
    return R


def findings(kind, expected, got, args=(), **knobs):
    """What a wrong numeric answer shows on one case, beyond a changed whole: ``[(name, hint)]``.

    Only the top or bottom half of a ``(6, ...)`` answer right; only the first or the second of
    two returned arrays right, or both of a wrong shape in the same way (a row too many at the
    start); only the columns of one kind of joint wrong (when a string of joint types is among
    ``args``); the right answer scaled by a constant; all zeros; rows or columns missing or extra.
    A SymPy answer: its rows or columns missing or extra; its floats rounded (it holds floats
    and is within ``ROUNDED_RTOL`` of the right answer).

    Examples
    --------
    >>> findings("allclose", [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [1.0, 2.0, 3.0, 0.0, 5.0, 6.0])
    [('angular part wrong', 'the first three rows (the linear part v) are right; the last three (the angular part w) are wrong')]
    >>> findings("allclose", [1.0, 2.0], [2.0, 4.0])
    [('scaled by 2', 'your answer is the right one times 2')]
    """
    try:
        if kind == "sympy_equal":
            seed = knobs.get("seed", SEED)
            return _symbolic_shape_findings(expected, got, seed, knobs) + _rounded_findings(expected, got, seed, knobs)
        if kind == "allclose":
            return _findings(expected, got, args, {k: knobs[k] for k in ("rtol", "atol") if k in knobs})
    except (TypeError, ValueError, IndexError, ArithmeticError):
        pass
    return []


def _several(expected):
    """Whether ``expected`` is several results (a tuple of arrays), not one array."""
    return isinstance(expected, tuple) or isinstance(expected, list) and not _is_numeric_array_like(expected)


def _findings(expected, got, args, tol):
    if _several(expected):
        if len(expected) != 2 or not isinstance(got, (tuple, list)) or len(got) != 2:
            return []
        first, second = (allclose(e, g, **tol)[0] for e, g in zip(expected, got))
        if first and not second:
            return [("second result wrong", "the first array you return is right; the second is wrong")]
        if second and not first:
            return [("first result wrong", "the second array you return is right; the first is wrong")]
        return _items_shape_findings(expected, got, tol) if not (first or second) else []
    e = _squeeze(np.asarray(expected, dtype=float))
    g, problem = _as_float_array(got)
    if problem:
        return []
    g = _squeeze(g)
    if not np.all(np.isfinite(g)) or not np.all(np.isfinite(e)) or e.size == 0:
        return []
    if g.shape != e.shape:
        return _numeric_shape_findings(e, g, tol)
    rtol, atol = tol.get("rtol", 1e-6), tol.get("atol", 1e-8)
    close = np.isclose(g, e, rtol=rtol, atol=atol)
    out = []
    if e.ndim in (1, 2) and e.shape[0] == 6:
        top, bottom = bool(close[:3].all()), bool(close[3:].all())
        if top and not bottom:
            out.append(("angular part wrong", "the first three rows (the linear part v) are right; the last three "
                        "(the angular part w) are wrong"))
        elif bottom and not top:
            out.append(("linear part wrong", "the last three rows (the angular part w) are right; the first three "
                        "(the linear part v) are wrong"))
    types = _joint_types(args)
    if types is not None and e.ndim == 2:
        axis = 1 if e.shape[1] == len(types) and e.shape[0] != len(types) or e.shape[0] == 6 else 0
        if e.shape[axis] == len(types):
            bad = {j for j in range(len(types)) if not np.take(close, j, axis=axis).all()}
            for joint, word, other in (("P", "prismatic", "revolute"), ("R", "revolute", "prismatic")):
                mine = {j for j, t in enumerate(types) if t == joint}
                if mine and bad == mine:
                    side = "columns" if axis == 1 else "rows"
                    out.append((f"{word} joints' {side} wrong", f"the {side} of the {word} joints are wrong; those "
                                f"of the {other} joints are right"))
    norm_e = float(np.vdot(e, e))
    if np.allclose(g, 0.0, atol=atol):
        out.append(("all zeros", "your answer is all zeros"))
    elif norm_e > 0:
        c = float(np.vdot(g, e)) / norm_e
        if abs(c - 1) > 1e-6 and abs(c + 1) > 1e-6 and np.allclose(g, c * e, rtol=rtol, atol=atol):
            words = {"57.2958": " (180/pi: the right answer in degrees, not radians)",
                     "0.0174533": " (pi/180: an angle converted to radians once too often?)"}
            out.append((f"scaled by {c:.6g}", f"your answer is the right one times {c:.6g}{words.get(f'{c:.6g}', '')}"))
    return out


#: What an exception's text says went wrong, as ``(pattern, name, hint)``: the first pattern the
#: message holds (lower case) names it. ``{shapes}`` is the case's array arguments and their sizes.
RAISED = (
    ("must be square", "a square-only operation on a non-square matrix",
     "det, inv, eig and solve need a square matrix, and this case's is not ({shapes}): the task allows "
     "non-square matrices; singular values (np.linalg.svd) exist for any shape"),
    ("dimensions except for the concatenation axis must match", "blocks that do not fit together",
     "the arrays you join (np.block, np.hstack, np.vstack, np.concatenate) do not fit for this case ({shapes}): "
     "size each block from the arrays beside it (np.zeros((A.shape[0], 3))), not with fixed numbers"),
    ("could not be broadcast together", "arrays of shapes that do not combine",
     "NumPy could not combine arrays of these shapes ({shapes}): * multiplies entry by entry (a matrix product "
     "is @), and + and - need arrays of the same shape"),
    ("mismatch in its core dimension", "a matrix product of sizes that do not fit",
     "in A @ B, A needs as many columns as B has rows, and here they differ ({shapes}): is a factor transposed, "
     "or are the factors in the wrong order?"),
    ("dtype('o')", "NumPy on SymPy objects",
     "a NumPy function got SymPy objects: on symbolic matrices and expressions use SymPy's own (M.det(), "
     "M.inv(), sp.sqrt, sp.sin), and np.array(M, dtype=float) only once every entry is a number"),
    ("loop of ufunc does not support argument", "NumPy on SymPy objects",
     "a NumPy function got SymPy objects: on symbolic matrices and expressions use SymPy's own (M.det(), "
     "M.inv(), sp.sqrt, sp.sin), and np.array(M, dtype=float) only once every entry is a number"),
    ("convert expression to float", "a SymPy expression where a number is needed",
     "float() or a NumPy function got a SymPy expression that still holds symbols: keep symbolic work in SymPy "
     "(sp.sin, M.det()), or substitute numbers first"),
)


def explain_raised(message, args=(), names=None):
    """Why a case raised, in words a student can act on, from the exception's text and the case's
    arguments: ``(name, hint)``, or ``None`` when the text says nothing :data:`RAISED` knows.

    Examples
    --------
    >>> name, hint = explain_raised("LinAlgError: Last 2 dimensions of the array must be square",
    ...                             [np.zeros((6, 7))], ["J"])
    >>> name, "(J: 6 x 7)" in hint
    ('a square-only operation on a non-square matrix', True)
    >>> explain_raised("ValueError: math domain error") is None
    True
    """
    text = str(message).lower()
    for pattern, name, hint in RAISED:
        if pattern in text:
            return name, hint.format(shapes=_array_shapes(args, names) or "see the case's inputs")
    return None


def _array_shapes(args, names):
    """The case's array arguments with their sizes, in words (``J: 6 x 7``)."""
    out = []
    for k, a in enumerate(args):
        if isinstance(a, (str, bytes, bool)) or a is None or isinstance(a, dict):
            continue
        try:
            shape = np.shape(a)
        except (TypeError, ValueError):
            continue
        if len(shape) in (1, 2) and np.size(a) > 1:
            label = _one_line(str(names[k]), 30) if names is not None and k < len(names) else f"argument {k + 1}"
            out.append(f"{label}: {' x '.join(str(d) for d in shape)}")
    return ", ".join(out)


def _shape_findings(e, g, same, add_columns):
    """What an answer of the wrong shape is, when it is part of the right one: its rows or its
    columns, some missing (at the start or at the end) or some extra; its first rows right and
    the rest of another size; the right columns added up. ``e`` and ``g`` are 2-D (NumPy arrays
    or SymPy matrices) of different shapes; ``same(a, b)`` compares two of the same shape as the
    task does, ``add_columns(a)`` is ``a`` times a column of ones."""
    (m, n), (p, q) = e.shape, g.shape

    def part(a, axis, k, count):
        return a[k:k + count, :] if axis == 0 else a[:, k:k + count]

    out = []
    for axis, size, got, word in ((0, m, p, "rows"), (1, n, q, "columns")):
        if (m, n)[1 - axis] != (p, q)[1 - axis] or got == size:
            continue
        small, large = (g, e) if got < size else (e, g)
        count, total = min(got, size), max(got, size)
        starts = [k for k in range(total - count + 1) if same(part(large, axis, k, count), small)]
        if not starts:
            lead = next((k for k in range(count, 0, -1) if same(part(e, axis, 0, k), part(g, axis, 0, k))), 0)
            if lead:
                out.append((f"first {word} right, then {word} of another size",
                            f"your first {lead} {word} are right; after them the right answer has {size - lead} "
                            f"{word} and yours {got - lead}"))
            continue
        where = ("at the end" if starts == [0] else "at the start" if starts == [total - count] else "in between")
        if got < size:
            out.append((f"{word} missing {where}", f"your {word} are right, but {size - got} of the {size} are "
                        f"missing {where}" + (" (column j belongs to joint j)" if word == "columns" else "")))
        else:
            out.append((f"extra {word} {where}", f"the right {word} are all in your answer, with {got - size} "
                        f"more {where}"))
    if q == 1 and p == m and n > 1 and same(add_columns(e), g):
        out.append(("columns added up", "your answer is the sum of the right columns (the matrix times a column of "
                    "ones), not the matrix itself"))
    return out


def _items_shape_findings(expected, got, tol):
    """What two returned arrays of the wrong shape both show (their rows one too many at the
    start, say), from :func:`_numeric_shape_findings` of each: only what both show."""
    each = []
    for e, g in zip(expected, got):
        e, (g, problem) = _squeeze(np.asarray(e, dtype=float)), _as_float_array(g)
        if problem or (g := _squeeze(g)).shape == e.shape or not (np.all(np.isfinite(e)) and np.all(np.isfinite(g))):
            return []
        each.append(dict(_numeric_shape_findings(e, g, tol)))
    return [(f"both arrays: {name}", f"in both arrays you return, {hint}") for name, hint in each[0].items()
            if name in each[1] and each[1][name] == hint]


def _numeric_shape_findings(e, g, tol):
    """:func:`_shape_findings` of two finite NumPy arrays of different shapes (1-D read as columns)."""
    if e.ndim == 1:
        e = e[:, None]
    if g.ndim == 1:
        g = g[:, None] if g.size != e.shape[1] or e.shape[1] == 1 else g[None, :]
    if e.ndim != 2 or g.ndim != 2:
        return []
    return _shape_findings(e, g, lambda a, b: a.shape == b.shape and allclose(a, b, **tol)[0],
                           lambda a: a.sum(axis=1, keepdims=True))


def _symbolic_shape_findings(expected, got, seed, knobs):
    """:func:`_shape_findings` of two SymPy matrices of different shapes, compared as ``sympy_equal`` does."""
    import sympy as sp

    if not isinstance(expected, sp.MatrixBase) or not isinstance(got, sp.MatrixBase) or expected.shape == got.shape:
        return []
    kept = {k: knobs[k] for k in ("rtol", "atol", "points") if k in knobs}
    return _shape_findings(expected, got,
                           lambda a, b: a.shape == b.shape and sympy_equal(a, b, seed=seed, **kept)[0],
                           lambda a: a * sp.ones(a.shape[1], 1))


#: How near the right answer a SymPy answer with rounded floats must be, at every test point,
#: for ``findings`` to say its numbers were rounded (the check asks ``RTOL``, about 1e-9).
ROUNDED_RTOL = 1e-6


def _rounded_findings(expected, got, seed, knobs):
    """A SymPy answer that holds floats (of fewer bits than a double's, or any where the right
    answer has none) and is within ``ROUNDED_RTOL`` of the right one at the test points, though
    not within what the check asks: its numbers were rounded."""
    import sympy as sp

    if not isinstance(got, (sp.Basic, sp.MatrixBase)) or not isinstance(expected, (sp.Basic, sp.MatrixBase)):
        return []
    kept = {k: knobs[k] for k in ("points", "max_nodes", "max_exponent") if k in knobs}
    if not sympy_equal(expected, got, seed=seed, rtol=ROUNDED_RTOL, atol=ROUNDED_RTOL, **kept)[0]:
        return []  # not near it, or refused before anything else touched it (too large)
    floats = got.atoms(sp.Float)
    if not any(f._prec < 53 for f in floats) and not (floats and not expected.atoms(sp.Float)):
        return []
    return [("rounded numbers", "your answer holds floating-point numbers and is within about 1e-6 of the right "
             "one at every test point, but not within the check's tolerance (about nine significant digits): were "
             "its numbers rounded (sp.N(..., k), or decimals typed with few digits)? Keep exact numbers "
             "(sp.Rational(4, 5), sp.pi) or floats at full precision")]


def _joint_types(args):
    for a in args:
        if isinstance(a, str) and a and set(a) <= {"R", "P"}:
            return a
    return None


def ruled_out(kind, expected, args=()):
    """The findings (their names, or the start of them) that a passed case contradicts: a right
    answer on a case that would show them. A pass on a case with a prismatic joint rules out
    "the prismatic joints' columns wrong"; one whose right answer is not zero, "scaled" and
    "all zeros"."""
    if kind != "allclose":
        return []
    out = []
    try:
        e = np.asarray(expected, dtype=float)
        if np.any(np.abs(e) > TINY):
            out += ["scaled by", "all zeros"]
    except (TypeError, ValueError):
        pass
    types = _joint_types(args)
    if types:
        out += [f"{word} joints'" for joint, word in (("P", "prismatic"), ("R", "revolute")) if joint in types]
    return out


#: Generic hypotheses that win over a known mistake with the same values: an answer that is
#: always False is no evidence of the reason a known mistake gives for being False.
PLAIN = ("always False", "always True")


def case_record(status, declared=(), generic=(), matched=(), found=(), ruled=()):
    """One case for ``name_mistake``: its status; the names of the known mistakes (``declared``)
    and of the generic hypotheses (``generic``) whose value is wrong on it; which of them the
    answer equals (``matched``); the answer's ``findings`` (``found``, names) and, for a passed
    case, what it rules out (``ruled``). A generic hypothesis named like a known mistake is left
    out: the known one speaks for it."""
    declared = list(declared)
    generic = [g for g in generic if g not in declared]
    return {"status": status, "differs": declared + generic, "declared": declared, "matched": list(matched),
            "found": list(found), "ruled_out": list(ruled)}


def name_mistake(cases):
    """The name of the mistake an answer makes on a task, from all its cases; ``None`` when unsure.

    Parameters
    ----------
    cases : list of dict
        One per case, with the keys ``status`` (``"passed"``, ``"wrong"``, or another status:
        an answer that raised cannot be named); ``differs``, the names of the hypotheses (known
        mistakes, then generic ones) whose value is wrong on this case; ``declared``, which of
        those names are the task's known mistakes; ``matched``, the names in ``differs`` that a
        wrong answer equals; ``found``, the names of a wrong answer's ``findings``; and
        ``ruled_out``, what a passed case rules out (see ``ruled_out``).

    Returns
    -------
    list of str or None
        One known mistake's name; or the generic hypotheses (or, failing those, the findings)
        that fit every case, all of them true of the answer; or ``None``.

    Examples
    --------
    >>> right = {"status": "passed", "differs": [], "declared": [], "matched": [], "found": [], "ruled_out": []}
    >>> off = {"status": "wrong", "differs": ["sign"], "declared": ["sign"], "matched": ["sign"], "found": [],
    ...        "ruled_out": []}
    >>> name_mistake([right, off])
    ['sign']
    >>> name_mistake([{**right, "differs": ["sign"]}, off]) is None  # right where the mistake is not
    True
    """
    failed = [c for c in cases if c.get("status") != "passed"]
    if failed and all(c.get("status") == "raised" for c in failed):  # explained alike (``explain_raised``), or not
        said = [f for f in failed[0].get("found", ()) if all(f in c.get("found", ()) for c in failed)]
        return said[:1] or None
    if not failed or any(c.get("status") != "wrong" for c in failed):
        return None
    declared, universe = set(), []
    for c in cases:
        declared.update(c.get("declared", ()))
        universe += [h for h in c.get("differs", ()) if h not in universe]

    def fits(h, c):
        if c.get("status") == "passed":
            return h not in c.get("differs", ())
        return h in c.get("matched", ())

    fitting = [h for h in universe if all(fits(h, c) for c in cases)]
    plain = [h for h in fitting if h in PLAIN]
    if plain:  # the simplest account of the answer: a known mistake that says the same says too much
        return plain[:1]
    known = [h for h in fitting if h in declared]
    if known:
        return known if len(known) == 1 else None
    if fitting:
        return fitting[:3]
    passed = [c for c in cases if c.get("status") == "passed"]
    found = [f for f in failed[0].get("found", ()) if all(f in c.get("found", ()) for c in failed)]
    found = [f for f in found if not any(f == r or f.startswith(r + " ") for c in passed for r in c.get("ruled_out", ()))]
    return found[:2] or None
