# Comparisons of an answer with the expected value. One definition serves two places: the
# grader judges hidden cases with it in its own process, and `jgrade release` ships this source
# into each notebook's checks cell for the public checks. So it imports only numpy, sympy (and
# mpmath, which sympy depends on) and the standard library.
"""How a returned value is compared with the expected one.

A comparison is named by a ``kind`` and keyword knobs, e.g. ``("allclose", {"rtol": 1e-6})``::

    compare(kind, expected, got, seed=12345, reveal=False, **knobs) -> (ok, message)

``message`` says what was wrong (shape, type, which entries) for a student to read. Every kind
accepts the two keywords the grader passes to all of them:

``seed``
    an integer; the symbolic kinds draw their test points (and ``zero_sets`` its scan lines)
    from it. The grader passes a per-student, per-case seed so that no one can know the points
    in advance; the default, ``SEED``, keeps the public checks fixed. Kinds without random
    points ignore it.
``reveal``
    ``True`` (the default, the public checks) lets the message show the expected value.
    ``False`` (hidden cases) says only where and how the answer is wrong: shape, type, which
    entries, the student's own numbers there (not a symbolic entry of theirs: it may hold the
    right one, as in ``theirs + 1``); never the expected value nor anything it can be read from.

``matches_mistake(kind, expected, wrong, got, seed=..., reveal=..., **knobs)`` takes them too.

What is wrong is named for a task as a whole, from all its cases, by ``name_mistake``: a known
mistake, or a generic diagnosis of a numeric answer (``generic_hypotheses``: transposed, negated,
halves swapped, in the other frame...; ``findings``: only one half right, scaled...), and only
when it fits every case. The grader and the public checks both use it. A known mistake whose
value is not one value (a null space's vector, either sign; a number rounding decides) gives
the set of what it can return (``UnitVectors``, ``NumbersBetween``, ``AnyOf``), matched by what no
machine changes: which BLAS kernels either side runs cannot change a name.

Messages show numbers below ``TINY`` as 0, enough digits to tell the expected and the returned
number apart, indices in words (``row 1, column 2``), and never a line break of the student's.

Kinds: ``allclose`` (arrays and tuples of arrays; shapes compared after dropping axes of length
1), ``allclose_up_to_sign`` (``u`` or ``-u``), ``bool``, ``unit_left_null``, ``sympy_equal``
(any equal form) and ``zero_sets`` (lists of expressions judged by where they vanish).

The symbolic kinds never expand or simplify a student's expression: ``sympy_equal`` evaluates
both sides at random points with ``DIGITS`` significant digits (mpmath), and an entry passes
where ``|e(p) - g(p)| <= ATOL + RTOL * |e(p)|``, the scale taken from the expected value alone.
Before any evaluation an answer is refused (as wrong, with the reason) when its tree has more
than ``MAX_NODES`` nodes, a numeric exponent beyond ``MAX_EXPONENT``, a number beyond about
1e308, or an operation the check cannot evaluate. A symbol the expected answer does not have
is drawn at random like the others: the answer must not depend on it (an unsimplified
determinant may still hold ``q1``), and when it does the message names it.

>>> import sympy as sp
>>> q1, q2 = sp.symbols("q1 q2")
>>> compare("sympy_equal", sp.sin(2 * q1), 2 * sp.sin(q1) * sp.cos(q1))
(True, 'ok')
>>> compare("sympy_equal", sp.sin(q2), sp.sin(q2) + 10**15 * (sp.sin(q1)**2 + sp.cos(q1)**2 - 1))
(True, 'ok')
>>> compare("sympy_equal", sp.sin(q2), sp.cos(q2), seed=7, reveal=False)
(False, 'your expression is not equal to the right answer: they differ at test points')
>>> compare("allclose", [0.25, 0.5], [0.25, 0.75], reveal=False)
(False, '1 of 2 entries differ: entry 1: yours 0.75')
>>> compare("allclose", [[1.0, 3e-34], [0.0, 1.0]], [[1.0, 0.0], [0.1, 1.0]])
(False, '1 of 4 entries differ: row 1, column 0: expected 0, got 0.1')
"""

import math

import numpy as np

# --- the knobs of the symbolic kinds, and their defaults -------------------------------------

#: Seed of the test points when the caller gives none (the public checks).
SEED = 0
#: Points at which every entry of a ``sympy_equal`` answer must agree.
POINTS = 12
#: An entry agrees at a point when ``|e - g| <= ATOL + RTOL * |e|`` (``e`` the expected value).
RTOL = 1e-9
ATOL = 1e-12
#: Significant digits of the mpmath evaluation.
DIGITS = 50
#: Larger answers are refused before they are evaluated: nodes of the expression tree (counted
#: with repeats, all entries together), and the size of a numeric exponent.
MAX_NODES = 5000
MAX_EXPONENT = 100
#: ``zero_sets``: an expression vanishes at p when ``|f(p)| <= ZERO_REL * max(1, |f| near p)``.
ZERO_REL = 1e-7
#: ``zero_sets`` evaluates in double precision where that is provably accurate enough and in
#: mpmath where not; this many mpmath node evaluations at most, then the answer is refused.
MP_BUDGET = 150_000

#: Numbers below this size are shown as 0 in messages.
TINY = 1e-12

_MAG_BITS = 1024  # a value beyond 2**1024 (about 1e308) is not a finite number here
_SAFETY = 4.0  # on the double-precision error bounds
_U = 2.0 ** -53


def compare(kind, expected, got, *, seed=SEED, reveal=True, **knobs):
    """Compare ``got`` with ``expected`` by ``kind``; return ``(ok, message)``."""
    try:
        judge = _KINDS[kind]
    except KeyError:
        raise ValueError(f"kind: unknown comparison {kind!r}") from None
    return judge(expected, got, seed=seed, reveal=reveal, **knobs)


def allclose(expected, got, rtol=1e-6, atol=1e-8, *, seed=SEED, reveal=True):
    if isinstance(expected, (tuple, list)) and not _is_numeric_array_like(expected):
        if not isinstance(got, (tuple, list)) or len(got) != len(expected):
            return False, f"expected a tuple of {len(expected)} arrays, got {_describe(got)}"
        for k, (e, g) in enumerate(zip(expected, got)):
            ok, message = allclose(e, g, rtol=rtol, atol=atol, reveal=reveal)
            if not ok:
                return False, f"item {k} of the tuple: {message}"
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


def _differ(eprog, gprog, ranges, seed, points, rtol, atol, digits):
    """Entries of ``gprog`` that differ from ``eprog``'s at random points: ``({j: why}, checked,
    the first point where one differs)``. The expected answer's symbols are drawn from ``seed``
    alone, the answer's other symbols from a stream of their own: what a student adds does not
    move the points."""
    import mpmath

    names = sorted(eprog.names)
    others = sorted(set(gprog.names) - set(eprog.names))
    n = len(eprog.outputs)
    checked = [0] * n
    wrong = {}
    where = None
    rng, rng_others, rng_tail = _rng(seed), _rng(seed, 2), _rng(seed, 3)
    with mpmath.workdps(digits):
        rtol_, atol_ = mpmath.mpf(rtol), mpmath.mpf(atol)
        for _ in range(4 * points):
            drawn = zip([*names, *others], [*_draw(rng, names, ranges), *_draw(rng_others, others, {})])
            p = {name: _off_the_grid(x, rng_tail) for name, x in drawn}
            ev, gv = eprog.mp(p), gprog.mp(p)
            for j in range(n):
                if j in wrong or ev[j] is None:
                    continue  # a pole of the right answer says nothing
                if gv[j] is None:
                    wrong[j] = "not finite"
                elif abs(ev[j] - gv[j]) > atol_ + rtol_ * abs(ev[j]):
                    wrong[j] = "differs"
                else:
                    checked[j] += 1
                    continue
                where = where or p
            if all(j in wrong or checked[j] >= points for j in range(n)):
                break
    return wrong, checked, where


def _off_the_grid(x, rng):
    """``x`` as an mpmath number with digits beyond a double's, from the seed: a test point is then
    no binary fraction, so that ``sin(2**60 * pi * q)`` is not zero at every point drawn."""
    import mpmath

    tail = mpmath.mpf(int(rng.integers(1, 2**40))) / mpmath.mpf(int(rng.integers(2**40, 2**41)) | 1)
    return mpmath.mpf(float(x)) + tail * mpmath.mpf(10) ** -20


def _depends(prog, point, stray, seed, rtol, atol, digits):
    """Whether ``prog`` changes at ``point`` when only the ``stray`` symbols change."""
    import mpmath

    rng = _rng(seed, 1)
    with mpmath.workdps(digits):
        before = prog.mp(point)
        for _ in range(2):
            moved = {**point, **{s: mpmath.mpf(float(rng.uniform(-math.pi, math.pi))) for s in stray}}
            for a, b in zip(before, prog.mp(moved)):
                if (a is None) != (b is None) or a is not None and abs(a - b) > atol + rtol * abs(a):
                    return True
    return False


def _ranges(exprs):
    """Where each symbol of the expected answer is drawn: its sign, if it has one declared."""
    out = {}
    for e in exprs:
        for s in getattr(e, "free_symbols", ()):
            name = getattr(s, "name", None)
            if name is None or name in out:
                continue
            if s.is_positive:
                out[name] = (0.05, math.pi)
            elif s.is_negative:
                out[name] = (-math.pi, -0.05)
            elif s.is_nonnegative:
                out[name] = (0.0, math.pi)
            elif s.is_nonpositive:
                out[name] = (-math.pi, 0.0)
    return out


def _rng(seed, *more):
    """The generator of a seed: any integer (the grader's are up to 2**62), None for ``SEED``."""
    seed = SEED if seed is None else int(seed)
    return np.random.default_rng([abs(seed), int(seed < 0), *more])


def _draw(rng, names, ranges):
    return [rng.uniform(*ranges.get(name, (-math.pi, math.pi))) for name in names]


def _points(names, seed=SEED, count=POINTS):
    """The first ``count`` test points ``sympy_equal`` draws for symbols ``names`` (for tests)."""
    rng = _rng(seed)
    names = sorted(names)
    return [dict(zip(names, _draw(rng, names, {}))) for _ in range(count)]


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


def matches_mistake(kind, expected, wrong, got, *, seed=SEED, reveal=True, **knobs):
    """Whether ``got`` is the same (wrong) answer as ``wrong``, the value of a known mistake.

    Values are compared as the task compares answers; lists of singular conditions by where
    they vanish on the case's sample points, and lost directions up to sign. A set of values
    (``VALUE_SETS``) matches the answers it holds. ``reveal`` is accepted and ignored (the answer
    is a yes or no)."""
    if is_value_set(wrong):
        return wrong.holds(kind, expected, got, seed=seed, **knobs)
    if kind == "zero_sets":
        rel = knobs.get("rel", ZERO_REL)
        return _vanishing_pattern(expected, wrong, rel) == _vanishing_pattern(expected, got, rel) is not None
    if kind == "unit_left_null":
        return allclose_up_to_sign(wrong, got)[0]
    if kind == "allclose" and _same_with_nans(wrong, got, **{k: knobs[k] for k in ("rtol", "atol") if k in knobs}):
        return True  # NaN where the mistake gives NaN (a literal sqrt of a negative number, say)
    return compare(kind, wrong, got, seed=seed, **knobs)[0]


def _same_with_nans(a, b, rtol=1e-6, atol=1e-8):
    try:
        x, y = _squeeze(np.asarray(a, dtype=float)), _squeeze(np.asarray(b, dtype=float))
    except (TypeError, ValueError):
        return False
    return x.shape == y.shape and bool(np.isnan(x).any()) and bool(
        np.allclose(y, x, rtol=rtol, atol=atol, equal_nan=True))


def _vanishing_pattern(expected, exprs, rel=ZERO_REL):
    import mpmath
    import sympy as sp

    if isinstance(exprs, sp.Basic) and not isinstance(exprs, sp.MatrixBase):
        exprs = [exprs]
    if not isinstance(exprs, (list, tuple)) or not all(isinstance(e, sp.Basic) for e in exprs):
        return None
    names = [str(n) for n in expected["symbols"]]
    points = np.array([*expected["singular_points"], *expected["regular_points"]], dtype=float).reshape(-1, len(names))
    try:
        progs = [_compile([e], MAX_NODES, MAX_EXPONENT) for e in exprs]
        if set().union(*[p.names for p in progs]) - set(names):
            return None
        meter = _Meter(MP_BUDGET)
        with mpmath.workdps(DIGITS):
            flags = [_vanishing(f, names, points, rel, meter) for f in progs]
    except _Refused:
        return None
    return tuple(any(f[k] is True for f in flags) for k in range(len(points)))


# --- known-wrong values that are not one value ------------------------------------------------
#
# A known mistake can have more than one value on a case, and which of them a student's function
# returns is then decided by the machine it runs on, not by the mistake: the vector of a null
# space that an SVD happens to return (any vector of it when the null space is not a line, either
# sign when it is), a number that rounding puts on either side of 0 (det(J J^T) of a singular J).
# Such a mistake gives the set of what it can return (``UnitVectors``, ``NumbersBetween``,
# ``AnyOf``), described by what no machine changes (the subspace, the interval), and an answer is
# the mistake's when it is in the set. Naming keeps its rule: a failed case speaks for a mistake
# whose set holds the answer, and a passed case speaks against it only when no value of the set
# would pass there (``may_also_be_right``).

#: How far from a unit vector, and from its subspace, an answer may be and still be one of
#: ``UnitVectors`` (``unit_left_null``'s own tolerance).
UNIT_TOL = 1e-6


class UnitVectors:
    """Any unit vector of a subspace, of either sign: the ``(n,)`` vectors ``u`` with ``P u = u``.

    Judged as ``unit_left_null`` answers are: ``expected`` holds ``J``, and a unit vector passes
    when ``|J^T u| <= tol * max(1, |J|)``.

    Parameters
    ----------
    projector : (n, n) array_like
        The orthogonal projector ``P`` onto the subspace. Unlike a basis it is one matrix for one
        subspace, whichever basis a machine's SVD returns.

    Examples
    --------
    >>> plane = UnitVectors.spanned_by([[1.0, 1.0], [1.0, -1.0], [0.0, 0.0]])
    >>> plane.holds("unit_left_null", None, [0.6, -0.8, 0.0]), plane.holds("unit_left_null", None, [0, 0, 1.0])
    (True, False)
    >>> expected = {"J": [[0.0], [0.0], [1.0]]}  # J^T u = 0 for every u of the plane: each is right
    >>> plane.can_pass("unit_left_null", expected), plane.can_fail("unit_left_null", expected)
    (True, False)
    """

    form = "unit vectors"

    def __init__(self, projector):
        self.projector = np.asarray(projector, dtype=float)

    @classmethod
    def spanned_by(cls, basis):
        """The unit vectors of the span of ``basis``: one ``(n,)`` vector or ``(n, d)`` independent columns."""
        B = np.asarray(basis, dtype=float)
        Q, _ = np.linalg.qr(B[:, None] if B.ndim == 1 else B)
        return cls(Q @ Q.T)

    def plain(self):
        """What the wire format carries of it (``UnitVectors(*plain)`` builds it again)."""
        return (self.projector,)

    def basis(self):
        """Orthonormal ``(n, d)`` columns that span the subspace (one of its many bases)."""
        w, V = np.linalg.eigh((self.projector + self.projector.T) / 2)
        return V[:, w > 0.5]

    def holds(self, kind, expected, got, *, seed=SEED, tol=UNIT_TOL):
        """Whether ``got`` is a unit vector of the subspace (within ``tol``), of either sign."""
        _only(kind, ("unit_left_null",), self)
        arr, problem = _as_float_array(got)
        if problem:
            return False
        u = _squeeze(arr)
        if u.shape != (self.projector.shape[0],) or not np.all(np.isfinite(u)):
            return False
        if abs(float(np.linalg.norm(u)) - 1.0) > tol:
            return False
        return float(np.linalg.norm(self.projector @ u - u)) <= tol

    def can_pass(self, kind, expected, *, seed=SEED, tol=UNIT_TOL):
        """Whether some vector of the subspace is a right answer (it meets ``J``'s left null space)."""
        lowest, _ = self._residuals(kind, expected, tol)
        return lowest <= 1.0

    def can_fail(self, kind, expected, *, seed=SEED, tol=UNIT_TOL):
        """Whether some vector of the subspace is a wrong answer."""
        _, highest = self._residuals(kind, expected, tol)
        return highest > 1.0

    def _residuals(self, kind, expected, tol):
        """The least and the largest ``|J^T u|`` over the subspace's unit vectors, in units of the
        largest ``unit_left_null`` lets pass (``inf`` when the vectors have the wrong length)."""
        _only(kind, ("unit_left_null",), self)
        J = np.asarray(expected["J"], dtype=float)
        if J.shape[0] != self.projector.shape[0]:
            return math.inf, math.inf
        B = self.basis()
        s = np.linalg.svd(J.T @ B, compute_uv=False) / (tol * max(1.0, float(np.linalg.norm(J))))
        # more basis vectors than J has columns: a combination of them is in J^T's null space
        lowest = 0.0 if B.shape[1] > s.size else float(s.min())
        return lowest, float(s.max())


class NumbersBetween:
    """Any number from ``low`` to ``high``, and NaN too when ``nan``: a number that rounding decides.

    Judged as ``allclose`` answers are: a number this close to the interval (``atol + rtol *
    |bound|``) is in it, and one of them passes when it is close to the expected value.

    Examples
    --------
    >>> noise = NumbersBetween(0.0, 2e-7, nan=True)  # sqrt of a determinant that rounds to either side of 0
    >>> [noise.holds("allclose", 0.0, g) for g in (float("nan"), 1e-7, 1e-3)]
    [True, True, False]
    >>> noise.can_pass("allclose", 0.0), noise.can_fail("allclose", 0.0)
    (True, True)
    """

    form = "numbers between"

    def __init__(self, low, high, nan=False):
        self.low, self.high, self.nan = float(low), float(high), bool(nan)

    def plain(self):
        """What the wire format carries of it (``NumbersBetween(*plain)`` builds it again)."""
        return (self.low, self.high, self.nan)

    def holds(self, kind, expected, got, *, seed=SEED, rtol=1e-6, atol=1e-8):
        """Whether ``got`` is one number (any shape of one entry) in the interval, or NaN when that is allowed."""
        _only(kind, ("allclose",), self)
        arr, problem = _as_float_array(got)
        if problem or arr.size != 1:
            return False
        g = float(arr.reshape(-1)[0])
        if math.isnan(g):
            return self.nan
        return self.low - (atol + rtol * abs(self.low)) <= g <= self.high + (atol + rtol * abs(self.high))

    def can_pass(self, kind, expected, *, seed=SEED, rtol=1e-6, atol=1e-8):
        """Whether a number of the interval is close to ``expected``."""
        lo, hi = self._passing(kind, expected, rtol, atol)
        return self.low <= hi and self.high >= lo

    def can_fail(self, kind, expected, *, seed=SEED, rtol=1e-6, atol=1e-8):
        """Whether a value of the set (NaN, or a number of the interval) is not close to ``expected``."""
        lo, hi = self._passing(kind, expected, rtol, atol)
        return self.nan or self.low < lo or self.high > hi

    def _passing(self, kind, expected, rtol, atol):
        """The numbers ``allclose`` lets pass: ``|g - e| <= atol + rtol * |e|``."""
        _only(kind, ("allclose",), self)
        e = float(np.asarray(expected, dtype=float).reshape(-1)[0])
        return e - (atol + rtol * abs(e)), e + (atol + rtol * abs(e))


class AnyOf:
    """Any one of a few values, each judged as the task judges answers: ``AnyOf((True, False))`` is
    a test that rounding decides.

    Examples
    --------
    >>> either = AnyOf((True, False))
    >>> either.holds("bool", True, False), either.can_pass("bool", True), either.can_fail("bool", True)
    (True, True, True)
    """

    form = "any of"

    def __init__(self, values):
        self.values = tuple(values)

    def plain(self):
        """What the wire format carries of it (``AnyOf(*plain)`` builds it again)."""
        return (self.values,)

    def holds(self, kind, expected, got, *, seed=SEED, **knobs):
        """Whether ``got`` is (as ``matches_mistake`` tells) one of the values."""
        return any(matches_mistake(kind, expected, v, got, seed=seed, **knobs) for v in self.values)

    def can_pass(self, kind, expected, *, seed=SEED, **knobs):
        """Whether one of the values passes the task's comparison with ``expected``."""
        return any(compare(kind, expected, v, seed=seed, **knobs)[0] for v in self.values)

    def can_fail(self, kind, expected, *, seed=SEED, **knobs):
        """Whether one of the values fails it."""
        return not all(compare(kind, expected, v, seed=seed, **knobs)[0] for v in self.values)


#: The kinds of set a known-wrong value can be, by the name a notebook's public data gives them.
VALUE_SETS = {kind.form: kind for kind in (UnitVectors, NumbersBetween, AnyOf)}


def _only(kind, kinds, value_set):
    if kind not in kinds:
        raise ValueError(f"kind: {type(value_set).__name__} is judged as {' or '.join(kinds)} answers, not {kind!r}")


def is_value_set(value):
    """Whether a known-wrong value is a set of values (``VALUE_SETS``) rather than one value."""
    return isinstance(value, tuple(VALUE_SETS.values()))


def mistake_can_fail(kind, expected, wrong, **knobs):
    """Whether a known mistake is wrong on a case: its value fails, or (a set) some value of it does.

    >>> mistake_can_fail("bool", True, False), mistake_can_fail("bool", True, AnyOf((True, True)))
    (True, False)
    """
    if is_value_set(wrong):
        return wrong.can_fail(kind, expected, **knobs)
    return not compare(kind, expected, wrong, **knobs)[0]


def may_also_be_right(kind, expected, wrong, **knobs):
    """Whether a known-wrong value found wrong on a case (``mistake_can_fail``) may be right there
    too: a set some value of which passes. A pass on that case then says nothing against the
    mistake. One value found wrong never is, and is not compared again.

    >>> may_also_be_right("bool", True, False), may_also_be_right("bool", True, AnyOf((True, False)))
    (False, True)
    """
    return is_value_set(wrong) and wrong.can_pass(kind, expected, **knobs)


def known_wrong_data(value):
    """``(form, plain)``: a known-wrong value as a notebook's public data holds it, the name of its
    kind of set (``None`` for one value) and what the wire format carries (``known_wrong_value``
    builds the value again).

    >>> known_wrong_data(AnyOf((True, False))), known_wrong_data(0.5)
    (('any of', ((True, False),)), (None, 0.5))
    """
    if is_value_set(value):
        return value.form, value.plain()
    return None, value


def known_wrong_value(form, plain):
    """The known-wrong value that ``known_wrong_data`` gave ``(form, plain)`` for."""
    if form is None:
        return plain
    try:
        kind = VALUE_SETS[form]
    except KeyError:
        raise ValueError(f"set: unknown kind of known-wrong value {form!r}") from None
    return kind(*plain)


# --- naming what is wrong: known mistakes and generic diagnoses ------------------------------
#
# A name is given for a task as a whole, never from one case: a known mistake (or a generic
# diagnosis, such as "transposed") is named only when the answer matches it on every case it
# fails, and passes every case where that mistake would give the right answer too (for a bool
# answer: it fails exactly where the mistake differs from the right answer). Two known mistakes
# that fit equally well are both left unnamed: a wrong name is worse than none.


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
        return [(f"always {v}", f"your function answers {v} on every case, also where the right answer is {not v}", v)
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
    left singular vector, when it is one line (the largest singular value alone)."""
    J = np.asarray(expected["J"], dtype=float)
    if J.ndim != 2 or min(J.shape) < 1 or not np.all(np.isfinite(J)):
        return []
    U, s, _ = np.linalg.svd(J)
    if s.size > 1 and s[0] - s[1] <= 1e-6 * max(1.0, s[0]):
        return []  # no one first direction: which one an SVD returns is the machine's
    return [("the largest singular value's direction", "your direction is the one J produces most (the first "
             "column of U, for the largest singular value), not the one it cannot produce (the last column, "
             "for the smallest)", UnitVectors.spanned_by(U[:, 0]))]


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
    two returned arrays right; only the columns of one kind of joint wrong (when a string of
    joint types is among ``args``); the right answer scaled by a constant; all zeros.

    Examples
    --------
    >>> findings("allclose", [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [1.0, 2.0, 3.0, 0.0, 5.0, 6.0])
    [('angular part wrong', 'the first three rows (the linear part v) are right; the last three (the angular part w) are wrong')]
    >>> findings("allclose", [1.0, 2.0], [2.0, 4.0])
    [('scaled by 2', 'your answer is the right one times 2')]
    """
    try:
        if kind == "sympy_equal":
            return _symbolic_shape_findings(expected, got, knobs.get("seed", SEED), knobs)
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
        return []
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


_KINDS = {
    "unit_left_null": unit_left_null,
    "allclose": allclose,
    "allclose_up_to_sign": allclose_up_to_sign,
    "bool": exact_bool,
    "sympy_equal": sympy_equal,
    "zero_sets": zero_sets,
}


def lambdified(args, expr):
    """``expr`` as a Python function of ``args`` (math module), without lambdify's docstring (the
    printed expression, half of lambdify's time). The case generators use it too."""
    import sympy as sp

    return sp.lambdify(args, expr, "math", docstring_limit=0)


# --- evaluating an expression at points, boundedly -------------------------------------------


class _Refused(ValueError):
    """An answer the check will not evaluate (too large, a huge power, an unknown operation): a
    wrong answer, and the message says why."""


class _Meter:
    """Counts the mpmath work of one comparison; past ``budget`` node evaluations it refuses."""

    def __init__(self, budget):
        self.left = budget

    def spend(self, nodes):
        self.left -= nodes
        if self.left < 0:
            raise _Refused("your expressions lose too much precision in double arithmetic to be checked in "
                           "reasonable time (large terms that cancel?): write them in a simpler form")


_SYM, _NUM, _BAD, _ADD, _MUL, _POWI, _POW, _FN = range(8)


_TABLES = {}


def _mp_functions():
    """The SymPy functions an answer may use, and their mpmath counterparts."""
    if not _TABLES:
        import mpmath
        import sympy as sp

        _TABLES.update({
            sp.sin: mpmath.sin, sp.cos: mpmath.cos, sp.tan: mpmath.tan, sp.cot: mpmath.cot,
            sp.sec: mpmath.sec, sp.csc: mpmath.csc, sp.asin: mpmath.asin, sp.acos: mpmath.acos,
            sp.atan: mpmath.atan, sp.acot: mpmath.acot, sp.atan2: mpmath.atan2,
            sp.sinh: mpmath.sinh, sp.cosh: mpmath.cosh, sp.tanh: mpmath.tanh, sp.asinh: mpmath.asinh,
            sp.acosh: mpmath.acosh, sp.atanh: mpmath.atanh, sp.exp: mpmath.exp, sp.log: mpmath.log,
            sp.Abs: abs, sp.sign: mpmath.sign, sp.re: mpmath.re, sp.im: mpmath.im,
            sp.conjugate: mpmath.conj, sp.Max: max, sp.Min: min,
        })
    return _TABLES


class _Program:
    """Expressions compiled once into steps in dependency order (shared subtrees once), then
    evaluated at points: in mpmath (``mp``), or in doubles with an error bound (``floats``)."""

    def __init__(self, steps, outputs, names):
        self.steps, self.outputs, self.names = steps, outputs, names
        self._consts = {}

    def _mp_consts(self):
        import mpmath
        import sympy as sp

        prec = mpmath.mp.prec
        if prec not in self._consts:
            table = {}
            for i, (code, _, node) in enumerate(self.steps):
                if code != _NUM:
                    continue
                if node.is_Integer:
                    table[i] = mpmath.mpf(int(node))
                elif node.is_Rational:
                    table[i] = mpmath.mpf(int(node.p)) / int(node.q)
                elif node.is_Float:
                    table[i] = mpmath.mpf(node._mpf_)
                elif node is sp.pi:
                    table[i] = +mpmath.pi
                elif node is sp.E:
                    table[i] = +mpmath.e
                elif node is sp.I:
                    table[i] = mpmath.mpc(0, 1)
                else:  # another named constant (EulerGamma, GoldenRatio, ...)
                    table[i] = mpmath.mpf(sp.Float(node.evalf(mpmath.mp.dps + 5), mpmath.mp.dps + 5)._mpf_)
            self._consts[prec] = table
        return self._consts[prec]

    def _float_consts(self):
        if None not in self._consts:
            table = {}
            for i, (code, _, node) in enumerate(self.steps):
                if code == _BAD:
                    table[i] = (math.nan, math.nan)
                elif code == _NUM:
                    c = _float_const(node)
                    exact = node.is_Integer and abs(c) < 2.0 ** 53 or node.is_Float and node._prec <= 53
                    table[i] = (c, 0.0 if exact else abs(c) * _U)
            self._consts[None] = table
        return self._consts[None]

    def mp(self, point):
        """Values of the outputs at ``point`` (a dict name -> mpf): mpf or mpc, or ``None`` where
        not a finite number (a pole, an overflow past about 1e308)."""
        import mpmath

        consts = self._mp_consts()
        funcs = _mp_functions()
        vals = []
        for i, (code, args, extra) in enumerate(self.steps):
            v = None
            try:
                if code == _SYM:
                    v = point[extra]
                elif code == _NUM:
                    v = consts[i]
                elif code == _BAD or any(vals[a] is None for a in args):
                    v = None
                elif code == _ADD:
                    v = mpmath.fsum([vals[a] for a in args])
                elif code == _MUL:
                    v = mpmath.fprod([vals[a] for a in args])
                elif code == _POWI:
                    v = vals[args[0]] ** extra
                elif code == _POW:
                    v = mpmath.power(vals[args[0]], vals[args[1]])
                else:
                    v = funcs[extra](*[vals[a] for a in args])
            except (ZeroDivisionError, ValueError, OverflowError, TypeError, ArithmeticError):
                v = None
            vals.append(v if v is None or _finite_mp(v) else None)
        return [vals[o] for o in self.outputs]

    def floats(self, X, names, bounds=True):
        """Values and error bounds of the outputs at the rows of ``X`` (coordinates in the order
        of ``names``), in doubles. The bound covers rounding and its propagation (first order in
        rounding, exact in the propagation); NaN where doubles cannot tell (complex values,
        an operation without a bound)."""
        X = np.asarray(X, dtype=float)
        col = {n: k for k, n in enumerate(names)}
        shape = (X.shape[0],)
        vals, errs = [], []
        with np.errstate(all="ignore"):
            for code, args, extra in self.steps:
                if code == _SYM:
                    v, e = X[:, col[extra]], np.zeros(shape)
                elif code in (_NUM, _BAD):
                    c, ce = self._float_consts()[len(vals)]
                    v, e = np.full(shape, c), np.full(shape, ce)
                elif not bounds:
                    v, e = _float_step(code, extra, [vals[a] for a in args], None), None
                else:
                    xs, es = [vals[a] for a in args], [errs[a] for a in args]
                    v, e = _float_step(code, extra, xs, es)
                    e = e + len(args) * _U * np.abs(v)
                vals.append(v)
                errs.append(e)
        return [vals[o] for o in self.outputs], [errs[o] for o in self.outputs]


def _float_const(node):
    try:
        return float(node)
    except (OverflowError, TypeError, ValueError):
        return math.nan


def _float_step(code, extra, xs, es):
    """One operation on arrays of doubles and their error bounds; the value alone when ``es``
    is None."""
    if es is None:
        return _float_value(code, extra, xs)
    if code == _ADD:
        return sum(xs[1:], xs[0]), sum(es[1:], es[0])
    if code == _MUL and len(xs) == 2:
        (x, y), (ex, ey) = xs, es
        return x * y, ex * (np.abs(y) + ey) + np.abs(x) * ey
    if code == _MUL:
        # prod(a + e) - prod(a) = sum_i e_i * prod_{j<i} a_j * prod_{j>i} (a_j + e_j), no cancellation
        v = xs[0]
        for x in xs[1:]:
            v = v * x
        a = [np.abs(x) for x in xs]
        upper = [np.ones_like(v)]
        for x, e in zip(reversed(a), reversed(es)):
            upper.append(upper[-1] * (x + e))
        upper.reverse()  # upper[i] = prod_{j >= i} (a_j + e_j)
        lower, err = np.ones_like(v), np.zeros_like(v)
        for i, e in enumerate(es):
            err = err + e * lower * upper[i + 1]
            lower = lower * a[i]
        return v, err
    if code == _POWI:
        (b,), (eb,), n = xs, es, extra
        v = b ** float(n)
        a = np.abs(b)
        if n > 0:  # mean value theorem: |d/db b^n| <= n (|b| + e)^(n-1)
            err = n * (a + eb) ** (n - 1) * eb if n > 1 else eb
        elif n == 0:
            err = np.zeros_like(v)
        else:
            low = a - eb
            err = np.where(low > 0, -n * low ** (n - 1.0) * eb, np.inf)
        return v, err
    if code == _POW:  # b**x, b > 0: monotone in each argument, so the corners bound it
        (b, x), (eb, ex) = xs, es
        v = np.power(b, x)
        corners = [np.power(b + sb * eb, x + sx * ex) for sb in (-1, 1) for sx in (-1, 1)]
        err = np.max([np.abs(c - v) for c in corners], axis=0)
        return v, np.where(b - eb > 0, err, np.nan)
    return _float_function(extra, xs, es)


def _float_value(code, extra, xs):
    if code == _ADD:
        return sum(xs[1:], xs[0])
    if code == _MUL:
        v = xs[0]
        for x in xs[1:]:
            v = v * x
        return v
    if code == _POWI:
        return xs[0] ** float(extra)
    if code == _POW:
        return np.power(xs[0], xs[1])
    return _float_function(extra, xs, [np.zeros_like(x) for x in xs])[0]


def _float_function(func, xs, es):
    import sympy as sp

    x, e = xs[0], es[0]
    if func is sp.sin:
        return np.sin(x), np.minimum(e, 2.0)
    if func is sp.cos:
        return np.cos(x), np.minimum(e, 2.0)
    if func is sp.tan:
        v = np.tan(x)
        same_branch = np.floor((x - e) / np.pi + 0.5) == np.floor((x + e) / np.pi + 0.5)
        slope = 1 + np.maximum(np.tan(x - e) ** 2, np.tan(x + e) ** 2)
        return v, np.where(same_branch, slope * e, np.inf)
    if func is sp.exp:
        v = np.exp(x)
        return v, np.abs(v) * np.expm1(e)
    if func is sp.log:
        v = np.log(x)  # NaN below 0: complex, left to mpmath
        return v, np.where(x - e > 0, e / (x - e), np.inf)
    if func is sp.atan:
        return np.arctan(x), e
    if func in (sp.asin, sp.acos):
        v = np.arcsin(x) if func is sp.asin else np.arccos(x)
        room = 1 - (np.abs(x) + e) ** 2
        return v, np.where(room > 0, e / np.sqrt(room), np.inf)
    if func is sp.atan2:
        (y, x), (ey, ex) = xs, es
        r = np.hypot(x, y)
        reach = ey + ex
        cut = (x - ex < 0) & (np.abs(y) <= ey)  # across the branch cut on the negative x axis
        err = np.where((reach < r) & ~cut, np.arcsin(np.minimum(reach / np.where(r > 0, r, 1.0), 1.0)), np.inf)
        return np.arctan2(y, x), err
    if func is sp.sinh:
        return np.sinh(x), np.cosh(np.abs(x) + e) * e
    if func is sp.cosh:
        return np.cosh(x), np.cosh(np.abs(x) + e) * e
    if func is sp.tanh:
        return np.tanh(x), e
    if func is sp.Abs:
        return np.abs(x), e
    if func is sp.sign:
        return np.sign(x), np.where(np.abs(x) > e, 0.0, np.inf)
    if func in (sp.re, sp.conjugate):
        return x, e
    if func is sp.im:
        return np.zeros_like(x), np.zeros_like(x)
    if func in (sp.Max, sp.Min):
        v = np.maximum.reduce(xs) if func is sp.Max else np.minimum.reduce(xs)
        return v, np.maximum.reduce(es)
    return np.full_like(x, np.nan), np.full_like(x, np.nan)  # mpmath decides


def _finite_mp(v):
    import mpmath

    if isinstance(v, mpmath.mpc):
        parts = (v.real, v.imag)
    elif isinstance(v, mpmath.mpf):
        parts = (v,)
    else:
        try:
            parts = (mpmath.mpf(v),)
        except (TypeError, ValueError):
            return False
    for x in parts:
        _, man, exp, bc = x._mpf_
        if not man:
            if bc:  # inf or nan (zero has bc 0)
                return False
        elif exp + bc > _MAG_BITS:
            return False
    return True


def _compile(exprs, max_nodes=None, max_exponent=None):
    """``exprs`` (SymPy expressions) as one ``_Program``, or ``_Refused`` when one is too large
    (more than ``max_nodes`` tree nodes counted with repeats, an exponent beyond
    ``max_exponent``, a number beyond about 1e308) or uses an operation the check cannot
    evaluate. Nothing here expands or simplifies; the work is linear in the expression's size."""
    import sympy as sp

    exprs = list(exprs)
    funcs = _mp_functions()
    bad_atoms = (sp.S.NaN, sp.S.Infinity, sp.S.NegativeInfinity, sp.S.ComplexInfinity)
    index, size, steps, names = {}, [], [], []
    seen_names, alive = set(), []  # alive: every node indexed by id stays referenced
    limit = max_nodes if max_nodes is not None else math.inf
    too_large = (f"your answer is too large to check (more than {max_nodes} operations): "
                 "write it in a shorter form")
    stack = [(e, False) for e in reversed(exprs)]
    while stack:
        node, ready = stack.pop()
        key = id(node)
        if key in index:
            continue
        if not ready:
            _admit(node, funcs, bad_atoms, max_exponent)
            stack.append((node, True))
            stack.extend((a, False) for a in reversed(node.args) if id(a) not in index)
            if len(index) + len(stack) > 4 * limit + 64:
                raise _Refused(too_large)
            continue
        args = [index[id(a)] for a in node.args]
        n = 1 + sum(size[a] for a in args)
        if n > limit:
            raise _Refused(too_large)
        if isinstance(node, sp.Symbol):
            step = (_SYM, (), node.name)
            if node.name not in seen_names:
                seen_names.add(node.name)
                names.append(node.name)
        elif any(node is b for b in bad_atoms):
            step = (_BAD, (), None)
        elif node.is_Number or isinstance(node, sp.NumberSymbol) or node is sp.I:
            step = (_NUM, (), node)
        elif node.is_Add:
            step = (_ADD, tuple(args), None)
        elif node.is_Mul:
            step = (_MUL, tuple(args), None)
        elif node.is_Pow:
            exponent = node.args[1]
            if exponent.is_Integer:
                step = (_POWI, (args[0],), int(exponent))
            else:
                step = (_POW, tuple(args), None)
        else:
            step = (_FN, tuple(args), type(node))
        index[key] = len(steps)
        alive.append(node)
        size.append(n)
        steps.append(step)
    outputs = [index[id(e)] for e in exprs]
    if sum(size[o] for o in outputs) > limit:
        raise _Refused(too_large)
    return _Program(steps, outputs, names)


def _admit(node, funcs, bad_atoms, max_exponent):
    """Refuse what cannot be evaluated boundedly, before looking inside it."""
    import sympy as sp

    if not isinstance(node, sp.Basic) or isinstance(node, sp.MatrixBase):
        raise _Refused(f"expected SymPy expressions, found {_describe(node)}")
    if isinstance(node, sp.Symbol) or any(node is b for b in bad_atoms) or node is sp.I:
        return
    if node.is_Number:
        if node.is_Rational:
            big = max(abs(int(node.p)).bit_length(), int(node.q).bit_length()) > _MAG_BITS
        elif node.is_Float:
            _, man, exp, bc = node._mpf_
            big = bool(man) and exp + bc > _MAG_BITS
        else:
            big = False
        if big:
            raise _Refused("your answer uses a number too large to check (beyond about 1e308)")
        return
    if isinstance(node, sp.NumberSymbol) or node.is_Add or node.is_Mul:
        return
    if node.is_Pow:
        exponent = node.args[1]
        if max_exponent is not None and exponent.is_Number:
            try:
                big = not abs(float(exponent)) <= max_exponent
            except (OverflowError, TypeError, ValueError):
                big = True
            if big:
                raise _Refused(f"your answer uses a power with exponent {_short(exponent, 30)}; exponents beyond "
                               f"{max_exponent} in size are not accepted")
        return
    if type(node) in funcs:
        return
    raise _Refused(f"your answer uses {type(node).__name__}, which the check cannot evaluate")


# --- zero_sets: where the student's expressions vanish ---------------------------------------


def _mp_point(names, row):
    import mpmath

    return {n: mpmath.mpf(float(x)) for n, x in zip(names, row)}


def _vanishing(prog, names, points, rel, meter):
    """For each point: ``True`` where the expression vanishes (``|f(p)| <= rel * max(1, size)``,
    size the larger ``|f|`` at ``p +- 0.5``), ``False`` where not, ``None`` where it is not a
    finite real number. Doubles decide where their error bound leaves no doubt; mpmath the rest."""
    import mpmath

    m = len(points)
    if not m:
        return []
    X = np.vstack([points, points + 0.5, points - 0.5])
    (v,), (e,) = prog.floats(X, names)
    v0, vp, vm = np.abs(v[:m]), np.abs(v[m:2 * m]), np.abs(v[2 * m:])
    e0, ep, em = _SAFETY * e[:m], _SAFETY * e[m:2 * m], _SAFETY * e[2 * m:]
    with np.errstate(all="ignore"):
        size = np.fmax(vp, vm)
        es = np.where(vp >= vm, ep, em)
        thr_lo = rel * np.maximum(1.0, size - es)
        thr_hi = rel * np.maximum(1.0, size + es)
        yes = (v0 + e0 <= thr_lo) & np.isfinite(size) & np.isfinite(es)
        no = (v0 - e0 > thr_hi) & np.isfinite(size) & np.isfinite(es)
        yes &= np.isfinite(v0) & np.isfinite(e0)
        no &= np.isfinite(v0) & np.isfinite(e0)
    out = []
    rel_mp = mpmath.mpf(rel)
    for k in range(m):
        if yes[k] or no[k]:
            out.append(bool(yes[k]))
            continue
        meter.spend(3 * len(prog.steps))
        here = _real(prog.mp(_mp_point(names, points[k]))[0])
        if here is None:
            out.append(None)
            continue
        near = [abs(x) for x in (_real(prog.mp(_mp_point(names, points[k] + d))[0]) for d in (0.5, -0.5))
                if x is not None]
        out.append(bool(abs(here) <= rel_mp * max([mpmath.mpf(1), *near])))
    return out


def _real(v):
    """An mpmath value as a real mpf, or ``None`` when missing or not real."""
    import mpmath

    if v is None:
        return None
    if isinstance(v, mpmath.mpc):
        if abs(v.imag) > 1e-9 * max(1, abs(v.real)):
            return None
        return v.real
    return v


class _Line:
    """An expression's values along lines, in doubles where their error bound is small next to the
    zero threshold and in mpmath where not."""

    def __init__(self, prog, names, meter):
        self.prog, self.names, self.meter = prog, names, meter

    def values(self, X, tol, computed=None):
        (v,), (e,) = computed or self.prog.floats(X, self.names)
        v = v.copy()
        redo = np.nonzero(~(np.isfinite(v) & (_SAFETY * e <= tol)))[0]
        for i in redo:
            self.meter.spend(len(self.prog.steps))
            x = _real(self.prog.mp(_mp_point(self.names, X[i]))[0])
            if x is None:
                v[i] = math.nan
            elif abs(x) > 1e300:
                raise _Refused("your expression takes values too large to check (beyond 1e300)")
            else:
                v[i] = float(x)
        return v


def _zeros_along_lines(prog, names, starts, rel, offset, meter, steps=97):
    """Zeros of the expression along each coordinate through the ``starts``: sign changes (refined
    by bisection), touching zeros (local minima of ``|f|``, refined by golden section) and ends of
    where it is real (a square root's edge). Returns the zeros' coordinates, shape (k, n)."""
    n = len(names)
    lines = [(s, axis) for s in starts for axis in range(n) if names[axis] in prog.names]
    if not lines:  # constant along every line: a zero there would be one at a start, checked already
        return np.zeros((0, n))
    h = 2 * math.pi / (steps - 1)
    grid = -math.pi + (np.arange(steps) + offset) * h
    base = np.array([s for s, _ in lines], dtype=float)
    axes = np.array([axis for _, axis in lines])
    L = len(lines)

    def points(line_idx, t):
        X = base[line_idx].copy()
        X[np.arange(len(line_idx)), axes[line_idx]] = t
        return X

    line_of = np.repeat(np.arange(L), steps)
    line = _Line(prog, names, meter)
    X = points(line_of, np.tile(grid, L))
    computed = prog.floats(X, names)
    (v0,), (e0,) = computed
    # the zero threshold of each line: rel times the typical size of |f| on it (a lower bound of
    # it where doubles are unsure: a smaller threshold only sends more points to mpmath)
    with np.errstate(all="ignore"):
        low = np.where(np.isfinite(v0) & np.isfinite(e0), np.maximum(np.abs(v0) - _SAFETY * e0, 0.0), np.nan)
        typical = np.median(np.where(np.isfinite(low), low, 0.0).reshape(L, steps), axis=1)
    thr = rel * np.maximum(1.0, typical)
    v = line.values(X, 1e-3 * thr[line_of], computed).reshape(L, steps)
    a, fin = np.abs(v), np.isfinite(v)
    found = [(int(i), grid[k]) for i, k in zip(*np.nonzero(fin & (v == 0)))]
    # brackets: sign changes, ends of where it is real, and local minima of |f| well below a
    # neighbour (a touching zero c (t - t0)^2 is at most 1/9 of the farther one), not next to a sign change
    change = fin[:, :-1] & fin[:, 1:] & (np.sign(v[:, :-1]) * np.sign(v[:, 1:]) < 0)
    sc_i, sc_k = np.nonzero(change)
    ed_i, ed_k = np.nonzero(fin[:, :-1] != fin[:, 1:])
    mid_a, left_a, right_a = a[:, 1:-1], a[:, :-2], a[:, 2:]
    with np.errstate(invalid="ignore"):
        dip = fin[:, 1:-1] & fin[:, :-2] & fin[:, 2:] & (mid_a > 0) & (mid_a <= left_a) & (mid_a <= right_a) \
            & (mid_a < 0.7 * np.maximum(left_a, right_a)) & ~change[:, :-1] & ~change[:, 1:]
    mn_i, mn_k = np.nonzero(dip)
    mn_k = mn_k + 1
    probe = lambda i, t: line.values(points(i, t), 1e-3 * thr[i])  # noqa: E731
    ends = []
    if len(sc_i):  # bisection, then one step of linear interpolation inside the last bracket
        lo, hi, vlo, vhi = grid[sc_k], grid[sc_k + 1], v[sc_i, sc_k], v[sc_i, sc_k + 1]
        for _ in range(20):
            mid = (lo + hi) / 2
            vm = probe(sc_i, mid)
            same = np.sign(vm) == np.sign(vlo)
            lo, vlo = np.where(same, mid, lo), np.where(same, vm, vlo)
            hi, vhi = np.where(same, hi, mid), np.where(same, vhi, vm)
        with np.errstate(all="ignore"):
            t = lo - vlo * (hi - lo) / (vhi - vlo)
        ends.append((sc_i, np.where((t >= lo) & (t <= hi), t, (lo + hi) / 2)))
    if len(ed_i):  # bisection on the edge of where it is real, keeping e_lo on the real side
        real_lo = fin[ed_i, ed_k]
        e_lo, e_hi = np.where(real_lo, grid[ed_k], grid[ed_k + 1]), np.where(real_lo, grid[ed_k + 1], grid[ed_k])
        for _ in range(50):
            mid = (e_lo + e_hi) / 2
            real = np.isfinite(probe(ed_i, mid))
            e_lo, e_hi = np.where(real, mid, e_lo), np.where(real, e_hi, mid)
        ends.append((ed_i, e_lo))
    if len(mn_i):  # golden section on |f|: keep [lo, d] when |f(c)| < |f(d)|, else [c, hi]
        g = (math.sqrt(5) - 1) / 2
        g_lo, g_hi = grid[mn_k - 1], grid[mn_k + 1]
        g_c, g_d = g_hi - g * (g_hi - g_lo), g_lo + g * (g_hi - g_lo)
        f_c, f_d = np.abs(probe(mn_i, g_c)), np.abs(probe(mn_i, g_d))
        for _ in range(40):
            left = f_c < f_d
            g_hi, g_lo = np.where(left, g_d, g_hi), np.where(left, g_lo, g_c)
            t = np.where(left, g_hi - g * (g_hi - g_lo), g_lo + g * (g_hi - g_lo))
            ft = np.abs(probe(mn_i, t))
            g_c, g_d = np.where(left, t, g_d), np.where(left, g_c, t)
            f_c, f_d = np.where(left, ft, f_d), np.where(left, f_c, ft)
        ends.append((mn_i, np.where(f_c < f_d, g_c, g_d)))
    for i, t in ends:
        hit = np.abs(probe(i, t)) <= thr[i]
        found += [(int(k), float(x)) for k, x in zip(i[hit], t[hit])]
    if not found:
        return np.zeros((0, n))
    return points(np.array([i for i, _ in found]), np.array([t for _, t in found]))


# --- small helpers ---------------------------------------------------------------------------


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


def _is_numeric_array_like(x):
    try:
        np.asarray(x, dtype=float)
        return True
    except (TypeError, ValueError):
        return False


def _squeeze(a):
    return a.reshape([s for s in a.shape if s != 1])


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
    return _one_line(str(expr), limit)


def _describe(x):
    if isinstance(x, np.ndarray):
        return f"an array of shape {x.shape}"
    if isinstance(x, (list, tuple)):
        return f"a {type(x).__name__} of length {len(x)}"
    return f"{_one_line(type(x).__name__, 40)} {_one_line(repr(x), 60)}"
