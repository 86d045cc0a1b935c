# Part of the checks (exercises/checks/): shipped as source into each notebook's checks cell, so
# it imports only numpy, sympy, mpmath and the standard library, and its siblings.
"""Evaluating SymPy expressions at points, boundedly: the machinery of the symbolic kinds.

The knobs of ``sympy_equal`` and ``zero_sets`` and their defaults (``SEED``, ``POINTS``,
``RTOL``, ``ATOL``, ``DIGITS``, ``MAX_NODES``, ``MAX_EXPONENT``, ``ZERO_REL``, ``MP_BUDGET``);
the test points drawn from a seed (``_rng``, ``_points``) and the comparison of two expressions
at them (``_differ``); an expression compiled once, refused before any evaluation when it is too
large or uses an operation it cannot evaluate (``_compile``, ``_Refused``), then evaluated in
mpmath or in doubles with an error bound (``_Program``), its mpmath work counted (``_Meter``);
and where an expression vanishes, at points and along lines (``_vanishing``,
``_zeros_along_lines``). Nothing here expands or simplifies an expression. ``lambdified`` makes
one of the course's own expressions a plain Python function (the case generators use it).
"""

import math

import numpy as np

from .wording import _describe, _short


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


_MAG_BITS = 1024  # a value beyond 2**1024 (about 1e308) is not a finite number here
_SAFETY = 4.0  # on the double-precision error bounds
_U = 2.0 ** -53


# --- test points, and two expressions compared at them ----------------------------------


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
