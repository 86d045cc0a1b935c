# Comparisons of an answer with the expected value. One definition serves two places: the
# grader judges hidden cases with it in its own process, and `jgrade release` ships this source
# into each notebook's checks cell for the public checks. So it imports only numpy, sympy and
# the standard library.
"""How a returned value is compared with the expected one.

A comparison is named by a ``kind`` and keyword knobs, e.g. ``("allclose", {"rtol": 1e-6})``,
and ``compare(kind, expected, got, **knobs)`` returns ``(ok, message)``: ``message`` says what
was wrong (shape, type, which entries) for a student to read.

Kinds: ``allclose`` (arrays and tuples of arrays; shapes compared after dropping axes of length
1), ``allclose_up_to_sign`` (``u`` or ``-u``), ``bool``, ``sympy_equal`` (any equal form),
``zero_sets`` (lists of expressions judged by where they vanish).
"""

import math

import numpy as np


def compare(kind, expected, got, **knobs):
    """Compare ``got`` with ``expected`` by ``kind``; return ``(ok, message)``."""
    try:
        judge = _KINDS[kind]
    except KeyError:
        raise ValueError(f"kind: unknown comparison {kind!r}") from None
    return judge(expected, got, **knobs)


def allclose(expected, got, rtol=1e-6, atol=1e-8):
    if isinstance(expected, (tuple, list)) and not _is_numeric_array_like(expected):
        if not isinstance(got, (tuple, list)) or len(got) != len(expected):
            return False, f"expected a tuple of {len(expected)} arrays, got {_describe(got)}"
        for k, (e, g) in enumerate(zip(expected, got)):
            ok, message = allclose(e, g, rtol=rtol, atol=atol)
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
            return False, f"expected {float(want_s):.6g}, got {float(arr_s)} (not a finite number)"
        bad = [_index(i) for i in zip(*np.nonzero(~np.isfinite(arr_s)))][:4]
        return False, f"non-finite entries (NaN or inf) at {', '.join(bad)}"
    close = np.isclose(arr_s, want_s, rtol=rtol, atol=atol)
    if np.all(close):
        return True, "ok"
    if arr_s.ndim == 0:
        return False, f"expected {float(want_s):.6g}, got {float(arr_s):.6g}"
    wrong = list(zip(*np.nonzero(~close)))
    shown = "; ".join(
        f"{_index(i)}: expected {want_s[i]:.6g}, got {arr_s[i]:.6g}" for i in wrong[:4]
    )
    more = f" (and {len(wrong) - 4} more)" if len(wrong) > 4 else ""
    return False, f"{len(wrong)} of {max(arr_s.size, 1)} entries differ: {shown}{more}"


def allclose_up_to_sign(expected, got, rtol=1e-6, atol=1e-8):
    ok, message = allclose(expected, got, rtol=rtol, atol=atol)
    if ok:
        return ok, message
    flipped = -np.asarray(expected, dtype=float)
    ok2, _ = allclose(flipped, got, rtol=rtol, atol=atol)
    return (True, "ok") if ok2 else (False, message + " (either sign would pass)")


def exact_bool(expected, got):
    if isinstance(got, (bool, np.bool_)):
        if bool(got) == bool(expected):
            return True, "ok"
        return False, f"expected {bool(expected)}, got {bool(got)}"
    return False, f"expected a bool (True or False), got {_describe(got)}"


def _plain(x):
    """``x`` with every symbol replaced by a plain one of the same name: ``q1`` is ``q1``,
    whatever assumptions (real, positive) either side declared it with."""
    import sympy as sp

    if isinstance(x, sp.MatrixBase):
        return sp.ImmutableMatrix(x.rows, x.cols, [_plain(e) for e in x])
    if isinstance(x, sp.Basic):
        return x.xreplace({s: sp.Symbol(s.name) for s in x.free_symbols if isinstance(s, sp.Symbol)})
    return x


def sympy_equal(expected, got):
    import sympy as sp

    if not isinstance(got, (sp.Basic, sp.MatrixBase)):
        return False, f"expected a SymPy expression or Matrix, got {_describe(got)}"
    expected, got = _plain(expected), _plain(got)
    if isinstance(expected, sp.MatrixBase):
        if not isinstance(got, sp.MatrixBase):
            return False, f"expected a SymPy Matrix of shape {expected.shape}, got a scalar expression"
        if got.shape != expected.shape:
            return False, f"wrong shape: expected {expected.shape}, got {got.shape}"
        wrong = [(r, c) for r in range(expected.rows) for c in range(expected.cols)
                 if not _sym_zero(expected[r, c] - got[r, c])]
        if not wrong:
            return True, "ok"
        r, c = wrong[0]
        return False, (f"{len(wrong)} of {expected.rows * expected.cols} entries differ; "
                       f"entry [{r}, {c}]: expected {expected[r, c]}, got {got[r, c]}")
    if isinstance(got, sp.MatrixBase):
        if got.shape == (1, 1):
            got = got[0, 0]
        else:
            return False, f"expected a single expression, got a Matrix of shape {got.shape}"
    if _sym_zero(expected - got):
        return True, "ok"
    return False, f"expected an expression equal to {expected}, got {got}"


def zero_sets(expected, got, rel=1e-7):
    """``expected`` holds ``symbols`` (names), ``det`` (an expression), ``singular_points`` and
    ``regular_points`` (lists of configurations). ``got`` is a list of expressions.

    Passes when every singular point zeroes some returned expression, no regular point zeroes
    any, and every returned expression vanishes only where ``det`` does (checked at zeros found
    along lines through random configurations)."""
    import sympy as sp

    if isinstance(got, sp.Basic) and not isinstance(got, sp.MatrixBase):
        got = [got]
    if isinstance(got, sp.MatrixBase):
        got = list(got)
    if not isinstance(got, (list, tuple)) or not all(isinstance(g, sp.Basic) for g in got):
        return False, f"expected a list of SymPy expressions, got {_describe(got)}"
    names = list(expected["symbols"])
    syms = sp.symbols(names)
    got = [_plain(g) for g in got]
    stray = set().union(*[g.free_symbols for g in got]) - set(syms) if got else set()
    if stray:
        return False, f"expressions may only use {', '.join(names)}; found {', '.join(sorted(map(str, stray)))}"
    if not got:
        return False, "returned an empty list, but the Jacobian is singular somewhere"
    funcs = [lambdified(syms, g) for g in got]
    det = lambdified(syms, _plain(expected["det"]))
    scale = max(1.0, max(abs(_value(det, p)) for p in expected["regular_points"]))

    def vanish(f, p):
        value = _value(f, p)
        return value is not None and abs(value) <= rel * max(1.0, _size(f, p))

    for p in expected["singular_points"]:
        if not any(vanish(f, p) for f in funcs):
            q = ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, p))
            return False, f"misses a singular set: det J = 0 at ({q}), but none of your expressions is zero there"
    for p in expected["regular_points"]:
        for g, f in zip(got, funcs):
            if vanish(f, p):
                q = ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, p))
                return False, f"{g} is zero at ({q}), where J is not singular"
    for g, f in zip(got, funcs):
        for p in _zeros_along_lines(f, expected["regular_points"], len(names)):
            d = _value(det, p)
            if d is None or abs(d) > 1e-6 * scale:
                q = ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, p))
                return False, f"adds a set that is not singular: {g} = 0 at ({q}), but det J = {d:.3g} there"
    return True, "ok"


def unit_left_null(expected, got, tol=1e-6):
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


def matches_mistake(kind, expected, wrong, got, **knobs):
    """Whether ``got`` is the same (wrong) answer as ``wrong``, the value of a known mistake.

    Values are compared as the task compares answers; lists of singular conditions by where
    they vanish on the case's sample points, and lost directions up to sign."""
    if kind == "zero_sets":
        return _vanishing_pattern(expected, wrong) == _vanishing_pattern(expected, got) is not None
    if kind == "unit_left_null":
        return allclose_up_to_sign(wrong, got)[0]
    if kind == "allclose" and _same_with_nans(wrong, got, **knobs):
        return True  # NaN where the mistake gives NaN (a literal sqrt of a negative number, say)
    return compare(kind, wrong, got, **knobs)[0]


def _same_with_nans(a, b, rtol=1e-6, atol=1e-8):
    try:
        x, y = _squeeze(np.asarray(a, dtype=float)), _squeeze(np.asarray(b, dtype=float))
    except (TypeError, ValueError):
        return False
    return x.shape == y.shape and bool(np.isnan(x).any()) and bool(
        np.allclose(y, x, rtol=rtol, atol=atol, equal_nan=True))


def _vanishing_pattern(expected, exprs):
    import sympy as sp

    if isinstance(exprs, sp.Basic) and not isinstance(exprs, sp.MatrixBase):
        exprs = [exprs]
    if not isinstance(exprs, (list, tuple)) or not all(isinstance(e, sp.Basic) for e in exprs):
        return None
    syms = sp.symbols(list(expected["symbols"]))
    try:
        funcs = [lambdified(syms, _plain(e)) for e in exprs]
    except Exception:  # noqa: BLE001
        return None
    pattern = []
    for p in [*expected["singular_points"], *expected["regular_points"]]:
        pattern.append(any(abs(v) <= 1e-7 * max(1.0, _size(f, p)) for f in funcs
                           for v in [_value(f, p)] if v is not None))
    return tuple(pattern)


_KINDS = {
    "unit_left_null": unit_left_null,
    "allclose": allclose,
    "allclose_up_to_sign": allclose_up_to_sign,
    "bool": exact_bool,
    "sympy_equal": sympy_equal,
    "zero_sets": zero_sets,
}


def _zeros_along_lines(f, starts, n, steps=97):
    """Zeros of ``f`` found by sign changes along each coordinate through a few start points."""
    found = []
    grid = np.linspace(-math.pi, math.pi, steps)
    for start in list(starts)[:3]:
        for axis in range(n):
            values = []
            for t in grid:
                p = list(start)
                p[axis] = t
                values.append(_value(f, p))
            for k in range(steps - 1):
                a, b = values[k], values[k + 1]
                if a is None or b is None:
                    continue
                if a == 0:
                    p = list(start)
                    p[axis] = grid[k]
                    found.append(p)
                elif a * b < 0:
                    lo, hi = grid[k], grid[k + 1]
                    for _ in range(60):
                        mid = (lo + hi) / 2
                        p = list(start)
                        p[axis] = mid
                        vm = _value(f, p)
                        if vm is None:
                            break
                        pl = list(start)
                        pl[axis] = lo
                        if (_value(f, pl) or 0) * vm <= 0:
                            hi = mid
                        else:
                            lo = mid
                    p = list(start)
                    p[axis] = (lo + hi) / 2
                    # a sign change across a pole (1/cos) is not a zero
                    v = _value(f, p)
                    if v is not None and abs(v) < 1e-6 * max(1.0, abs(a), abs(b)):
                        found.append(p)
            if len(found) > 12:
                return found
    return found


def lambdified(args, expr):
    """``expr`` as a Python function of ``args`` (math module), without lambdify's docstring (the
    printed expression, half of lambdify's time). The case generators use it too."""
    import sympy as sp

    return sp.lambdify(args, expr, "math", docstring_limit=0)


def _value(f, p):
    try:
        v = complex(f(*p))
    except (ZeroDivisionError, ValueError, OverflowError, TypeError):
        return None
    if not math.isfinite(v.real) or abs(v.imag) > 1e-9 * max(1.0, abs(v.real)):
        return None
    return v.real


def _size(f, p):
    """A scale for judging zero: the largest value of f near p."""
    vals = []
    for dx in (0.5, -0.5):
        v = _value(f, [x + dx for x in p])
        if v is not None:
            vals.append(abs(v))
    return max(vals) if vals else 1.0


def _sym_zero(expr, points=12):
    """Whether ``expr`` is identically zero: exactly, or at many random points (relative to the
    size of its terms). Numbers decide quickly where ``simplify`` can take minutes."""
    import sympy as sp

    if expr == 0:
        return True
    free = sorted(expr.free_symbols, key=str)
    terms = sp.Add.make_args(sp.expand(expr)) if len(sp.Add.make_args(expr)) < 2 else sp.Add.make_args(expr)
    rng = np.random.default_rng(0)
    try:
        f = lambdified(free, expr)
        parts = lambdified(free, list(terms))  # one function for all the terms: lambdify is the slow part
    except Exception:  # noqa: BLE001 - an expression SymPy cannot print is not equal
        return False
    checked = 0
    for _ in range(4 * points):
        p = list(rng.uniform(-2.0, 2.0, size=len(free)))
        v = _value(f, p)
        if v is None:
            continue
        try:  # every term is finite where their sum is
            size = max([1.0, *[abs(complex(t)) for t in parts(*p)]])
        except (ZeroDivisionError, ValueError, OverflowError, TypeError):
            size = 1.0
        if abs(v) > 1e-9 * size:
            return False
        checked += 1
        if checked >= points:
            return True
    return False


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


def _describe(x):
    if isinstance(x, np.ndarray):
        return f"an array of shape {x.shape}"
    if isinstance(x, (list, tuple)):
        return f"a {type(x).__name__} of length {len(x)}"
    text = repr(x)
    return f"{type(x).__name__} {text[:60]}"
