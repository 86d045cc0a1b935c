# Part of the checks (exercises/checks/): shipped as source into each notebook's checks cell, so
# it imports only numpy, sympy, mpmath and the standard library, and its siblings.
"""Known-wrong values, and whether an answer is one: ``matches_mistake``.

A known mistake's value is one value, or (``VALUE_SETS``) the set of what it can return when
the machine decides which (``UnitVectors``, ``NumbersBetween``, ``AnyOf``); whether it is wrong
on a case (``mistake_can_fail``) or may be right there too (``may_also_be_right``); and the form
a notebook's public data holds it in (``known_wrong_data``, ``known_wrong_value``).
"""

import math

import numpy as np

from .comparisons import _as_float_array, _squeeze, allclose_up_to_sign, compare
from .symbolic import DIGITS, MAX_EXPONENT, MAX_NODES, MP_BUDGET, SEED, ZERO_REL, _compile, _Meter, _Refused, _vanishing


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


# --- whether an answer is a known-wrong value ---------------------------------------------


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
