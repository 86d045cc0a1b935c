"""Which functions plainly keep nothing between calls (``grader.course.purity``), so that a graded
run may leave out the check and try cells that call them.

Each answer in ``NOT_PLAIN`` is a way a function can keep or reach state, or read what a left-out
cell would have left, and must not be taken for plain: the cells that call it then run. The
reference's answers and the course's sample styles must be plain, or honest students lose the
saving."""

from __future__ import annotations

import copy
import functools

import pytest

from exercises.catalog import EXERCISES
from grader.course import cells, needed, purity, solve, styles
from grader.layout import NOTEBOOKS_DIR


@functools.lru_cache(maxsize=None)
def _solved(name: str):
    return solve.solve_notebook(cells.read(NOTEBOOKS_DIR / f"{name}.ipynb"), EXERCISES[name])


def solved(name: str):
    return copy.deepcopy(_solved(name))  # solved once a notebook; each test changes its own copy


def answer_index(nb, task: str) -> int:
    return next(i for i, c in enumerate(nb.cells) if cells.role(c) == "answer" and cells.function_of(c) == task)


def plain_in(nb, name: str) -> frozenset[str]:
    optional, handed_out = needed._released(name)
    sources = [needed._as_released(c.source, optional, name) for c in nb.cells if c.cell_type == "code"]
    analyses = [needed._Analysis.of(source, trusted=source in handed_out) for source in sources]
    course_calls = frozenset().union(*(a.uses for s, a in zip(sources, analyses) if s in handed_out))
    return purity.plain_functions([a.definitions for a in analyses], needed._only_imported(analyses), exposed=course_calls)


def with_answer(task: str, source: str, name: str = "01_rigid_motion"):
    nb = solved(name)
    nb.cells[answer_index(nb, task)].source = source
    return nb


@pytest.mark.parametrize("name", list(EXERCISES))
def test_the_references_answers_are_plain_and_every_figure_and_check_cell_is_left_out(name):
    """As ``jgrade solve`` writes them on this machine (its checks cell's data computed here)."""
    exercise = EXERCISES[name]
    nb = solve.solve_notebook(cells.refresh(cells.read(NOTEBOOKS_DIR / f"{name}.ipynb"), exercise), exercise)
    assert {task.name for task in exercise.tasks} <= plain_in(nb, name)
    left_out = needed.not_needed(nb, exercise)
    for i, cell in enumerate(nb.cells):
        if cells.role(cell) in ("figure", "check", "checks"):
            assert i in left_out, cell.source[:60]


#: Sample styles that read what ``np.empty`` hands back, memory as the last call of that size
#: left it (the eighth red team kept a call counter there): they fill it whole before reading it,
#: which the reading does not follow, so every cell runs for them (a saving lost, not a grade).
UNINITIALISED = {("01_rigid_motion", "point_velocity", "index_loop"),
                 ("03_explicit_jacobian", "basic_jacobian", "unit_rate_propagation"),
                 ("05_representations", "analytic_jacobian", "filled_einsum")}


def test_every_sample_style_is_plain_in_its_notebook():
    for name, tasks in styles.answer_styles().items():
        nb = solved(name)
        for task, versions in tasks.items():
            for style, source in versions.items():
                changed = copy.deepcopy(nb)
                changed.cells[answer_index(changed, task)].source = source
                assert (task in plain_in(changed, name)) != ((name, task, style) in UNINITIALISED), (name, task, style)
                assert not needed._Analysis.of(source, trusted=False).dynamic, (name, task, style)


Z = "    return np.zeros((3, 3))"

NOT_PLAIN = {
    "a global list": f"CALLS = []\ndef skew(w):\n    CALLS.append(1)\n{Z}",
    "an alias of one": f"CALLS = []\ndef skew(w):\n    c = CALLS\n    c.append(1)\n{Z}",
    "a helper that keeps it": f"CALLS = []\ndef _note():\n    CALLS.append(1)\ndef skew(w):\n    _note()\n{Z}",
    "a name a function inside makes local": f"CALLS = []\ndef skew(w):\n    def inner():\n        CALLS = 0\n    CALLS.append(1)\n{Z}",
    "a name a comprehension makes local": f"CALLS = []\ndef skew(w):\n    [CALLS for CALLS in range(2)]\n    CALLS.append(1)\n{Z}",
    "a list as a default": f"def skew(w, seen=[]):\n    seen.append(1)\n{Z}",
    "a global list as a default": f"LOG = []\ndef skew(w, log=LOG):\n    log.append(1)\n{Z}",
    "global": f"N = 0\ndef skew(w):\n    global N\n    N += 1\n{Z}",
    "an attribute of itself": f"def skew(w):\n    skew.calls = 1\n{Z}",
    "a decorator": f"import functools\n@functools.lru_cache\ndef skew(w):\n{Z}",
    "a lambda bound to the name": "skew = lambda w: np.zeros((3, 3))",
    "an instance": f"class K:\n    def __call__(self, w):\n    {Z}\nskew = K()",
    "NumPy's random generator": "def skew(w):\n    return np.random.rand(3, 3)",
    "its random module, imported inside": "def skew(w):\n    from numpy import random\n    return random.rand(3, 3)",
    "its random module, kept in a local": "def skew(w):\n    r = np.random\n    return r.rand(3, 3)",
    "NumPy's error state": f"def skew(w):\n    np.seterr(all='ignore')\n{Z}",
    "a file": "def skew(w):\n    np.save('/tmp/skew.npy', np.zeros((3, 3)))\n    return np.load('/tmp/skew.npy')",
    "open": "def skew(w):\n    return open('/tmp/n').read()",
    "a module imported inside": f"def skew(w):\n    import os\n    os.environ['N'] = '1'\n{Z}",
    "text evaluated as code": f"def skew(w):\n    sp.sympify('1 + ' + '1')\n{Z}",
    "sp.S of text": f"def skew(w):\n    sp.S('x' + '1')\n{Z}",
    "a format that reads attributes": f"def skew(w):\n    ('{{0.__glo' + 'bals__}}').format(skew)\n{Z}",
    "two underscores": f"def skew(w):\n    type(w).__subclasses__()\n{Z}",
    "a library's object changed": f"def skew(w):\n    d = np.typecodes\n    d['x'] = 1\n{Z}",
    "a library's object imported by name": f"from numpy import typecodes\ndef skew(w):\n    typecodes['x'] = 1\n{Z}",
    "a constant the cell rebinds": f"TOL = 1e-9\nTOL = []\ndef skew(w):\n    TOL.append(1)\n{Z}",
    "a library function replaced": f"import numpy.linalg\nnumpy.linalg.norm = len\ndef skew(w):\n{Z}",
    "an object's attribute set inside": f"def skew(w):\n    e = np.finfo(float)\n    e.eps = 1.0\n{Z}",
    "a private part of a library": f"def skew(w):\n    np._core.multiarray\n{Z}",
    "a module that is not a library": f"import os\ndef skew(w):\n    os.getcwd()\n{Z}",
    "SymPy's counter of dummy symbols": "def skew(w):\n    return np.zeros((3, 3)) + sp.Dummy().dummy_index",
    # the third red team's
    "a library's object changed through a call": "def skew(w):\n    calls = np.typecodes.setdefault('calls', [])\n"
                                                  f"    calls.append(1)\n{Z}",
    "a library as a default": f"def skew(w, lib=np):\n    lib.typecodes['n'] = 1\n{Z}",
    "a library's object imported inside": f"def skew(w):\n    from numpy import typecodes\n    typecodes['n'] = 1\n{Z}",
    "a library's object imported by name, its method called": "from numpy import typecodes\ndef skew(w):\n"
                                                              f"    typecodes.setdefault('c', []).append(1)\n{Z}",
    "a library imported inside": f"def skew(w):\n    import numpy\n    numpy.typecodes['n'] = 1\n{Z}",
    "rebound by a match capture": f"def skew(w):\n{Z}\nCALLS = []\ndef _counted(w):\n    CALLS.append(1)\n{Z}\n"
                                  "match _counted:\n    case skew:\n        pass",
    "rebound by except-as": f"def skew(w):\n{Z}\ntry:\n    raise ValueError\nexcept ValueError as skew:\n    pass",
    "attributes set by functools": f"import functools\ndef skew(w):\n    functools.update_wrapper(skew, len, assigned=('__doc__',), updated=())\n{Z}",
    "NumPy's polynomial print style": f"def skew(w):\n    np.polynomial.set_default_printstyle('ascii')\n{Z}",
    "SymPy's polynomial switches": f"def skew(w):\n    sp.polys.polyconfig.setup('USE_COLLINS_RESULTANT', True)\n{Z}",
    "a class made by type": f"def skew(w):\n    type('K', (), {{}})\n{Z}",
    # the fourth red team's
    "SymPy's dummy counter, private": f"def skew(w):\n    n = sp.Symbol('x').as_dummy()._count\n{Z}",
    "a library class kept in a local": f"def skew(w):\n    B = sp.Basic\n    B.default_assumptions\n{Z}",
    "SymPy's assumptions through an instance": f"def skew(w):\n    sp.Symbol('x').default_assumptions.setdefault('n', [])\n{Z}",
    "a constant rebound in an annotation": "LOG = ()\ndef _note(x: (LOG := [])):\n    return x\n"
                                           f"def skew(w, log=LOG):\n    log.append(1)\n{Z}",
    "numpy under another name, rebound": f"np = __import__('numpy')\ndef skew(w):\n{Z}",
    # the seventh red team's (tests/grader/test_left_out_cells_agree.py grades them), and their doors:
    # text that SymPy runs, by every road text can take to it
    "text SymPy runs, through simplify": f"def skew(w):\n    sp.simplify('1 + 1')\n{Z}",
    "text SymPy runs, through Matrix": f"def skew(w):\n    sp.Matrix(['1 + 1'])\n{Z}",
    "text SymPy runs, through a method": f"def skew(w):\n    sp.Symbol('x').subs('x', '1 + 1')\n{Z}",
    "text in a local": f"def skew(w):\n    t = '1 + 1'\n    sp.sin(t)\n{Z}",
    "text made by str": f"def skew(w):\n    sp.N(str(w))\n{Z}",
    "text in an f-string": f"def skew(w):\n    sp.expand(f'{{1}} + 1')\n{Z}",
    "text as a default": f"def skew(w, t='1 + 1'):\n    sp.simplify(t)\n{Z}",
    "text as a constant": f"T = '1 + 1'\ndef skew(w):\n    sp.simplify(T)\n{Z}",
    "text handed to a helper that runs it": f"def _run(t):\n    return sp.simplify(t)\ndef skew(w):\n    _run('1 + 1')\n{Z}",
    "text a helper returns": f"def _t():\n    return '1 + 1'\ndef skew(w):\n    sp.simplify(_t())\n{Z}",
    "text a lambda returns": f"def skew(w):\n    t = lambda: '1 + 1'\n    sp.simplify(t())\n{Z}",
    "text through map": f"def skew(w):\n    list(map(sp.simplify, ['1 + 1']))\n{Z}",
    "text through sorted's key": f"def skew(w):\n    sorted(['1 + 1'], key=sp.simplify)\n{Z}",
    "text through reduce": f"import functools\ndef skew(w):\n    functools.reduce(lambda a, b: sp.simplify(b), ['1', '2'])\n{Z}",
    "text through a library function held in a local": f"def skew(w):\n    f = sp.simplify\n    f('1 + 1')\n{Z}",
    "text through a dict's keys": f"def skew(w):\n    d = {{'1 + 1': 0}}\n    sp.simplify(list(d)[0])\n{Z}",
    "text through an exception": f"def skew(w):\n    try:\n        raise ValueError('1 + 1')\n    except ValueError as e:\n"
                                 f"        sp.simplify(e.args[0])\n{Z}",
    "text through an array of text": f"def skew(w):\n    sp.Matrix(np.array(['1 + 1']))\n{Z}",
    "text put into an argument": f"def skew(w):\n    w[0] = '1 + 1'\n{Z}",
    "text handed back to the course's cells": "def skew(w):\n    return '1 + 1'",
    "a library's text option that is not literal": f"def skew(w):\n    m = 'berkowitz'\n    sp.Matrix([[1]]).det(method=m + '')\n{Z}",
    # members of submodules the table does not list, and what they keep
    "a submodule's list as a default": f"from sympy.polys.benchmarks.bench_groebnertools import E\ndef skew(w, seen=E):\n    seen.append(1)\n{Z}",
    "a submodule's configuration": f"from sympy.polys.polyconfig import query\ndef skew(w):\n    query\n{Z}",
    "a submodule's global setter": f"from numpy.polynomial import set_default_printstyle\ndef skew(w):\n    set_default_printstyle\n{Z}",
    "a submodule imported inside": f"def skew(w):\n    from sympy.polys import polyconfig\n    polyconfig.query\n{Z}",
    "a module imported inside under a name also bound": f"def skew(w):\n    import math\n    math = w\n{Z}",
    "a library's member the table does not list": f"def skew(w):\n    np.typecodes.get('All')\n{Z}",
    "an attribute of a value the table does not list": f"def skew(w):\n    np.zeros(1).dtype.names\n{Z}",
    "a library's class kept": f"def skew(w):\n    M = sp.Matrix\n    M.hstack\n{Z}",
    "an identity": f"def skew(w):\n    n = sp.Integer(7) is sp.Integer(7)\n{Z}",
    "a module held in a local": f"def skew(w):\n    m = np.linalg\n    m.norm(w)\n{Z}",
    "text as a sort key's default": f"def skew(w):\n    sorted([1, 2], key=lambda x, t='1 + 1': sp.simplify(t))\n{Z}",
    "text an operator hands to a quaternion": f"def skew(w):\n    sp.Quaternion(1, 2, 3, 4) + '1 + 1'\n{Z}",
    "text a matrix is raised to": f"def skew(w):\n    t = '1 + 1'\n    sp.Matrix([[1]]) ** t\n{Z}",
    "text added by sum": f"def skew(w):\n    sum([sp.Quaternion(1, 2, 3, 4)], '1 + 1')\n{Z}",
    "text NumPy adds to objects": f"def skew(w):\n    np.add(np.array([sp.Quaternion(1, 2, 3, 4)]), '1 + 1')\n{Z}",
    "text added to what a helper was handed": "def _say(name):\n    return len(name + ': 1 + 1')\n"
                                              f"def skew(w):\n    _say(sp.Quaternion(1, 2, 3, 4))\n{Z}",
    "a library function held under a helper's name": "def skew(w):\n    def f(t):\n        return 0\n    f = sp.simplify\n"
                                                      f"    f('1 + 1')\n{Z}",
    # where in memory an object lies, told by the order of a set (a left-out figure moves what comes after it)
    "a set of lambdas": f"def skew(w):\n    n = [f() for f in {{lambda: 0, lambda: 1}}][0]\n{Z}",
    "a set of functions": f"def _a():\n    return 0\ndef skew(w):\n    n = [f() for f in {{_a, skew}}]\n{Z}",
    "a set of iterators": f"def skew(w):\n    its = [iter([0]), iter([1])]\n    n = [next(i) for i in set(its)][0]\n{Z}",
    "an iterator kept": f"def skew(w):\n    it = iter([0])\n    s = {{it}}\n{Z}",
    "a set of exceptions": f"def skew(w):\n    n = {{ValueError(), ValueError()}}\n{Z}",
    "a caught exception kept": f"def skew(w):\n    try:\n        raise ValueError\n    except ValueError as e:\n        s = {{e}}\n{Z}",
    "a set of bound methods": f"def skew(w):\n    a, b = [], []\n    n = {{a.append, b.append}}\n{Z}",
    "a function defined inside, kept": f"def skew(w):\n    def f():\n        return 0\n    s = {{f}}\n{Z}",
    "a generator": "def skew(w):\n    yield np.zeros((3, 3))",
    "a set of NaNs looped over": f"def skew(w):\n    n = [x == 0.0 for x in {{np.inf - np.inf, 0.0, np.inf - np.inf}}][0]\n{Z}",
    "a set made a list": f"def skew(w):\n    n = list(set([np.inf - np.inf, 0.0]))[0]\n{Z}",
    "a set handed on": f"def _first(s):\n    return next(iter(s))\ndef skew(w):\n    n = _first(frozenset([np.inf - np.inf, 0.0]))\n{Z}",
    "a set returned": "def skew(w):\n    return {np.inf - np.inf, 0.0}",
    "sets made where no reading follows": f"def skew(w):\n    n = [sorted(s) for s in map(set, [[1.0, 2.0]])]\n{Z}",
    "a context kept": f"def skew(w):\n    with np.errstate(all='ignore') as e:\n        s = {{e}}\n{Z}",
    "names SymPy makes into something else": f"def skew(w):\n    sp.symbols('x', cls=sp.simplify)\n{Z}",
    "text added to an argument in place": f"def skew(w):\n    w += ['1 + 1']\n{Z}",
    "the number of a dummy symbol, through its sort key": "def skew(w):\n    d = sp.Matrix([[1, 2], [3, 4]]).charpoly().as_expr()\n"
                                                        f"    k = [sp.default_sort_key(s) for s in d.free_symbols]\n{Z}",
    "a sort key handed to a helper that calls it": "def _h(key):\n    return key(sp.Integer(1))\n"
                                                   f"def skew(w):\n    _h(key=sp.default_sort_key)\n{Z}",
}


@pytest.mark.parametrize("answer", list(NOT_PLAIN.values()), ids=list(NOT_PLAIN))
def test_a_function_that_keeps_or_reaches_state_is_not_plain_and_the_cells_calling_it_run(answer):
    nb = with_answer("skew", answer)
    assert "skew" not in plain_in(nb, "01_rigid_motion")
    left_out = needed.not_needed(nb, EXERCISES["01_rigid_motion"])
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and "skew" in needed._Analysis.of(cell.source, trusted=True).uses:
            assert i not in left_out, cell.source[:60]


def test_a_constant_another_cell_rebinds_is_not_one():
    nb = with_answer("skew", f"TOL = 1e-9\ndef skew(w):\n    return np.zeros((3, 3)) + TOL")
    assert "skew" in plain_in(nb, "01_rigid_motion")
    k = answer_index(nb, "unskew")
    nb.cells[k].source += "\nTOL = np.zeros(1)\n"
    assert "skew" not in plain_in(nb, "01_rigid_motion")


def test_a_library_function_replaced_anywhere_makes_nothing_plain():
    """``np.linalg.norm = counting`` would make a library function the student's own."""
    nb = solved("01_rigid_motion")
    k = answer_index(nb, "unskew")
    nb.cells[k].source += "\n_n = []\ndef _counting(v):\n    _n.append(1)\n    return 0.0\nnp.linalg.norm = _counting\n"
    assert plain_in(nb, "01_rigid_motion") == frozenset()


def test_a_plain_function_may_change_its_arguments_but_a_cell_handing_it_the_runs_objects_runs(monkeypatch):
    """A plain function may write into what it is handed; that matters only where a left-out cell
    hands it an object that a cell the run keeps holds: a handed-out cell binds ``w``, another
    calls ``skew(w)``, and the student reads ``w`` after both. The second is run, as the first."""
    import types

    import nbformat

    setup, bind, call = "import numpy as np", "w = np.array([1.0, 2.0, 3.0])", "skew(w)"
    optional = {source: needed._Analysis.of(source, trusted=True) for source in (bind, call)}
    monkeypatch.setattr(needed, "_released", lambda name: (optional, frozenset({setup, bind, call})))
    monkeypatch.setattr(needed, "_course_imports", lambda name: frozenset({("np", "numpy")}))
    exercise = types.SimpleNamespace(name="toy", tasks=[types.SimpleNamespace(name="skew")])
    answer = "def skew(w):\n    w[0] = 0.0\n    return np.zeros((3, 3))"
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in (setup, answer, bind, call)])
    assert needed.not_needed(nb, exercise) == frozenset({2, 3})  # nothing reads w: both may go
    nb.cells.append(nbformat.v4.new_code_cell("print(w[0])"))
    assert needed.not_needed(nb, exercise) == frozenset()


@pytest.mark.parametrize("answer", [
    # the third red team's: a library function replaced, then called by the figures
    "_np_cross = np.cross\n_crossed = []\ndef _logged(a, b, *args, **kwargs):\n    _crossed.append(1)\n"
    "    return _np_cross(a, b, *args, **kwargs)\nnp.cross = _logged",
    # a finaliser, run when a figure rebinds the name that holds its object
    "_gone = []\nclass _Marker:\n    def __del__(self):\n        _gone.append(1)\nfig = _Marker()",
    # the namespace, through a frame
    "def _namespace():\n    try:\n        raise ValueError\n    except ValueError as e:\n"
    "        return e.__traceback__.tb_frame.f_builtins['glob' + 'als']()",
    # a generator that cleans up when it is collected, at a moment the figures' garbage decides
    "_done = []\ndef _g():\n    try:\n        yield 1\n    finally:\n        _done.append(1)",
    "import threading\nthreading.Thread(target=lambda: None).start()",
    "np.set_printoptions(formatter={'float': lambda x: str(x)})",
    # the fourth red team's: a library function replaced without setting an attribute, and code
    # compiled from text and run as a function
    "from unittest import mock\n_np_cross = np.cross\nmock.patch.object(np, 'cross', lambda a, b: _np_cross(a, b)).start()",
    "_hidden = {}\n_code = compile('import numpy\\nnumpy.x = 1\\n', '<h>', 'exec')\ntype(lambda: 0)(_code, _hidden)()",
    # what warnings the left-out cells' calls have shown already, read back through stderr
    "import io, contextlib\n_buf = io.StringIO()\nwith contextlib.redirect_stderr(_buf):\n    skew([0, 0, 0])",
    "import warnings\nwith warnings.catch_warnings(record=True) as _w:\n    skew([0, 0, 0])",
])
def test_code_that_could_notice_a_left_out_figure_keeps_it(answer):
    """Not only calls: a figure runs the student's code when they replace a library function or
    a finaliser fires on a rebinding, and a frame or a thread sees the namespace. Each keeps the
    figures (and every cell, where the reading cannot follow)."""
    nb = solved("01_rigid_motion")
    nb.cells[answer_index(nb, "skew")].source += "\n\n" + answer + "\n"
    left_out = needed.not_needed(nb, EXERCISES["01_rigid_motion"])
    assert not any(cells.role(nb.cells[i]) == "figure" for i in left_out)


READ_ELSEWHERE = {
    # the fifth red team's: a plain skew writes state a function that is not plain reads back
    "SymPy's dummy counter": ("import numpy as np\ndef skew(w):\n    sp.Symbol('x').as_dummy()\n"
                              "    return np.zeros((3, 3))",
                              "def point_velocity(v_a, omega, p, v_rel=None):\n    n = sp.Dummy().dummy_index\n"
                              "    return np.cross(omega, p) + n"),
    "a file": ("import os\nos.makedirs('/tmp/skew-dumps', exist_ok=True)\ndef skew(w):\n"
               "    np.zeros(3).dump('/tmp/skew-dumps/x')\n    return np.zeros((3, 3))",
               "import os\ndef point_velocity(v_a, omega, p, v_rel=None):\n"
               "    return np.cross(omega, p) + len(os.listdir('/tmp/skew-dumps'))"),
    "SymPy's cache": ("ANCHOR = sp.Symbol('anchor')\ndef skew(w):\n    for i in range(1100):\n"
                      "        sp.Symbol('t' + str(i))\n    return np.zeros((3, 3))", None),
    # or plants a callback a left-out figure or try cell would call
    "matplotlib's units registry": ("import matplotlib.units as munits\nCALLS = []\n"
                                    "class Conv(munits.ConversionInterface):\n    pass\n"
                                    "munits.registry[np.ndarray] = Conv()\ndef skew(w):\n    return np.zeros((3, 3))", None),
    "print options entered": ("CALLS = []\ndef fmt(x):\n    CALLS.append(1)\n    return repr(float(x))\n"
                              "_po = np.printoptions(formatter={'float_kind': fmt})\n_po.__enter__()\n"
                              "def skew(w):\n    return np.zeros((3, 3))", None),
    # or runs code where a function is defined, in an annotation
    "an annotation that calls": ("def skew(w: np.seterr(all='raise')) -> None:\n    return np.zeros((3, 3))", None),
    "a constant's annotation that calls": ("N: print('planted') = 3\ndef skew(w):\n    return np.zeros((3, 3))", None),
    # or is a test the student left in: it runs where it is, and could read what is left behind
    "a test call": ("def skew(w):\n    return np.zeros((3, 3))\nprint(skew([1, 2, 3]))", None),
}


@pytest.mark.parametrize("skew_cell, point_velocity_cell", list(READ_ELSEWHERE.values()), ids=list(READ_ELSEWHERE))
def test_code_that_is_not_only_plain_definitions_runs_every_cell(skew_cell, point_velocity_cell):
    """A plain function may still write what the libraries keep (a counter, a cache, a file);
    only code that is not plain could read it back, and a statement at a cell's top level could
    plant a callback: where the student's code is anything but plain definitions, every cell runs."""
    nb = with_answer("skew", skew_cell)
    if point_velocity_cell:
        nb.cells[answer_index(nb, "point_velocity")].source = point_velocity_cell
    assert needed.not_needed(nb, EXERCISES["01_rigid_motion"]) == frozenset()


def _bank_of_right_answers():
    """``(task, source)`` for each right answer of ``tests/notebooks/test_wrong_answers.py``'s
    ``RIGHT``, as an answer cell: the function named for its task, with the helpers it calls."""
    import ast
    from pathlib import Path

    tree = ast.parse((Path(__file__).parents[1] / "notebooks" / "test_wrong_answers.py").read_text(encoding="utf-8"))
    defs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    right = next(n for n in tree.body if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "RIGHT")
    for key, answers in zip(right.value.keys, right.value.values):
        for answer in answers.elts:
            needed_defs, stack = [], [answer.id]
            while stack:
                name = stack.pop()
                if name not in needed_defs:
                    needed_defs.append(name)
                    stack += [n.id for n in ast.walk(defs[name]) if isinstance(n, ast.Name) and n.id in defs]
            renamed = [ast.unparse(defs[name]) for name in reversed(needed_defs)]
            source = "import math\n\n" + "\n\n".join(renamed).replace(answer.id, key.value)
            yield key.value, answer.id, source


BANK = list(_bank_of_right_answers())


@pytest.mark.parametrize("task, answer, source", BANK, ids=[answer for _, answer, _ in BANK])
def test_every_right_answer_of_the_bank_is_plain_in_its_notebook(task, answer, source):
    """The right answers in other styles that the public checks are tested on: an honest student
    who writes one keeps the saving."""
    name = next(ex.name for ex in EXERCISES.values() if task in {t.name for t in ex.tasks})
    nb = with_answer(task, source, name)
    assert task in plain_in(nb, name)
    assert needed.not_needed(nb, EXERCISES[name])


STILL_PLAIN = {
    "a comparison": "def skew(w):\n    if len(w) == 3 and 'x' != 'y':\n        return _hat(w)\n    raise ValueError('w: expected 3 numbers')",
    "an exception's message": "def skew(w):\n    if len(w) != 3:\n        raise ValueError(f'w: expected 3 numbers, got {len(w)} ({str(w)})')\n    return _hat(w)",
    "a helper that only raises with it": "def _check(x, name):\n    if len(x) != 3:\n        raise ValueError(f'{name}: expected 3')\n"
                                         "def skew(w):\n    _check(w, 'w')\n    return _hat(w)",
    "einsum's subscripts": "def skew(w):\n    eps = np.zeros((3, 3, 3))\n    eps[0, 1, 2] = eps[1, 2, 0] = eps[2, 0, 1] = 1.0\n"
                           "    eps[0, 2, 1] = eps[2, 1, 0] = eps[1, 0, 2] = -1.0\n    return -np.einsum('ijk,k->ij', eps, np.asarray(w, dtype=float))",
    "SymPy's names": "def skew(w):\n    a, b, c = sp.symbols('a b c')\n    M = sp.Matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])\n"
                     "    return np.array(M.subs({a: w[0], b: w[1], c: w[2]}), dtype=float)",
    "a literal option": "def skew(w):\n    return _hat(np.asarray(w, dtype='float64').ravel(order='F'))",
    "a table of values keyed by text": "def skew(w):\n    return {'hat': _hat(w), 'other': None}['hat']",
    "a module imported inside": "def skew(w):\n    import math\n    from numpy import linalg as la\n    return _hat(w) * math.cos(0.0) * la.norm([1.0])",
    "a message built up": "def skew(w):\n    message = 'w: '\n    if len(w) != 3:\n        message += f'expected 3 numbers, got {len(w)}'\n"
                          "        raise ValueError(message)\n    return _hat(w)",
    "iterators used up": "def skew(w):\n    a, b, c = map(float, w)\n    sizes = iter([1, 2])\n    n = next(sizes) + sum(x for x in range(2))\n"
                         "    pairs = dict.fromkeys(zip([1, 2], [3, 4]))\n    return _hat([a, b, c]) + 0 * len(pairs) * n",
    "a set asked what it holds": "def skew(w):\n    seen = set([1.0, 2.0]) | {3.0}\n    seen |= set(w)\n"
                                 "    if 1.0 in seen and len(seen) > 1 and not seen & {7.0}:\n        return _hat(w)\n    return _hat(w)",
    "SymPy's order, as a key": "def skew(w):\n    s = sorted(sp.symbols('b a'), key=lambda c: (sp.count_ops(c), sp.default_sort_key(c)))\n"
                               "    return _hat(w) + 0 * len(sorted(s, key=sp.default_sort_key))",
}
_HAT = "def _hat(w):\n    x, y, z = np.asarray(w, dtype=float).reshape(3)\n    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])\n"


@pytest.mark.parametrize("answer", list(STILL_PLAIN.values()), ids=list(STILL_PLAIN))
def test_text_that_goes_nowhere_it_could_run_leaves_a_function_plain(answer):
    nb = with_answer("skew", _HAT + answer)
    assert "skew" in plain_in(nb, "01_rigid_motion")
    assert needed.not_needed(nb, EXERCISES["01_rigid_motion"])
