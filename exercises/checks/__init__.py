# How an answer is judged. One definition serves two places: the grader judges hidden cases with
# it in its own process, and `jgrade release` ships the modules the public checks need
# (`grader.course.cells.public_checks_source`) into each notebook's checks cell. So each module
# imports only numpy, sympy (and mpmath, which sympy depends on), the standard library and its
# siblings; this file only re-exports their names and is not shipped.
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

The modules, by job (each imports only those above it):

``wording.py``
    the words and numbers of messages (``TINY``, ``_num``, ``_where``, ``_short``, ...);
``symbolic.py``
    the bounded evaluation of SymPy expressions: the symbolic kinds' knobs (``SEED``,
    ``POINTS``, ``MAX_NODES``, ...), test points, ``_compile``, ``_Program``, ``_Meter``, and
    where an expression vanishes;
``comparisons.py``
    ``compare`` and each kind;
``wrong_values.py``
    known-wrong values that are sets (``UnitVectors``, ``NumbersBetween``, ``AnyOf``) and
    ``matches_mistake``;
``diagnoses.py``
    naming what is wrong: ``generic_hypotheses``, ``findings``, ``explain_raised``,
    ``ruled_out``, ``case_record``, ``name_mistake``.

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

from .comparisons import allclose, allclose_up_to_sign, compare, exact_bool, sympy_equal, unit_left_null, zero_sets
from .diagnoses import (PLAIN, RAISED, case_record, explain_raised, findings, generic_hypotheses, name_mistake,
                        ruled_out)
from .symbolic import (ATOL, DIGITS, MAX_EXPONENT, MAX_NODES, MP_BUDGET, POINTS, RTOL, SEED, ZERO_REL, _points,
                       lambdified)
from .wording import TINY
from .wrong_values import (UNIT_TOL, VALUE_SETS, AnyOf, NumbersBetween, UnitVectors, is_value_set, known_wrong_data,
                           known_wrong_value, matches_mistake, may_also_be_right, mistake_can_fail)

__all__ = [
    "ATOL", "DIGITS", "MAX_EXPONENT", "MAX_NODES", "MP_BUDGET", "PLAIN", "POINTS", "RAISED", "RTOL", "SEED", "TINY",
    "UNIT_TOL", "VALUE_SETS", "ZERO_REL", "AnyOf", "NumbersBetween", "UnitVectors", "allclose",
    "allclose_up_to_sign", "case_record", "compare", "exact_bool", "explain_raised", "findings",
    "generic_hypotheses", "is_value_set", "known_wrong_data", "known_wrong_value", "lambdified", "matches_mistake",
    "may_also_be_right", "mistake_can_fail", "name_mistake", "ruled_out", "sympy_equal", "unit_left_null",
    "zero_sets",
]
