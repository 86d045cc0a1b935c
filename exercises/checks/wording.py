# Part of the checks (exercises/checks/): shipped as source into each notebook's checks cell, so
# it imports only numpy, sympy, mpmath and the standard library, and its siblings.
"""The wording of the checks' messages: numbers, indices, values and expressions in words.

A number below ``TINY`` in size is shown as 0 (never ``3.05429e-34``), others with enough
significant digits to tell the expected and the returned number apart (``_digits_to_tell``);
an index in words (``row 1, column 2``); a student's text, repr or expression on one line and
cut to a length (``_one_line``, ``_short``, ``_describe``), never with a line break of theirs.
"""

import math

import numpy as np


#: Numbers below this size are shown as 0 in messages.
TINY = 1e-12


def _index(i):
    return "[" + ", ".join(str(int(k)) for k in i) + "]"


def _where(i):
    """An entry's index in words: ``entry 3`` of a vector, ``row 1, column 2`` of a matrix,
    ``item 0, row 1, column 2`` of a stack of matrices (all counted from 0)."""
    i = [int(k) for k in i]
    if len(i) == 1:
        return f"entry {i[0]}"
    if len(i) == 2:
        return f"row {i[0]}, column {i[1]}"
    if len(i) == 3:
        return f"item {i[0]}, row {i[1]}, column {i[2]}"
    return f"index {_index(i)}"


def _num(x, digits=6):
    """A number for a message: ``0`` below ``TINY`` in size (never ``3.05429e-34``), else
    ``digits`` significant digits."""
    x = float(x)
    if x != x or x in (math.inf, -math.inf):
        return str(x)
    if abs(x) < TINY:
        return "0"
    return f"{x:.{digits}g}"


def _digits_to_tell(a, b):
    """The fewest significant digits (6 at least) at which ``a`` and ``b`` print differently."""
    for d in (6, 8, 10, 12, 14, 17):
        if _num(a, d) != _num(b, d):
            return d
    return 17


def _one_line(text, limit=None):
    """``text`` on one line: line breaks and other control characters as spaces."""
    text = "".join(" " if (ord(c) < 32 or 0x7f <= ord(c) < 0xa0 or c in "\u2028\u2029") else c for c in str(text))
    if limit is not None and len(text) > limit:
        text = text[:limit - 3] + "..."
    return text


def _short(expr, limit=120, nodes=300):
    """``expr`` printed for a message, cut at ``limit`` characters; not printed at all (SymPy's
    printer sorts terms, slow on a long answer) past ``nodes`` nodes."""
    preorder = getattr(expr, "args", None) is not None
    if preorder:
        import sympy as sp

        for count, _ in enumerate(sp.preorder_traversal(expr)):
            if count >= nodes:
                return f"(an expression of more than {nodes} nodes)"
        expr = _full_floats(expr)
    elif _is_small_matrix(expr, nodes):
        expr = _full_floats(expr)
    return _one_line(str(expr), limit)


def _is_small_matrix(expr, nodes):
    import sympy as sp

    if not isinstance(expr, sp.MatrixBase):
        return False
    total = 0
    for entry in expr:
        for _ in sp.preorder_traversal(entry):
            total += 1
            if total >= nodes:
                return False
    return True


def _full_floats(expr):
    """``expr`` with each float of fewer bits than a double's (``sp.N(x, 8)``) printed as the
    number it is (``0.799999999813735``, not ``0.80000000`` or ``0.8``): its value is exact in a
    double, and SymPy prints a float only to its own precision, which hides the rounding."""
    import sympy as sp

    low = {}
    for f in expr.atoms(sp.Float):
        if f._prec < 53:
            full = sp.Float(float(f))
            if getattr(full, "_mpf_", None) == f._mpf_:  # the same number (not one a double rounds to 0 or inf)
                low[f] = full
    return expr.xreplace(low) if low else expr


def _describe(x):
    if isinstance(x, np.ndarray):
        return f"an array of shape {x.shape}"
    if isinstance(x, (list, tuple)):
        return f"a {type(x).__name__} of length {len(x)}"
    return f"{_one_line(type(x).__name__, 40)} {_one_line(repr(x), 60)}"
