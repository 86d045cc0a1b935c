"""Right answers written in several styles, as different students would write them.

``samples/answer_styles/<notebook>.py`` holds, for every task of that notebook, at least four right
answers that do not share the reference's approach or each other's: a loop where the reference
is vectorised, a skew matrix where it uses ``np.cross``, SymPy's own method where it loops, and
so on. Each is a top-level function named ``<task>__<style>`` (``skew__by_cross``), written as a
student's answer cell: it may use ``np`` and ``sp`` (the notebook's setup cell), the given
helpers (``dh_transform``, ``fk_all``) and the notebook's other graded functions by their names.

They serve the demo's and the benchmark's synthetic students, and the tests that an honest
style passes the checks and is not taken for a copy. The files are read, never imported: a
style's source is its ``def`` with the function renamed to the task.
"""

from __future__ import annotations

import ast
from pathlib import Path

from grader.layout import SAMPLES_DIR

FOLDER = SAMPLES_DIR / "answer_styles"


def answer_styles(folder: Path = FOLDER) -> dict[str, dict[str, dict[str, str]]]:
    """``{notebook: {task: {style: source}}}`` from the files in ``folder``, in file order.

    Examples
    --------
    >>> styles = answer_styles()
    >>> source = styles["01_rigid_motion"]["skew"]["by_cross"]
    >>> source.splitlines()[0]
    'def skew(w):'
    """
    found: dict[str, dict[str, dict[str, str]]] = {}
    for path in sorted(Path(folder).glob("[0-9][0-9]_*.py")):
        text = path.read_text(encoding="utf-8")
        lines = text.splitlines(keepends=True)
        tasks: dict[str, dict[str, str]] = {}
        for node in ast.parse(text, filename=str(path)).body:
            if not isinstance(node, ast.FunctionDef) or "__" not in node.name.strip("_"):
                continue
            task, _, style = node.name.partition("__")
            first = (node.decorator_list[0].lineno if node.decorator_list else node.lineno) - 1
            source = "".join(lines[first:node.end_lineno])
            tasks.setdefault(task, {})[style] = source.replace(f"def {node.name}(", f"def {task}(", 1)
        found[path.stem] = tasks
    return found


def answer_cell(stub: str, style: str) -> str:
    r'''An answer cell as a student leaves it: the released ``stub`` (its comment, signature and
    docstring) with ``raise NotImplementedError`` replaced by the body of ``style``.

    Examples
    --------
    >>> stub = 'def f(x):\n    """Twice x."""\n    raise NotImplementedError'
    >>> print(answer_cell(stub, "def f(x):\n    y = 2 * x\n    return y\n"))
    def f(x):
        """Twice x."""
        y = 2 * x
        return y
    '''
    node = ast.parse(style).body[0]
    body = style.splitlines()[node.body[0].lineno - 1:]
    kept = [line for line in stub.rstrip().splitlines() if line.strip() != "raise NotImplementedError"]
    return "\n".join(kept + body).rstrip() + "\n"


def disguised(source: str, seed: int) -> str:
    r"""``source`` (one function) as a student who copied it would hand it in to hide that: every
    local name renamed (not the parameters: the notebook's stub fixes them), comments and layout
    gone (``ast.unparse``), and neighbouring statements that do not depend on each other swapped
    where ``seed`` says so.

    Examples
    --------
    >>> print(disguised("def f(x):\n    a = x + 1  # one more\n    b = x * 2\n    return a - b\n", seed=1), end="")
    def f(x):
        cnt = x * 2
        data = x + 1
        return data - cnt
    """
    import random

    rng = random.Random(seed)
    tree = ast.parse(source)
    func = tree.body[0]
    params = {a.arg for a in ast.walk(func.args) if isinstance(a, ast.arg)}
    local = {a.arg for a in ast.walk(func) if isinstance(a, ast.arg)} - params
    local |= {n.id for n in ast.walk(func) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    local |= {n.name for n in ast.walk(func) if isinstance(n, (ast.FunctionDef, ast.Lambda)) and n is not func
              and hasattr(n, "name")}
    words = ["val", "tmp", "res", "arr", "vec", "mat", "out", "acc", "cur", "nxt", "lhs", "rhs", "aux", "buf", "elt",
             "idx", "num", "part", "item", "piece", "step", "cols", "rows", "data", "thing", "stuff", "cnt", "prev"]
    rng.shuffle(words)
    fresh = iter(words + [f"{w}{k}" for k in range(2, 50) for w in words])
    names = {name: next(fresh) for name in sorted(local - params)}
    for node in ast.walk(func):
        if isinstance(node, ast.Name) and node.id in names:
            node.id = names[node.id]
        elif isinstance(node, ast.arg) and node.arg in names:
            node.arg = names[node.arg]
        elif isinstance(node, ast.FunctionDef) and node is not func and node.name in names:
            node.name = names[node.name]
    for block in [n.body for n in ast.walk(func) if hasattr(n, "body") and isinstance(n.body, list)]:
        for k in range(len(block) - 1):
            if _independent(block[k], block[k + 1]) and rng.random() < 0.5:
                block[k], block[k + 1] = block[k + 1], block[k]
    return ast.unparse(tree) + "\n"


def _independent(a: ast.stmt, b: ast.stmt) -> bool:
    """Whether two simple statements can run in either order: neither writes a name the other uses."""
    simple = (ast.Assign, ast.AugAssign, ast.AnnAssign)
    if not isinstance(a, simple) or not isinstance(b, simple):
        return False

    def names(s, ctx):
        return {n.id for n in ast.walk(s) if isinstance(n, ast.Name) and isinstance(n.ctx, ctx)}

    def written(s):  # a subscript or attribute assigned changes the object it is taken of
        return names(s, ast.Store) | {n.id for t in getattr(s, "targets", [getattr(s, "target", None)]) if t is not None
                                      for n in ast.walk(t) if isinstance(n, ast.Name)}

    return not (written(a) & (names(b, ast.Load) | written(b)) or written(b) & names(a, ast.Load))


def student_notebook(released, answers: dict[str, str]):
    """A copy of the ``released`` notebook whose answer cells hold ``answers`` (``{task: def}``), each
    written into its stub (:func:`answer_cell`); the other answer cells are left unanswered."""
    import copy

    from grader.course import cells

    nb = copy.deepcopy(released)
    for cell in nb.cells:
        task = cells.function_of(cell)
        if cells.role(cell) == "answer" and task in answers:
            cell.source = answer_cell(cell.source, answers[task])
    return nb
