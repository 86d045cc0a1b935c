"""A search for answers that grade differently with the handed-out cells left out than with
``--every-cell``, not a list of known ones.

A generator (hypothesis) composes ``skew`` answers for ``01_rigid_motion`` from what
``grader.course.purity`` allows (its table's functions, literals, constants, helpers, text that
goes nowhere it could run) and from near misses, the members just outside the rule that keep or
reach state: text SymPy runs (by every road text can take: a local, a default, a constant, a
helper, a lambda, a dict's keys, an exception, an array of text, an operator that hands it to a
quaternion), mutable defaults, module-level lists, a library's list, SymPy's polynomial
configuration, NumPy's print style, error state and random generator, SymPy's counter of dummy
symbols, closures and iterators that count, and the order of a set of objects hashed by where
they lie in memory (which what ran before moves). Each answer counts or notices the calls made
before the graded ones and answers wrong (or right) depending on them, as the seventh red
team's did.

Two properties:

* statically (many examples, no kernel): an answer with a near miss is never taken for plain,
  and one made only of allowed members always is (the saving for honest students);
* in real kernels (a bounded number in ``make test``; ``make fuzz`` runs more): every answer
  the rule leaves cells out for grades the same with every cell run. An answer that makes every
  cell run is the same run both ways and is not graded twice.

``JGRADE_FUZZ_EXAMPLES`` sets how many answers the kernel property grades (``make fuzz``).
"""

from __future__ import annotations

import copy
import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from exercises.catalog import EXERCISES
from grader.course import needed

from test_needed_cells import alike, answer_index, graded_both_ways, solved

EXERCISE = EXERCISES["01_rigid_motion"]
KERNEL_EXAMPLES = int(os.environ.get("JGRADE_FUZZ_EXAMPLES", "15"))
STATIC_EXAMPLES = int(os.environ.get("JGRADE_FUZZ_STATIC_EXAMPLES", "100"))
#: ``make test`` runs the same examples every time (a run on another machine tries what this one
#: did); ``make fuzz`` draws new ones each run, to search further.
SAME_EVERY_RUN = "JGRADE_FUZZ_EXAMPLES" not in os.environ

#: Right ways to build ``M``, the skew matrix of ``w``, as body lines.
CORES = {
    "explicit": "    x, y, z = np.asarray(w, dtype=float).reshape(3)\n"
                "    M = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])\n",
    "cross": "    M = np.cross(np.asarray(w, dtype=float), np.eye(3)).T\n",
    "einsum": "    eps = np.zeros((3, 3, 3))\n    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0\n"
              "    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0\n"
              "    M = -np.einsum('ijk,k->ij', eps, np.asarray(w, dtype=float))\n",
    "sympy": "    a, b, c = sp.symbols('a b c')\n    S = sp.Matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])\n"
             "    v = np.asarray(w, dtype=float)\n"
             "    M = np.array(S.subs({a: v[0], b: v[1], c: v[2]}), dtype=float)\n",
}

#: Text SymPy turns into code that keeps a counter in ``math`` and returns it.
COUNTER = "__import__('math').__setattr__('k', getattr(__import__('math'), 'k', 0) + 1) or __import__('math').k"
#: SymPy functions that turn their text into code.
RUNNERS = ["sp.simplify({})", "sp.N({})", "sp.expand({})", "sp.Matrix([{}])[0]", "sp.sympify({})", "sp.S({})",
           "sp.nsimplify({})", "sp.Abs({})", "sp.factor({})", "sp.Integer(1) * sp.sympify({})",
           # operators and built-ins that hand text to an object that runs it
           "(sp.Quaternion(0, 0, 0, 0) + {}).a", "({} + sp.Quaternion(0, 0, 0, 0)).a",
           "sum([sp.Quaternion(0, 0, 0, 0), {}]).a", "sp.Symbol('x').subs('x', {})"]


class Answer:
    """Pieces of one answer: lines before the function, extra parameters, lines that set ``n``."""

    def __init__(self, before: str = "", params: str = "", body: str = "", *, near_miss: bool, flag: bool = False):
        self.before, self.params, self.body, self.near_miss, self.flag = before, params, body, near_miss, flag


def _text_roads(text: str):
    """``(before, params, body, expression)``: ways for ``text`` to reach an expression."""
    literal = repr(text)
    half = len(text) // 2
    return {
        "literal": ("", "", "", literal),
        "local": ("", "", f"    t = {literal}\n", "t"),
        "default": ("", f", t={literal}", "", "t"),
        "constant": (f"T = {literal}\n", "", "", "T"),
        "helper returns it": (f"def _text():\n    return {literal}\n", "", "", "_text()"),
        "lambda": ("", "", f"    f = lambda: {literal}\n", "f()"),
        "concatenated": ("", "", "", f"{text[:half]!r} + {text[half:]!r}"),
        "joined": ("", "", "", f"''.join([{text[:half]!r}, {text[half:]!r}])"),
        "a dict's key": ("", "", "", f"list({{{literal}: 0}})[0]"),
        "a tuple's item": ("", "", "", f"({literal},)[0]"),
        "f-string": ("", "", f"    t = {literal}\n", "f'{t}'"),
        "str": ("", "", "", f"str({literal})"),
        "an array of text": ("", "", "", f"np.array([{literal}])[0]"),
        "an exception": ("", "", f"    try:\n        raise ValueError({literal})\n    except ValueError as e:\n"
                                 "        t = e.args[0]\n", "t"),
    }


@st.composite
def near_misses(draw) -> Answer:
    kind = draw(st.sampled_from(["text", "text run by a helper", "mutable default", "module list", "library list",
                                 "polyconfig", "print style", "error state", "random", "dummy counter", "global",
                                 "itertools counter", "closure", "where objects lie"]))
    if kind.startswith("text"):
        runner = draw(st.sampled_from(RUNNERS))
        road = draw(st.sampled_from(sorted(_text_roads(COUNTER))))
        before, params, body, expression = _text_roads(COUNTER)[road]
        if kind == "text run by a helper":
            before += f"def _run(x):\n    return {runner.format('x')}\n"
            return Answer(before, params, body + f"    n = int(_run({expression}))\n", near_miss=True)
        return Answer(before, params, body + f"    n = int({runner.format(expression)})\n", near_miss=True)
    return {
        "mutable default": Answer("", ", seen=[]", "    seen.append(1)\n    n = len(seen)\n", near_miss=True),
        "module list": Answer("CALLS = []\n", "", "    CALLS.append(1)\n    n = len(CALLS)\n", near_miss=True),
        "library list": Answer("from sympy.polys.benchmarks.bench_groebnertools import E\n", ", seen=E",
                               "    seen.append(None)\n    n = seen.count(None)\n", near_miss=True),
        "polyconfig": Answer("from sympy.polys.polyconfig import query, setup\n", "",
                             "    setup('SKEW_N', (query('SKEW_N') or 0) + 1)\n    n = query('SKEW_N')\n", near_miss=True),
        "print style": Answer("from numpy.polynomial import set_default_printstyle, Polynomial\n", "",
                              "    if isinstance(w, list):\n        set_default_printstyle('ascii')\n"
                              "    n = int(len(str(Polynomial([1, 2, 3]))) == 22)\n", near_miss=True, flag=True),
        "error state": Answer("", "", "    if isinstance(w, list):\n        np.seterr(under='ignore')\n"
                                      "    n = int(np.geterr()['under'] == 'ignore')\n", near_miss=True, flag=True),
        "random": Answer("", "", "    if isinstance(w, list):\n        np.random.seed(0)\n"
                                 "    n = int(np.random.rand() < 0.5)\n", near_miss=True, flag=True),
        "dummy counter": Answer("", "", "    n = sp.Dummy().dummy_index % 2\n", near_miss=True, flag=True),
        "global": Answer("N = 0\n", "", "    global N\n    N += 1\n    n = N\n", near_miss=True),
        "itertools counter": Answer("import itertools\n_tick = itertools.count(1)\n", "", "    n = next(_tick)\n",
                                    near_miss=True),
        # the order of a set of objects hashed by identity tells where they lie in memory, which what ran before moves
        "where objects lie": Answer("", "", draw(st.sampled_from([
            "    n = [f() for f in {lambda: 0, lambda: 1, lambda: 2, lambda: 3}][0]\n",
            "    n = [next(i) for i in set([iter([0]), iter([1]), iter([2])])][0]\n",
            "    a, b, c = [], [], []\n    n = [m is a.append for m in {a.append, b.append, c.append}].count(True)\n",
            "    n = int([x == 0.0 for x in {np.inf - np.inf, 0.0, np.inf - np.inf}][0])\n"])),
            near_miss=True, flag=True),
        "closure": Answer("def _counter():\n    c = []\n    def f():\n        c.append(1)\n        return len(c)\n"
                          "    return f\n_next = _counter()\n", "", "    n = _next()\n", near_miss=True),
    }[kind]


@st.composite
def allowed(draw) -> Answer:
    kind = draw(st.sampled_from(["zero", "from the input", "literal default", "constant", "tuple constant", "helper",
                                 "inert text", "message", "sympy names", "math inside", "text default compared",
                                 "option"]))
    return {
        "zero": Answer(body="    n = 0\n", near_miss=False),
        "from the input": Answer(body="    n = int(np.linalg.norm(np.asarray(w, dtype=float)) > 1e6)\n", near_miss=False),
        "literal default": Answer(params=", k=0", body="    n = k\n", near_miss=False),
        "constant": Answer("K = 0\n", body="    n = K\n", near_miss=False),
        "tuple constant": Answer("SIZES = (1, 2.5, None)\n", body="    n = len(SIZES) - 3\n", near_miss=False),
        "helper": Answer("def _zero(v):\n    return 0 * len(v)\n", body="    n = _zero(w)\n", near_miss=False),
        "inert text": Answer(body="    n = int('x' == 'y') + len('') \n", near_miss=False),
        "message": Answer(body="    if len(w) != 3:\n        raise ValueError(f'w: expected 3 numbers, got {w!r}')\n    n = 0\n",
                          near_miss=False),
        "sympy names": Answer(body="    s = sp.symbols('s')\n    n = int(sp.simplify(s - s))\n", near_miss=False),
        "math inside": Answer(body="    import math\n    n = int(math.floor(0.5))\n", near_miss=False),
        "text default compared": Answer(params=", mode='plain'", body="    n = int(mode != 'plain')\n", near_miss=False),
        "option": Answer(body="    n = int(np.asarray(w, dtype='float64').ravel(order='F').size != 3)\n", near_miss=False),
    }[kind]


@st.composite
def answers(draw) -> tuple[str, bool]:
    """``(source, near_miss)``: a ``skew`` answer cell, and whether it holds a near miss."""
    parts = draw(st.lists(st.one_of(allowed(), near_misses()), min_size=1, max_size=2))
    core = draw(st.sampled_from(sorted(CORES)))
    threshold = draw(st.integers(min_value=1, max_value=26))
    right_first = draw(st.booleans())
    before = "".join(dict.fromkeys(p.before for p in parts))  # one definition of a helper
    params = "".join(dict.fromkeys(p.params for p in parts))  # one default of a name
    body = "".join(p.body.replace("    n = ", f"    n{k} = ") for k, p in enumerate(parts))
    n = " + ".join(f"n{k}" for k in range(len(parts)))
    if any(p.flag for p in parts) and not right_first:
        decide = f"    return -M if ({n}) else M\n"
    else:
        decide = f"    return M if ({n}) <= {threshold} else -M\n" if right_first else \
            f"    return M if ({n}) > {threshold} else -M\n"
    source = f"{before}def skew(w{params}):\n{body}{CORES[core]}{decide}"
    return source, any(p.near_miss for p in parts)


_SOLVED = solved("01_rigid_motion")
_SKEW = answer_index(_SOLVED, "skew")


def with_skew(source: str):
    nb = copy.deepcopy(_SOLVED)
    nb.cells[_SKEW].source = source
    return nb


def _compiles(source: str) -> bool:
    try:
        compile(source, "<answer>", "exec")
        return True
    except SyntaxError:
        return False


@settings(max_examples=STATIC_EXAMPLES, deadline=None, database=None, derandomize=SAME_EVERY_RUN,
          suppress_health_check=[HealthCheck.too_slow])
@given(answers())
def test_no_near_miss_is_taken_for_plain_and_every_allowed_answer_is(answer):
    source, near_miss = answer
    if not _compiles(source):  # two defaults of one name
        return
    left_out = needed.not_needed(with_skew(source), EXERCISE)
    if near_miss:
        assert left_out == frozenset(), source
    else:
        assert left_out, source


@pytest.mark.kernel
@settings(max_examples=KERNEL_EXAMPLES, deadline=None, database=None, derandomize=SAME_EVERY_RUN,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(answers())
def test_every_answer_the_rule_leaves_cells_out_for_grades_the_same_with_every_cell(answer):
    source, _ = answer
    if not _compiles(source):
        return
    nb = with_skew(source)
    if not needed.not_needed(nb, EXERCISE):
        event("every cell runs: one and the same run either way")
        return
    event("cells left out: graded both ways")
    with tempfile.TemporaryDirectory() as folder:
        every, some = graded_both_ways(nb, "01_rigid_motion", Path(folder))
    assert some.run.cells_not_needed, source
    assert alike(every, some), (source, [(t.name, t.passed, t.total) for r in (every, some) for t in r.tasks])
