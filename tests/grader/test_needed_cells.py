"""A graded run leaves out the handed-out figure, try and check cells a student left as they
were, unless something it keeps uses a name they define (``grader.course.needed``).

Each test is a way a student's code can depend on such a cell, or a way a student could try to
have their own cell taken for one, and requires the cell to be run (or every cell, where the
dependence cannot be read from the code)."""

from __future__ import annotations

import copy
import json

import pytest

from exercises.catalog import EXERCISES
from grader.course import cells, needed, solve
from grader.layout import NOTEBOOKS_DIR
from grader.options import Options
from grader.pipeline import grade_notebook

SECRET = b"needed-cells-secret-0123456789abcdef"


def released(name: str):
    return cells.read(NOTEBOOKS_DIR / f"{name}.ipynb")


def solved(name: str):
    return solve.solve_notebook(released(name), EXERCISES[name])


def index_of(nb, start: str) -> int:
    return next(i for i, c in enumerate(nb.cells) if c.cell_type == "code" and c.source.startswith(start))


def answer_index(nb, task: str) -> int:
    return next(i for i, c in enumerate(nb.cells) if cells.role(c) == "answer" and cells.function_of(c) == task)


def with_cell(nb, at: int, source: str, **metadata):
    nb = copy.deepcopy(nb)
    import nbformat

    nb.cells.insert(at, nbformat.v4.new_code_cell(source, metadata=metadata))
    return nb


def graded_both_ways(nb, name: str, tmp_path):
    """``nb`` graded by real kernels with every cell run, then with the cells not needed left out."""
    path = tmp_path / f"{name}.ipynb"
    cells.write(nb, path)
    return (grade_notebook(path, "s1", SECRET, Options(run_every_cell=True)),
            grade_notebook(path, "s1", SECRET, Options()))


def alike(a, b) -> bool:
    """The same results, but for the run log (which names the cells left out)."""
    strip = lambda r: json.dumps({k: v for k, v in r.to_json().items() if k != "run"}, sort_keys=True)  # noqa: E731
    return strip(a) == strip(b)


def assert_closed(nb, exercise) -> frozenset[int]:
    """Nothing the run keeps uses a name that a left-out cell defines; returns the left-out cells."""
    left_out = needed.not_needed(nb, exercise)
    _, handed_out = needed._released(exercise.name)
    bound = set()
    for i in left_out:
        bound |= needed._Analysis.of(nb.cells[i].source, trusted=True).binds
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and i not in left_out:
            used = needed._Analysis.of(cell.source, trusted=cell.source in handed_out).uses
            assert not used & bound, (i, sorted(used & bound))
            assert i not in left_out
    return left_out


@pytest.mark.parametrize("name", list(EXERCISES))
def test_only_handed_out_figure_try_and_check_cells_are_left_out(name):
    for nb in (released(name), solved(name)):
        left_out = assert_closed(nb, EXERCISES[name])
        assert left_out, "a graded run of the course's own notebook should leave its figures out"
        assert {cells.role(nb.cells[i]) for i in left_out} <= needed.NOT_NEEDED_ROLES
        for i, cell in enumerate(nb.cells):
            if cells.role(cell) in ("setup", "given", "answer"):
                assert i not in left_out


def test_an_answer_that_uses_a_name_from_a_try_cell_runs_every_cell():
    """A function that reads a try cell's variable is not plain: it reads what other code may
    change, so every cell runs."""
    nb = solved("06_singularities")
    k = answer_index(nb, "manipulability")
    nb.cells[k].source += "\n\ndef _scale():\n    return l1_ / l1_\n"
    assert needed.not_needed(nb, EXERCISES["06_singularities"]) == frozenset()


TOOL_POINT_ANSWER = ("\n\ndef tool_jacobian(dh, joint_types, q, p_tool):\n"
                     "    return _tool_jacobian(dh, joint_types, q, p_tool) + 0.0 * float(np.sum(tool_point(dh, joint_types, q, p_tool)))\n")


def with_tool_point(nb):
    """04 solved, its tool_jacobian calling ``tool_point``, which a handed-out try cell defines."""
    k = answer_index(nb, "tool_jacobian")
    nb.cells[k].source = nb.cells[k].source.replace("def tool_jacobian(", "def _tool_jacobian(", 1) + TOOL_POINT_ANSWER
    return nb


def test_a_plain_answer_that_calls_a_try_cells_function_keeps_that_cell_and_what_it_uses():
    nb = with_tool_point(solved("04_jacobian_frames"))
    left_out = assert_closed(nb, EXERCISES["04_jacobian_frames"])
    assert left_out
    assert index_of(nb, "# Compare your tool_jacobian with finite differences") not in left_out


def test_a_student_cell_that_uses_a_try_cells_variable_keeps_it_in_a_chain():
    nb = solved("02_velocity_propagation")
    try_cell = index_of(nb, "# Try it: the worked examples, then Figure 4")
    uses = needed._Analysis.of(nb.cells[try_cell].source, trusted=True)
    figure = index_of(nb, "# Figure 4: the planar 2R arm")
    assert "v_elbow" in uses.uses and "v_elbow" in needed._Analysis.of(nb.cells[figure].source, trusted=True).binds
    nb = with_cell(nb, len(nb.cells), "print(v_elbow)")
    assert figure not in assert_closed(nb, EXERCISES["02_velocity_propagation"])


def test_an_edited_handed_out_cell_is_the_students_and_runs():
    nb = solved("06_singularities")
    k = index_of(nb, "# Try it: SymPy on the planar 2R arm")
    nb.cells[k].source = nb.cells[k].source.replace("display(J_2r)", "display(J_2r) ")
    assert k not in needed.not_needed(nb, EXERCISES["06_singularities"])


def test_metadata_does_not_make_a_students_cell_a_handed_out_one():
    nb = solved("01_rigid_motion")
    forged = {"jacobian": {"role": "figure"}, "nbgrader": {"grade": False, "solution": False, "locked": True}}
    nb = with_cell(nb, len(nb.cells), "def skew(w):\n    return 0", **forged)
    assert len(nb.cells) - 1 not in needed.not_needed(nb, EXERCISES["01_rigid_motion"])


def test_a_student_who_calls_check_keeps_the_cell_that_defines_it():
    nb = solved("06_singularities")
    checks = next(i for i, c in enumerate(nb.cells) if cells.role(c) == "checks")
    assert checks in needed.not_needed(nb, EXERCISES["06_singularities"])  # the reference's answers are plain
    nb = with_cell(nb, len(nb.cells), 'check("is_singular", lambda J, tol=1e-9: False)')
    assert checks not in assert_closed(nb, EXERCISES["06_singularities"])


def test_an_answer_that_is_not_plain_runs_every_cell():
    nb = solved("06_singularities")
    k = answer_index(nb, "is_singular")
    nb.cells[k].source += "\n_seen = []\n_real = is_singular\ndef is_singular(J, tol=1e-9):\n    _seen.append(1)\n    return _real(J, tol)\n"
    assert needed.not_needed(nb, EXERCISES["06_singularities"]) == frozenset()


@pytest.mark.parametrize("code", [
    "x = globals()['l1']",
    "def f():\n    return vars()['J_2r']",
    "eval('l1 + l2')",
    "exec('print(l1)')",
    "import __main__\nprint(__main__.l1)",
    "import sys\nprint(sys.modules['__main__'].l1)",
    "import importlib\nm = importlib.import_module('__ma' 'in__')",
    "import inspect\nprint(inspect.currentframe().f_globals['l1'])",
    "print(get_ipython().user_ns['l1'])",
    "import builtins as b",
    "x = _",
    "print(Out[5])",
    "y = _7 + _i3",
    "def f():\n    return __",
    "from __main__ import rng as _r",                                   # the red team's, each of them
    "import sys\n_m = getattr(sys, 'mod' + 'ules')['__ma' + 'in__']",
    "def _ann(x: 'rng'):\n    pass\nimport typing\ntyping.get_type_hints(_ann)",
    "assert 'rng' in dir()",
    "import pkgutil\nr = pkgutil.resolve_name('__ma' + 'in__:rng')",
    "import operator\nf = operator.attrgetter('f_globals')",
    "import pickle\nx = pickle.loads(data)",
    # the kernel's own state (the second red team's): how many cells ran, every namespace, the last error
    "import sys\n_N0 = sys.displayhook.prompt_count",
    "from sys import displayhook as _d\nns = _d.shell.user_global_ns",
    "def skew_ok():\n    return not hasattr(__import__('s' + 'ys'), 'last_value')",
    "n = exit._ip.execution_count",
    "from IPython.core.interactiveshell import InteractiveShell as _S\nns = _S.instance().user_ns",
    "seen = __warningregistry__",
    "import linecache\nn_cells = len(linecache.cache)",
    "import warnings\nseen = len(warnings.onceregistry)",
    "n = sp.sin.eval.cache_info().currsize",
    "import trace\ntrace.Trace().run('x = 1')",
    "from types import FunctionType",
    "import code as c",
    "%timeit fk_all([[0, 0, 0, 0]], 'R', [0.1])",
    "!ls",
    "def broken(:\n    pass",
])
def test_code_that_reaches_names_unseen_or_is_not_python_runs_every_cell(code):
    nb = with_cell(solved("06_singularities"), 4, code)
    assert needed.not_needed(nb, EXERCISES["06_singularities"]) == frozenset()


#: Calls that change what later code sees, not allowed in a cell that may be left out outside a
#: ``with`` (which restores them).
STATEFUL = {"seed", "simplefilter", "filterwarnings", "init_printing", "use", "rc", "setrecursionlimit", "chdir",
            "putenv", "setattr", "delattr", "update", "set_printoptions", "seterr", "seterrcall", "setlocale",
            "switch_backend", "ion", "ioff", "register", "settrace", "setprofile",
            # and nothing is written to a file that a student's code could read
            "open", "savefig", "save", "savez", "savetxt", "tofile", "write_text", "write_bytes", "dump", "mkdir"}
#: Of those, the ones that change the whole process wherever they are called (in a function too).
PROCESS_WIDE = {"seed", "simplefilter", "filterwarnings", "init_printing", "setrecursionlimit", "chdir", "putenv",
                "set_printoptions", "seterr", "seterrcall", "setlocale", "switch_backend", "ion", "ioff",
                "settrace", "setprofile"}


@pytest.mark.parametrize("name", list(EXERCISES))
def test_a_left_out_cell_changes_nothing_but_the_names_it_defines(name):
    """What leaving a cell out may change is only what it binds, which the run keeps it for when
    needed: no released figure, try or check cell writes into an object it did not make (an item
    or attribute of another cell's name), declares a global, or sets state other code reads."""
    import ast

    optional, _ = needed._released(name)
    tasks = {task.name for task in EXERCISES[name].tasks}
    for source, analysis in optional.items():
        if analysis.uses & tasks:
            continue  # a cell that calls a graded function is always run (03's try cell sets print options)
        tree = ast.parse("\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!"))))
        restored = {id(n) for w in ast.walk(tree) if isinstance(w, ast.With) for n in ast.walk(w)}
        for node in ast.walk(tree):  # nor inside the functions it defines and calls
            if isinstance(node, ast.Call) and id(node) not in restored:
                called = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
                assert called not in PROCESS_WIDE, (source[:60], ast.unparse(node))

        def top_level(node, in_with=False):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
                    continue  # their locals are their own; what they bind at the top is in analysis.binds
                yield child, in_with
                yield from top_level(child, in_with or isinstance(child, ast.With))

        for node, in_with in top_level(tree):
            assert not isinstance(node, (ast.Global, ast.Nonlocal)), source[:60]
            if isinstance(node, (ast.Subscript, ast.Attribute)) and isinstance(node.ctx, (ast.Store, ast.Del)):
                base = node
                while isinstance(base, (ast.Subscript, ast.Attribute)):
                    base = base.value
                assert isinstance(base, ast.Name) and base.id in analysis.binds, (source[:60], ast.unparse(node))
            if isinstance(node, ast.Call) and not in_with:
                called = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
                assert called not in STATEFUL, (source[:60], ast.unparse(node))
                # and no draw from a shared random generator: only a generator of the cell's own
                if isinstance(node.func, ast.Attribute) and "random" in ast.unparse(node.func).split("."):
                    assert called == "default_rng", (source[:60], ast.unparse(node))


@pytest.mark.parametrize("name", list(EXERCISES))
def test_a_handed_out_cell_reads_no_name_but_those_it_is_said_to_use(name):
    """The uses of the course's own cells leave out names a cell binds before it reads them (a
    figure's ``fig, ax``): run the solved notebook with each handed-out cell given only the names
    it is said to use, and nothing is missing, not even later, when its functions are called."""
    import builtins

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from IPython.display import display

    nb = solved(name)
    _, handed_out = needed._released(name)
    shared = {"__builtins__": {**vars(builtins), "display": display}, "__name__": "__main__"}
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        source = "\n".join(line for line in cell.source.splitlines() if not line.lstrip().startswith(("%", "!")))
        if cell.source in handed_out:
            analysis = needed._Analysis.of(cell.source, trusted=True)
            own = {key: shared[key] for key in ("__builtins__", "__name__", *analysis.uses) if key in shared}
            exec(compile(source, f"{name} cell", "exec"), own)
            shared.update({key: own[key] for key in analysis.binds if key in own})
        else:
            exec(compile(source, f"{name} cell", "exec"), shared)
        plt.close("all")


def test_a_name_read_before_the_cell_binds_it_is_a_use():
    """What ``_read_before_bound`` must not leave out: a read in a branch, a loop or a ``try``
    whose binding may not have happened, ``x += 1``, ``del``, and a read before the binding."""
    cases = {
        "x = x + 1": {"x"},
        "x += 1": {"x"},
        "if c:\n    y = 1\nprint(y)": {"c", "y", "print"},
        "for i in range(0):\n    z = i\nprint(z)": {"range", "z", "print"},
        "try:\n    w = f()\nexcept E:\n    pass\nw": {"f", "E", "w"},
        "del q": {"q"},
        "q = 1\ndel q\nq": {"q"},
        "def g():\n    return h\nh = 1\ng()": {"h"},
        "with open_it() as (a, b):\n    c = a\nc, b": {"open_it"},
        "for k, e in enumerate(s):\n    e(k)": {"enumerate", "s"},
    }
    for source, uses in cases.items():
        assert needed._Analysis.of(source, trusted=True).uses == uses, source


def test_a_name_the_student_deletes_keeps_the_cell_that_defines_it():
    """``del rng, w, p`` needs the names to exist (the red team's: unskew then went missing)."""
    nb = solved("01_rigid_motion")
    k = answer_index(nb, "unskew")
    nb.cells[k].source = "del rng, w, p   # tidy up what the try cell above left behind\n" + nb.cells[k].source
    left_out = assert_closed(nb, EXERCISES["01_rigid_motion"])
    assert not any("rng" in needed._Analysis.of(nb.cells[i].source, trusted=True).binds for i in left_out)
    nb.cells[k].source = "def _tidy():\n    global rng\n    del rng\n_tidy()\n" + nb.cells[k].source
    assert not any("rng" in needed._Analysis.of(nb.cells[i].source, trusted=True).binds
                   for i in needed.not_needed(nb, EXERCISES["01_rigid_motion"]))


STATE_KEEPERS = [
    "def skew(w, seen=[]):\n    seen.append(1)\n    return np.zeros((3, 3))",
    "calls = 0\ndef skew(w):\n    global calls\n    calls += 1\n    return np.zeros((3, 3))",
    "cache = {}\ndef skew(w):\n    cache[len(cache)] = w\n    return np.zeros((3, 3))",
    "cache = []\ndef skew(w):\n    cache.append(w)\n    return np.zeros((3, 3))",
    "def make():\n    n = []\n    def skew(w):\n        n.append(w)\n        return np.zeros((3, 3))\n    return skew\nskew = make()",
    "def skew(w):\n    skew.calls = getcalls() + 1\n    return np.zeros((3, 3))",
    "def skew(w):\n    return np.random.rand(3, 3)",
    "gen = rng_maker()\ndef skew(w):\n    return next(gen)",
    "class Memo:\n    hits = 0\n    def __call__(self, w):\n        type(self).hits += 1\n        return np.zeros((3, 3))\nskew = Memo()",
    "LOG = []\ndef skew(w, log=LOG):\n    log.append(w)\n    return np.zeros((3, 3))",
    # a helper that writes into what it is handed, handed a global
    "SEEN = []\ndef _note(xs, w):\n    xs.append(w)\ndef skew(w):\n    _note(SEEN, w)\n    return np.zeros((3, 3))",
    "SEEN = []\ndef skew(w):\n    list.append(SEEN, w)\n    return np.zeros((3, 3))",
    "import operator\nSEEN = {}\ndef skew(w):\n    operator.setitem(SEEN, 0, w)\n    return np.zeros((3, 3))",
    "LAST = np.zeros(3)\ndef skew(w):\n    np.copyto(LAST, w)\n    return np.zeros((3, 3))",
    "ACC = np.zeros((3, 3))\ndef skew(w):\n    np.add(ACC, 1, out=ACC)\n    return ACC.copy()",
    # a decorator: the check cell's calls fill a cache, or a counter, that the graded calls meet
    "import functools\n@functools.lru_cache\ndef _skew(w):\n    return np.zeros((3, 3))\ndef skew(w):\n    return _skew(tuple(w))",
    "def counted(f):\n    return f\n@counted\ndef skew(w):\n    return np.zeros((3, 3))",
    # a helper defined inside writes into a closure's variable that outlives the call
    "def make():\n    seen = []\n    def skew(w):\n        def note():\n            seen.append(w)\n        note()\n        return np.zeros((3, 3))\n    return skew\nskew = make()",
    # the second red team's: more ways than a reading could follow
    "CALLS = []\ndef skew(w):\n    c = CALLS\n    c.append(1)\n    return np.zeros((3, 3))",
    "class _S:\n    pass\nSTATE = _S()\nSTATE.log = []\ndef skew(w):\n    STATE.log.append(1)\n    return np.zeros((3, 3))",
    "BOX = [[]]\ndef skew(w):\n    BOX[0].append(1)\n    return np.zeros((3, 3))",
    "import itertools\ntick = itertools.count().__next__\ndef skew(w):\n    return np.zeros((3, 3)) + tick()",
    "ACC = np.zeros(1)\ndef skew(w):\n    np.add(ACC, 1, ACC)\n    return np.zeros((3, 3))",
    "def _c():\n    n = 0\n    while True:\n        yield n\n        n += 1\nGEN = _c()\ndef skew(w):\n    for n in GEN:\n        break\n    return np.zeros((3, 3)) + n",
    "class _Skew:\n    log = []\n    def __call__(self, w):\n        self.log.append(1)\n        return np.zeros((3, 3))\nskew = _Skew()",
    "def skew(w):\n    first = np.geterr()['under'] == 'ignore'\n    np.seterr(under='warn')\n    return np.zeros((3, 3)) + first",
    "from numpy.random import rand\ndef skew(w):\n    return np.zeros((3, 3)) + (rand() < 0.5)",
    "import functools\n_store = functools.lru_cache(maxsize=None)(lambda key: [])\ndef skew(w):\n    _store(0).append(1)\n    return np.zeros((3, 3))",
    "import os\ndef skew(w):\n    os.environ.setdefault('N', '0')\n    os.environ.update(N=str(int(os.environ['N']) + 1))\n    return np.zeros((3, 3))",
]


@pytest.mark.parametrize("answer", STATE_KEEPERS)
def test_where_the_students_functions_may_keep_state_the_cells_that_call_them_run(answer):
    """The red team's first find: a list as a default argument grows with every call, so the
    check and try cells' calls change what the graded calls return. Every cell runs, however the
    state is kept."""
    nb = solved("01_rigid_motion")
    nb.cells[answer_index(nb, "skew")].source = answer
    left_out = needed.not_needed(nb, EXERCISES["01_rigid_motion"])
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and "skew" in needed._Analysis.of(cell.source, trusted=True).uses:
            assert i not in left_out, cell.source[:60]
    # and the rest too: code that keeps state could as well read what a figure leaves behind
    assert left_out == frozenset()


def test_a_throwaway_underscore_is_not_history():
    nb = with_cell(solved("01_rigid_motion"), 4,
                   "def _f():\n    for _ in range(2):\n        pass\n    a, _ = 1, 2\n    return [0 for _ in 'ab']")
    assert needed.not_needed(nb, EXERCISES["01_rigid_motion"])


def test_a_parser_that_fails_under_threads_makes_every_cell_run(monkeypatch):
    """CPython 3.11's parser can raise SystemError when another thread parses at the same moment
    (a Dask worker grades in threads): a cell that cannot be read is one that may use anything."""
    import ast

    nb = with_cell(solved("01_rigid_motion"), 4, "print('mine')")
    real = ast.parse
    monkeypatch.setattr(needed.ast, "parse", lambda source, *a, **k: (_ for _ in ()).throw(
        SystemError("AST constructor recursion depth mismatch")) if "mine" in source else real(source, *a, **k))
    assert needed.not_needed(nb, EXERCISES["01_rigid_motion"]) == frozenset()


def test_a_cell_whose_source_is_not_text_runs_every_cell():
    nb = solved("01_rigid_motion")
    last = max(i for i, c in enumerate(nb.cells) if c.cell_type == "code")
    nb.cells[last].source = ["print(1)\n"]  # not what nbformat makes of a file: nothing is guessed
    assert needed.not_needed(nb, EXERCISES["01_rigid_motion"]) == frozenset()


def test_a_notebook_without_its_released_version_runs_every_cell(monkeypatch, tmp_path):
    monkeypatch.setattr(needed, "NOTEBOOKS_DIR", tmp_path)
    needed._released.cache_clear()
    try:
        assert needed.not_needed(solved("01_rigid_motion"), EXERCISES["01_rigid_motion"]) == frozenset()
    finally:
        needed._released.cache_clear()


@pytest.mark.kernel
def test_a_function_whose_default_list_grows_scores_alike_either_way(tmp_path):
    """Real kernels, the red team's notebook: propagate_velocities appends to a default list, so
    the check and try cells that call it change what the graded calls return; they are run."""
    nb = solved("02_velocity_propagation")
    k = answer_index(nb, "propagate_velocities")
    nb.cells[k].source = A1_ANSWER
    every, some = graded_both_ways(nb, "02_velocity_propagation", tmp_path)
    assert alike(every, some)
    assert some.score < some.max_score  # the bug costs points, the same either way


#: The second red team's: each graded function of 01 right for its first five calls only, counting
#: them where no reading of the code would look (an alias, a class attribute, a bound method, an
#: item of a global).
COUNTED = {
    "skew": "CALLS = []\ndef skew(*args):\n    c = CALLS\n    c.append(1)\n    return _ok(*args) if len(c) <= 5 else -_ok(*args)",
    "unskew": "class _U:\n    log = []\n    def __call__(self, *args):\n        self.log.append(1)\n"
              "        return _ok(*args) if len(self.log) <= 5 else -_ok(*args)\nunskew = _U()",
    "point_velocity": "import itertools\ntick = itertools.count().__next__\n"
                      "def point_velocity(*args):\n    return _ok(*args) if tick() < 5 else -_ok(*args)",
    "point_velocity_in_base": "BOX = [[]]\ndef point_velocity_in_base(*args):\n    BOX[0].append(1)\n"
                              "    return _ok(*args) if len(BOX[0]) <= 5 else -_ok(*args)",
}


@pytest.mark.kernel
def test_functions_that_count_their_calls_unseen_score_alike_either_way(tmp_path):
    """Real kernels: every call into the student's code happens as in a run of every cell, so
    the counting answers lose the same marks either way."""
    nb = solved("01_rigid_motion")
    for task, wrapper in COUNTED.items():
        k = answer_index(nb, task)
        nb.cells[k].source += f"\n\n_ok_{task} = {task}\n" + wrapper.replace("_ok(", f"_ok_{task}(") + "\n"
    every, some = graded_both_ways(nb, "01_rigid_motion", tmp_path)
    assert alike(every, some)
    assert all(t.passed < t.total for t in some.tasks), [(t.name, t.passed, t.total) for t in some.tasks]
    assert some.run.cells_not_needed == [] and every.run.cells_not_needed == []


A1_ANSWER = """def propagate_velocities(dh, joint_types, q, qd, omegas=[], vs=[]):
    dh = np.asarray(dh, dtype=float).reshape(-1, 4)
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    omega, v = np.zeros(3), np.zeros(3)
    for (alpha, a, d, theta), kind, qi, qdi in zip(dh, joint_types, q, qd):
        if kind == "R":
            theta = theta + qi
        else:
            d = d + qi
        T = dh_transform(alpha, a, d, theta)
        R, p = T[:3, :3], T[:3, 3]
        z = np.array([0.0, 0.0, 1.0])
        v = R.T @ (v + np.cross(omega, p))
        omega = R.T @ omega
        if kind == "R":
            omega = omega + qdi * z
        else:
            v = v + qdi * z
        omegas.append(omega)
        vs.append(v)
    return np.array(omegas), np.array(vs)
"""


@pytest.mark.kernel
def test_a_graded_run_scores_alike_with_and_without_the_left_out_cells(tmp_path):
    """Real kernels: a solved notebook whose answer calls a function a try cell defines scores
    the same either way; the result names the cells left out, and the try cell is not one."""
    nb = with_tool_point(solved("04_jacobian_frames"))
    every, some = graded_both_ways(nb, "04_jacobian_frames", tmp_path)
    assert some.score == some.max_score, [(t.name, t.feedback) for t in some.tasks if t.passed < t.total]
    assert alike(every, some)
    assert every.run.cells_not_needed == []
    left_out = some.run.cells_not_needed
    assert left_out and index_of(nb, "# Compare your tool_jacobian with finite differences") not in left_out
    assert some.run.cells_run == every.run.cells_run - len(left_out)


def test_the_checks_cell_as_another_machine_writes_it_is_still_the_handed_out_one():
    """``jgrade release`` computes the public data where it runs, so the checks cell a student
    has may differ from the committed one in the last digits: it is still left out. Changed code,
    data changed beyond the last digits, or data that is not JSON make it the student's."""
    nb = solved("01_rigid_motion")
    k = next(i for i, c in enumerate(nb.cells) if cells.role(c) == "checks")
    source = nb.cells[k].source
    line = next(line for line in source.splitlines() if line.startswith(cells._DATA_LINE))
    data = json.loads(json.loads(line[len(cells._DATA_LINE):-1]))
    number = next(v for v in data["skew"]["cases"][0]["expected"]["data"] if v)

    def with_data(changed) -> str:
        return source.replace(line, cells._DATA_LINE + json.dumps(json.dumps(changed)) + ")")

    def nudged(factor):
        changed = copy.deepcopy(data)
        values = changed["skew"]["cases"][0]["expected"]["data"]
        values[values.index(number)] = number * factor
        return changed

    for other, kept in ((with_data(nudged(1 + 1e-15)), False), (with_data(nudged(1.001)), True),
                        (source.replace("check = _checks_.check", "check = _checks_.check\nprint(1)"), True),
                        (source.replace(line, cells._DATA_LINE + '"not json")'), True),
                        (source.replace(line, cells._DATA_LINE + json.dumps("[" * 100000 + "]" * 100000) + ")"), True)):
        nb.cells[k].source = other
        assert (k not in needed.not_needed(nb, EXERCISES["01_rigid_motion"])) == kept


def test_common_words_that_are_also_modules_do_not_make_every_cell_run():
    """``np.trace(R)`` and a variable named ``code`` are the student's own; the modules of those
    names are caught where they are imported (above)."""
    for source in ("def f(R):\n    return np.trace(R)", "code = 3\ntypes = 'RP'", "t = sp.Matrix([[1]]).trace()"):
        assert not needed._Analysis.of(source, trusted=False).dynamic, source
