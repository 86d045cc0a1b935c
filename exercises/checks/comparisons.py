# Part of the checks (exercises/checks/): shipped as source into each notebook's checks cell, so
# it imports only numpy, sympy, mpmath and the standard library, and its siblings.
"""The comparisons: ``compare(kind, expected, got, seed=..., reveal=..., **knobs) -> (ok, message)``.

The kinds: ``allclose`` (arrays and tuples of arrays; shapes compared after dropping axes of
length 1), ``allclose_up_to_sign``, ``bool`` (``exact_bool``), ``unit_left_null``,
``sympy_equal`` and ``zero_sets`` (their bounded evaluation is in ``symbolic.py``), and how an
answer is read as an array of numbers (``_as_float_array``, ``_squeeze``). The package's
docstring (``exercises/checks/__init__.py``) says what ``seed`` and ``reveal`` do.
"""

import numpy as np

from .symbolic import (ATOL, DIGITS, MAX_EXPONENT, MAX_NODES, MP_BUDGET, POINTS, RTOL, SEED, ZERO_REL, _compile,
                       _depends, _differ, _Meter, _ranges, _Refused, _rng, _vanishing, _zeros_along_lines)
from .wording import _describe, _digits_to_tell, _num, _short, _where


def compare(kind, expected, got, *, seed=SEED, reveal=True, **knobs):
    """Compare ``got`` with ``expected`` by ``kind``; return ``(ok, message)``."""
    try:
        judge = _KINDS[kind]
    except KeyError:
        raise ValueError(f"kind: unknown comparison {kind!r}") from None
    return judge(expected, got, seed=seed, reveal=reveal, **knobs)


def allclose(expected, got, rtol=1e-6, atol=1e-8, *, seed=SEED, reveal=True):
    if _several_arrays(expected):  # each returned array judged, and spoken of, on its own
        n = len(expected)
        items = got if isinstance(got, (tuple, list)) else \
            list(got) if isinstance(got, np.ndarray) and got.ndim >= 1 else None  # a stack of them is fine too
        if items is None or len(items) != n:
            return False, f"expected a tuple of {n} arrays, got {_describe(got)}"
        for k, (e, g) in enumerate(zip(expected, items)):
            which = f"the {_ordinal(k)} of the {_count_word(n)} arrays you return"
            want, (arr, problem) = np.asarray(e, dtype=float), _as_float_array(g)
            if problem:
                return False, f"{which}: {problem}"
            if _squeeze(want).shape != _squeeze(arr).shape:
                return False, f"{which} has shape {arr.shape}, expected {want.shape}"
            ok, message = allclose(want, arr, rtol=rtol, atol=atol, reveal=reveal)
            if not ok:
                return False, f"{which}: {message}"
        return True, "ok"
    want = np.asarray(expected, dtype=float)
    arr, problem = _as_float_array(got)
    if problem:
        return False, problem
    want_s, arr_s = _squeeze(want), _squeeze(arr)
    if want_s.shape != arr_s.shape:
        return False, f"wrong shape: expected {want.shape}, got {arr.shape}"
    if not np.all(np.isfinite(arr_s)):
        if arr_s.ndim == 0:
            if not reveal:
                return False, f"your answer {float(arr_s)} is not a finite number"
            return False, f"expected {_num(want_s)}, got {float(arr_s)} (not a finite number)"
        bad = [_where(i) for i in zip(*np.nonzero(~np.isfinite(arr_s)))]
        more = f" (and {len(bad) - 4} more)" if len(bad) > 4 else ""
        return False, f"non-finite entries (NaN or inf) at {'; '.join(bad[:4])}{more}"
    close = np.isclose(arr_s, want_s, rtol=rtol, atol=atol)
    if np.all(close):
        return True, "ok"
    if arr_s.ndim == 0:
        if not reveal:
            return False, f"your answer {_num(arr_s)} is wrong for this case"
        d = _digits_to_tell(want_s, arr_s)
        return False, f"expected {_num(want_s, d)}, got {_num(arr_s, d)}"
    wrong = list(zip(*np.nonzero(~close)))
    if reveal:
        shown = "; ".join(f"{_where(i)}: expected {_num(want_s[i], _digits_to_tell(want_s[i], arr_s[i]))}, "
                          f"got {_num(arr_s[i], _digits_to_tell(want_s[i], arr_s[i]))}" for i in wrong[:4])
    else:
        shown = "; ".join(f"{_where(i)}: yours {_num(arr_s[i])}" for i in wrong[:4])
    more = f" (and {len(wrong) - 4} more)" if len(wrong) > 4 else ""
    return False, f"{len(wrong)} of {max(arr_s.size, 1)} entries differ: {shown}{more}"


def allclose_up_to_sign(expected, got, rtol=1e-6, atol=1e-8, *, seed=SEED, reveal=True):
    ok, message = allclose(expected, got, rtol=rtol, atol=atol, reveal=reveal)
    if ok:
        return ok, message
    flipped = -np.asarray(expected, dtype=float)
    ok2, _ = allclose(flipped, got, rtol=rtol, atol=atol)
    return (True, "ok") if ok2 else (False, message + " (either sign would pass)")


def exact_bool(expected, got, *, seed=SEED, reveal=True):
    if isinstance(got, (bool, np.bool_)):
        if bool(got) == bool(expected):
            return True, "ok"
        if not reveal:
            return False, f"your answer {bool(got)} is wrong for this case"
        return False, f"expected {bool(expected)}, got {bool(got)}"
    return False, f"expected a bool (True or False), got {_describe(got)}"


def _plain(x):
    """``x`` with every symbol replaced by a plain one of the same name: ``q1`` is ``q1``,
    whatever assumptions (real, positive) either side declared it with."""
    import sympy as sp

    if isinstance(x, sp.MatrixBase):
        return sp.ImmutableMatrix(x.rows, x.cols, [_plain(e) for e in x])
    if isinstance(x, sp.Basic):  # only symbols that are not plain already: nothing rebuilt otherwise
        rule = {s: sp.Symbol(s.name) for s in x.free_symbols if isinstance(s, sp.Symbol) and s != sp.Symbol(s.name)}
        return x.xreplace(rule) if rule else x
    return x


def sympy_equal(expected, got, *, seed=SEED, reveal=True, rtol=RTOL, atol=ATOL, points=POINTS,
                digits=DIGITS, max_nodes=MAX_NODES, max_exponent=MAX_EXPONENT):
    """``got`` equals ``expected`` (an expression, or a Matrix entry by entry) in any form.

    Structurally equal entries pass at once; the others are evaluated at ``points`` random
    points drawn from ``seed`` (more are tried where the expected entry is not finite)."""
    import sympy as sp

    if not isinstance(got, (sp.Basic, sp.MatrixBase)):
        return False, f"expected a SymPy expression or Matrix, got {_describe(got)}"
    if isinstance(expected, sp.MatrixBase):
        if not isinstance(got, sp.MatrixBase):
            return False, f"expected a SymPy Matrix of shape {expected.shape}, got a scalar expression"
        if got.shape != expected.shape:
            return False, f"wrong shape: expected {expected.shape}, got {got.shape}"
        labels = [(r, c) for r in range(expected.rows) for c in range(expected.cols)]
        want, have = list(expected), list(got)
    else:
        if isinstance(got, sp.MatrixBase):
            if got.shape != (1, 1):
                return False, f"expected a single expression, got a Matrix of shape {got.shape}"
            got = got[0, 0]
        labels, want, have = [None], [expected], [got]
    want = [e if isinstance(e, sp.Basic) else sp.sympify(e) for e in want]  # ours: a plain 0 is fine
    try:  # bounded before anything else touches the student's expression
        _compile(have, max_nodes, max_exponent)
    except _Refused as exc:
        return False, str(exc)
    plain_want, plain_have = [_plain(e) for e in want], [_plain(g) for g in have]
    todo = [k for k in range(len(want)) if plain_want[k] != plain_have[k]]
    if not todo:
        return True, "ok"
    try:
        gprog = _compile([have[k] for k in todo], max_nodes, max_exponent)
        eprog = _compile([want[k] for k in todo])
    except _Refused as exc:
        return False, str(exc)
    wrong, checked, where = _differ(eprog, gprog, _ranges(want), seed, points, rtol, atol, digits)
    unchecked = [j for j in range(len(todo)) if j not in wrong and checked[j] < points]
    if not wrong and not unchecked:
        return True, "ok"
    stray = sorted(set(gprog.names) - set(eprog.names))
    note = ""
    if stray and wrong and _depends(gprog, where, stray, seed, rtol, atol, digits):
        note = f"; it depends on {', '.join(stray)}, which the right answer does not"
    if labels[0] is None:
        if not wrong:
            return False, "the right answer could not be evaluated at enough test points to judge yours"
        if wrong[0] == "not finite":
            return False, f"your expression is not a finite number at test points where the right answer is{note}"
        if not reveal:  # not even the student's own expression: it may hold the right one (theirs + 1)
            return False, f"your expression is not equal to the right answer: they differ at test points{note}"
        return False, f"expected an expression equal to {_short(expected, 400)}, got {_short(got, 400)}{note}"
    bad = sorted(wrong) + unchecked
    entries = [todo[j] for j in bad]
    first = entries[0]
    r, c = labels[first]
    count = f"{len(entries)} of {len(labels)} entries differ"
    if reveal:
        shown = f"expected {_short(want[first], 400)}, got {_short(have[first], 400)}"
        return False, f"{count}; the entry at row {r}, column {c}: {shown}{note}"
    listed = ", ".join(f"[{labels[k][0]}, {labels[k][1]}]" for k in entries[:8]) + (" ..." if len(entries) > 8 else "")
    infinite = [f"[{labels[todo[j]][0]}, {labels[todo[j]][1]}]" for j in bad if wrong.get(j) == "not finite"][:4]
    how = f"; yours is not a finite number at test points at {', '.join(infinite)}" if infinite else ""
    return False, f"{count} from the right ones (row, column, counted from 0): {listed}{how}{note}"


def zero_sets(expected, got, rel=ZERO_REL, *, seed=SEED, reveal=True, max_nodes=MAX_NODES,
              max_exponent=MAX_EXPONENT, digits=DIGITS, budget=MP_BUDGET):
    """``expected`` holds ``symbols`` (names), ``det`` (an expression), ``singular_points`` and
    ``regular_points`` (lists of configurations). ``got`` is a list of expressions.

    Passes when every singular point zeroes some returned expression, no regular point zeroes
    any (nor makes one not a finite real number), and every returned expression vanishes only
    where ``det`` does: checked at the zeros (sign changes, and touching zeros found as minima of
    ``|f|``) along coordinate lines through regular configurations, the lines placed by ``seed``.
    Values are computed in double precision where an error bound shows that decides, and in
    mpmath where it does not (a padded or badly cancelling expression)."""
    import mpmath
    import sympy as sp

    if isinstance(got, sp.Basic) and not isinstance(got, sp.MatrixBase):
        got = [got]
    if isinstance(got, sp.MatrixBase):
        got = list(got)
    if isinstance(got, (list, tuple)):  # a plain number (the [0] of an identically-zero det) is SymPy's too
        got = [sp.Integer(int(g)) if isinstance(g, (int, np.integer)) and not isinstance(g, (bool, np.bool_))
               else sp.Float(float(g)) if isinstance(g, (float, np.floating)) else g for g in got]
    if not isinstance(got, (list, tuple)) or not all(isinstance(g, sp.Basic) for g in got):
        return False, f"expected a list of SymPy expressions, got {_describe(got)}"
    names = [str(n) for n in expected["symbols"]]
    try:
        progs = [_compile([g], max_nodes, max_exponent) for g in got]
    except _Refused as exc:
        return False, str(exc)
    stray = set().union(*[p.names for p in progs]) - set(names)
    if stray:
        return False, f"expressions may only use {', '.join(names)}; found {', '.join(sorted(map(str, stray)))}"
    singular = np.array(expected["singular_points"], dtype=float).reshape(-1, len(names))
    regular = np.array(expected["regular_points"], dtype=float).reshape(-1, len(names))
    if not got:  # right when J is singular nowhere (a constant determinant)
        if len(singular):
            return False, "returned an empty list, but the Jacobian is singular somewhere"
        return True, "ok"
    det = _compile([expected["det"]])
    det_at = lambda X: det.floats(X, names, bounds=False)[0][0]  # noqa: E731 - the right answer's own, in doubles
    scale = max(1.0, float(np.nanmax(np.abs(det_at(regular))))) if len(regular) else 1.0
    meter = _Meter(budget)

    def at(p):
        return "(" + ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, p)) + ")"

    try:
        with mpmath.workdps(digits):
            at_singular = [_vanishing(f, names, singular, rel, meter) for f in progs]
            for k, p in enumerate(singular):
                if not any(flags[k] is True for flags in at_singular):
                    if not reveal:
                        return False, ("misses a singular set: at one of the test configurations where J is singular, "
                                       "none of your expressions is zero")
                    return False, (f"misses a singular set: det J = 0 at {at(p)}, but none of your expressions is "
                                   "zero there")
            for g, f in zip(got, progs):
                flags = _vanishing(f, names, regular, rel, meter)
                for k, p in enumerate(regular):
                    if flags[k] is None:
                        where = "one of the test configurations" if not reveal else at(p)
                        return False, f"{_short(g)} is not a finite real number at {where}"
                    if flags[k]:
                        if not reveal:
                            return False, (f"{_short(g)} is zero at one of the test configurations, where J is "
                                           "not singular")
                        return False, f"{_short(g)} is zero at {at(p)}, where J is not singular"
            rng = _rng(seed)
            pool = regular if len(regular) else singular  # det J = 0 everywhere: any start will do
            starts = pool[rng.permutation(len(pool))[:3]]
            offset = float(rng.uniform(0.0, 1.0))
            for g, f in zip(got, progs):
                zeros = _zeros_along_lines(f, names, starts, rel, offset, meter)
                if not len(zeros):
                    continue
                d = np.abs(det_at(zeros))
                bad = np.nonzero(~(d <= 1e-6 * scale))[0]
                if len(bad):
                    p = zeros[bad[0]]
                    if not reveal:  # the point would give away the test configuration it was found from
                        return False, (f"adds a set that is not singular: {_short(g)} = 0 at configurations "
                                       "where J is not singular")
                    return False, (f"adds a set that is not singular: {_short(g)} = 0 at {at(p)}, "
                                   f"but det J = {d[bad[0]]:.3g} there")
    except _Refused as exc:
        return False, str(exc)
    return True, "ok"


def unit_left_null(expected, got, tol=1e-6, *, seed=SEED, reveal=True):
    """``expected`` holds ``J`` (m x n); ``got`` must be a unit ``(m,)`` vector with ``J.T @ got = 0``."""
    J = np.asarray(expected["J"], dtype=float)
    arr, problem = _as_float_array(got)
    if problem:
        return False, problem
    u = _squeeze(arr)
    if u.shape != (J.shape[0],):
        return False, f"wrong shape: expected ({J.shape[0]},), a task-space direction, got {arr.shape}"
    if not np.all(np.isfinite(u)):
        return False, "non-finite entries (NaN or inf)"
    norm = float(np.linalg.norm(u))
    if abs(norm - 1.0) > tol:
        return False, f"not a unit vector: its length is {norm:.6g}"
    residual = float(np.linalg.norm(J.T @ u))
    if residual > tol * max(1.0, float(np.linalg.norm(J))):
        return False, f"J can produce this direction: |J^T u| = {residual:.3g}, expected 0"
    return True, "ok"


_KINDS = {
    "unit_left_null": unit_left_null,
    "allclose": allclose,
    "allclose_up_to_sign": allclose_up_to_sign,
    "bool": exact_bool,
    "sympy_equal": sympy_equal,
    "zero_sets": zero_sets,
}


# --- reading an answer as numbers ---------------------------------------------------------


def _as_float_array(got):
    if isinstance(got, (bool, np.bool_)):
        return None, f"expected an array of numbers, got a bool ({got})"
    if got is None:
        return None, "expected an array of numbers, got None"
    try:
        arr = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return None, f"expected an array of numbers, got {_describe(got)}"
    return arr, None


def _several_arrays(expected):
    """Whether ``expected`` is several results, each an array: a tuple (the arrays a function
    returns, even of one shape) holding arrays, or a list whose items do not make one array."""
    if isinstance(expected, tuple):
        return any(np.ndim(v) > 0 for v in expected)
    return isinstance(expected, list) and not _is_numeric_array_like(expected)


_ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth", "ninth", "tenth")
_COUNTS = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")


def _ordinal(k):
    """``first`` for 0, ``second`` for 1, ...; ``number 12`` past ten."""
    return _ORDINALS[k] if k < len(_ORDINALS) else f"number {k + 1}"


def _count_word(n):
    return _COUNTS[n] if n < len(_COUNTS) else str(n)


def _is_numeric_array_like(x):
    try:
        np.asarray(x, dtype=float)
        return True
    except (TypeError, ValueError):
        return False


def _squeeze(a):
    return a.reshape([s for s in a.shape if s != 1])
