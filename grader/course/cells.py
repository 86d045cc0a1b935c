"""The roles of a course notebook's cells, the refresh that fills its given and check cells, and
the scaffold that adds the answer and check cells of a task the notebook does not have yet."""

from __future__ import annotations

import ast
import builtins
import inspect
import json
import math
import re
import textwrap
import time
from pathlib import Path

import nbformat

from exercises.catalog import EXERCISES
from exercises.checks import known_wrong_data
from exercises.wire import encode, source as wire_source
from exercises.spec import Exercise, Task

from grader.layout import EXERCISES_DIR, NOTEBOOKS_DIR


def role(cell) -> str | None:
    return cell.get("metadata", {}).get("jacobian", {}).get("role")


def function_of(cell) -> str | None:
    return cell.get("metadata", {}).get("jacobian", {}).get("function")


def exercise_name(nb) -> str | None:
    return nb.get("metadata", {}).get("jacobian", {}).get("exercise")


def given_source() -> str:
    return (EXERCISES_DIR / "given.py").read_text(encoding="utf-8").rstrip() + "\n"


def public_data(exercise: Exercise) -> dict:
    """The public cases of every task: arguments, expected values from the reference, and the
    values of the known-wrong answers that differ from the expected one (for hints)."""
    data = {}
    for task in exercise.tasks:
        cases = []
        for case in task.public():
            expected = task.expected(case)
            mistakes = [_mistake_data(m.name, m.hint, value) for m, value in task.known_wrong(case, expected)]
            cases.append({"label": case.label, "args": encode(list(case.args)), "kwargs": encode(dict(case.kwargs)),
                          "expected": encode(expected), "mistakes": mistakes})
        data[task.name] = {"compare": task.compare, "options": dict(task.compare_options), "cases": cases}
    return data


def _mistake_data(name: str, hint: str, value) -> dict:
    """A known mistake of a public case as the checks cell holds it: ``set`` names the kind of set
    its value is (``checks.VALUE_SETS``; ``None``: one value), ``value`` is what the wire carries."""
    form, plain = known_wrong_data(value)
    return {"name": name, "hint": hint, "set": form, "value": encode(plain)}


def public_checks_source() -> str:
    """The code of the public checks as a checks cell runs it, in one namespace: the modules of
    ``exercises/checks/`` that ``exercises/public_checks.py`` needs (those defining a name it uses,
    and the siblings they import), each after the siblings it imports and without those imports
    (the namespace holds their names already), then ``public_checks.py`` itself. The package's
    ``__init__`` (it only re-exports) and a module none of whose names the public checks reach
    are left out. Two included modules that define one name are an error, as is a sibling import
    the bundle cannot take out (one inside a function)."""
    public = (EXERCISES_DIR / "public_checks.py").read_text(encoding="utf-8")
    texts = {p.stem: p.read_text(encoding="utf-8") for p in sorted((EXERCISES_DIR / "checks").glob("*.py"))
             if p.stem != "__init__"}
    trees = {name: _parse(text) for name, text in texts.items()}
    defined = {name: _defined_names(tree) for name, tree in trees.items()}
    siblings = {name: _sibling_imports(name, tree) for name, tree in trees.items()}
    wanted = {n.id for n in ast.walk(_parse(public)) if isinstance(n, ast.Name)} - set(dir(builtins))
    order: list[str] = []

    def add(name: str, path: tuple[str, ...] = ()) -> None:
        if name in path:
            raise ValueError(f"exercises/checks/{name}.py: imports itself through {' -> '.join(path)}")
        if name not in order:
            for sibling in sorted(siblings[name]):
                add(sibling, (*path, name))
            order.append(name)

    for name in sorted(texts):
        if defined[name] & wanted:
            add(name)
    seen: dict[str, str] = {}
    for name in order:
        for n in defined[name]:
            if seen.setdefault(n, name) != name:
                raise ValueError(f"exercises/checks/{name}.py: {n} is defined in {seen[n]}.py too, and the bundle is "
                                 "one namespace")
    parts = [_without_sibling_imports(texts[name], trees[name]) for name in order]
    return "\n".join([*parts, public])


def _parse(text: str, tries: int = 20) -> ast.Module:
    """``ast.parse(text)``, tried again when CPython 3.11 fails with "AST constructor recursion
    depth mismatch": it keeps that depth per interpreter, not per thread, so another thread
    building an AST at the same moment (SymPy parsing in a grading's planning thread, say) makes
    a correct parse fail; the source is ours and parses, so a retry is enough."""
    for attempt in range(tries):
        try:
            return ast.parse(text)
        except SystemError:
            if attempt == tries - 1:
                raise
            time.sleep(0.01 * (attempt + 1))
    raise AssertionError("unreachable")


def _defined_names(tree: ast.Module) -> set[str]:
    """The names a module defines at its top level (not those it imports)."""
    out = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
            for target in node.targets if isinstance(node, ast.Assign) else [node.target]:
                out |= {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}
    return out


def _sibling_imports(name: str, tree: ast.Module) -> set[str]:
    """The modules of ``exercises/checks/`` that module ``name`` imports (``from .x import ...``, at its
    top level only: an import inside a function could not be taken out of the bundle)."""
    top = {id(node) for node in tree.body}
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level:
            if id(node) not in top or node.level != 1 or not node.module:
                raise ValueError(f"exercises/checks/{name}.py, line {node.lineno}: only top-level imports "
                                 "'from .sibling import ...' can be bundled")
            out.add(node.module)
    return out


def _without_sibling_imports(text: str, tree: ast.Module) -> str:
    """``text`` without the lines of its top-level ``from .sibling import ...`` statements."""
    drop = {k for node in tree.body if isinstance(node, ast.ImportFrom) and node.level
            for k in range(node.lineno, node.end_lineno + 1)}
    return "\n".join(line for k, line in enumerate(text.split("\n"), start=1) if k not in drop)


def checks_source(exercise: Exercise) -> str:
    machinery = public_checks_source()
    data = json.dumps(public_data(exercise), separators=(",", ":"), allow_nan=False)
    # the machinery decodes its data with the wire module (exercises/wire.py), run as a module of its own
    return (
        "# Public checks (given; do not edit). Defines check(name, func), used after each answer.\n"
        "import json as _json_, types as _types_\n"
        "_checks_ = _types_.ModuleType('jacobian_public_checks')\n"
        "_checks_._wire = _types_.ModuleType('jacobian_wire')\n"
        f"exec(compile({json.dumps(wire_source())}, 'jacobian_wire', 'exec', dont_inherit=True),"
        " _checks_._wire.__dict__)\n"
        f"exec(compile({json.dumps(machinery)}, 'jacobian_public_checks', 'exec'), _checks_.__dict__)\n"
        f"_checks_._PUBLIC = _json_.loads({json.dumps(data)})\n"
        "check = _checks_.check\n"
        "del _json_, _types_\n"
    )


_DATA_LINE = "_checks_._PUBLIC = _json_.loads("


def same_source(a, b) -> bool:
    r"""Whether two cells hold the same code. For the checks cells, the public data is the
    reference's values as one machine's NumPy computes them: another machine's may differ in the
    last digits, be 1e-16 where this one's is 0, or (for a known-wrong value built from a singular
    vector) have the opposite sign; so the data is compared to 9 digits (1e-12 near zero), and a
    known-wrong value also against its negative.

    Examples
    --------
    >>> import nbformat
    >>> def checks(x): return nbformat.v4.new_code_cell(
    ...     "check = 1\n" + _DATA_LINE + json.dumps(json.dumps({"v": [x]})) + ")\n", metadata={"jacobian": {"role": "checks"}})
    >>> same_source(checks(0.1 + 0.2), checks(0.3)), same_source(checks(3e-34), checks(0.0)), same_source(checks(0.3), checks(0.30001))
    (True, True, False)
    """
    if a.source == b.source:
        return True
    if role(a) != "checks" or role(b) != "checks":
        return False
    return same_checks(a.source, b.source)


def same_checks(source: str, released: str) -> bool:
    """Whether ``source`` is the checks cell ``released`` as another machine's NumPy writes it:
    the same code, character for character, and the same public data but for the last digits
    (see :func:`same_source`). ``source`` may be anything a student sent: data that is not JSON,
    or nested too deeply to compare, is not the same."""
    try:
        (code_a, data_a), (code_b, data_b) = _split_checks(source), _split_checks(released)
        return code_a == code_b and data_a is not None and data_b is not None and _close(data_a, data_b)
    except (ValueError, TypeError, RecursionError, MemoryError):
        return False


def _split_checks(source: str) -> tuple[str, object]:
    """A checks cell's code without its data line, and its data (``None`` when it has none)."""
    code, data = [], None
    for line in _python_lines(source):
        if line.startswith(_DATA_LINE) and line.endswith(")"):
            data = json.loads(json.loads(line[len(_DATA_LINE):-1]))
        else:
            code.append(line)
    return "\n".join(code), data


def _python_lines(source: str) -> list[str]:
    r"""``source``'s lines as Python reads them: split at ``\n``, ``\r\n`` and ``\r`` only, not at
    the other breaks ``str.splitlines`` knows (``\x0c``, ``\x1c``, ``\u2028``, ...), which Python
    reads as characters of the line.

    Examples
    --------
    >>> _python_lines("a\r\nb\x1cc\n"), "a\r\nb\x1cc\n".splitlines()
    (['a', 'b\x1cc'], ['a', 'b', 'c'])
    """
    lines = re.split(r"\r\n|\r|\n", source)
    return lines[:-1] if lines and lines[-1] == "" else lines


def _close(a, b, mistake: bool = False) -> bool:
    """``a`` and ``b`` (JSON) alike but for the last digits of their numbers; a known-wrong
    value (``mistake``: under a ``mistakes`` entry's ``value``) also when it is the other negated."""
    if mistake:
        return _close(a, b) or _close(a, _negated(b))
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return False
        if "mistakes" in a and isinstance(a["mistakes"], list) and isinstance(b["mistakes"], list):
            rest = all(_close(a[k], b[k]) for k in a if k != "mistakes")
            return rest and len(a["mistakes"]) == len(b["mistakes"]) and all(
                isinstance(x, dict) and isinstance(y, dict) and x.keys() == y.keys()
                and all(_close(x[k], y[k], mistake=k == "value") for k in x)
                for x, y in zip(a["mistakes"], b["mistakes"]))
        return all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    return a == b and type(a) is type(b)


def _negated(x):
    """A wire-encoded value with every number of its data negated (its shapes left alone)."""
    if isinstance(x, bool):
        return x
    if isinstance(x, (int, float)):
        return -x
    if isinstance(x, list):
        return [_negated(v) for v in x]
    if isinstance(x, dict):
        return {k: _negated(v) if k in ("data", "items") else v for k, v in x.items()}
    return x


def refresh(nb, exercise: Exercise):
    """Fill the given and checks cells, set each check cell's points, clear every output."""
    checks = checks_source(exercise)
    for cell in nb.cells:
        r = role(cell)
        if r == "given":
            cell.source = given_source()
        elif r == "checks":
            cell.source = checks
        elif r == "check":
            name = function_of(cell)
            cell.metadata.setdefault("nbgrader", {})["points"] = exercise.task(name).points
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    nb.metadata.setdefault("jacobian", {})["exercise"] = exercise.name
    return nb


def answer_source(task: Task) -> str:
    """A new answer cell for ``task``: its reference's signature (without type annotations), its
    reference's docstring, and ``raise NotImplementedError``.

    Examples
    --------
    >>> from exercises.catalog import EXERCISES
    >>> print(answer_source(EXERCISES["06_singularities"].task("is_singular")).splitlines()[1])
    def is_singular(J, tol=1e-09):
    """
    plain = inspect.signature(task.reference)
    plain = plain.replace(parameters=[p.replace(annotation=inspect.Parameter.empty) for p in plain.parameters.values()],
                          return_annotation=inspect.Signature.empty)
    doc = (inspect.getdoc(task.reference) or "").replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    body = textwrap.indent(f'"""{doc}\n"""', "    ") if doc else ""
    return f"# YOUR ANSWER: {task.name}\ndef {task.name}{plain}:\n{body}\n    raise NotImplementedError"


def check_source(task: Task) -> str:
    """A check cell's source: the public check of ``task`` on the function the student wrote."""
    return f'check("{task.name}", {task.name})'


def answer_cell(task: Task):
    """A new answer cell for ``task``, with the metadata every answer cell carries."""
    return nbformat.v4.new_code_cell(answer_source(task), id=f"answer-{task.name}"[:64], metadata={
        "jacobian": {"function": task.name, "role": "answer"},
        "nbgrader": {"grade": False, "grade_id": f"answer_{task.name}", "locked": False, "schema_version": 3,
                     "solution": True},
    })


def check_cell(task: Task):
    """A new check cell for ``task``, with the metadata every check cell carries."""
    return nbformat.v4.new_code_cell(check_source(task), id=f"check-{task.name}"[:64], metadata={
        "jacobian": {"function": task.name, "role": "check"},
        "nbgrader": {"grade": True, "grade_id": task.name, "locked": True, "points": task.points,
                     "schema_version": 3, "solution": False},
    })


def scaffold(nb, exercise: Exercise) -> list[str]:
    """Add the cells of every task of ``exercise`` that ``nb`` lacks; return the tasks' names.

    A task with neither an answer cell nor a check cell gets both at the end of the notebook
    (answer, then check), in the order the tasks are declared; move them to where the notebook
    teaches the function. A task with only one of the two gets the other next to it: the check
    right after its answer, the answer right before its check. Cells the notebook has are left
    as they are.
    """
    added = []
    for task in exercise.tasks:
        answers = [k for k, c in enumerate(nb.cells) if role(c) == "answer" and function_of(c) == task.name]
        checks = [k for k, c in enumerate(nb.cells) if role(c) == "check" and function_of(c) == task.name]
        if answers and checks:
            continue
        if answers:
            nb.cells.insert(answers[0] + 1, check_cell(task))
        elif checks:
            nb.cells.insert(checks[0], answer_cell(task))
        else:
            nb.cells.extend([answer_cell(task), check_cell(task)])
        added.append(task.name)
    return added


def course_notebooks(source: Path = NOTEBOOKS_DIR) -> list[tuple[Path, Exercise]]:
    """The course's notebooks in ``source``, paired with their exercises, in course order."""
    found = []
    for name, exercise in EXERCISES.items():
        path = source / f"{name}.ipynb"
        if not path.exists():
            raise FileNotFoundError(f"{path}: the notebook for {name} is missing")
        found.append((path, exercise))
    return found


def read(path: Path):
    return nbformat.read(str(path), as_version=4)


def write(nb, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, str(path))
