"""What the notebooks say and in what order their cells come: the text a student reads must hold
up when the notebook runs, and must not point at anything the student bundle lacks."""

from __future__ import annotations

import ast
import re

import nbformat

from exercises.catalog import EXERCISES
from grader.course import cells


GRADED = {task.name for exercise in EXERCISES.values() for task in exercise.tasks}

#: A file name as text mentions it: `robot.json`, exercises/given.py, data.csv ...
FILE_NAME = re.compile(
    r"(?<![\w/.-])((?:[\w-]+/)*[\w-][\w.-]*\.(?:json|py|csv|txt|npy|npz|yaml|yml|urdf|mat|ipynb|md|pkl|h5))\b"
)


def _notebooks():
    return [(path, cells.read(path)) for path, _ in cells.course_notebooks()]


def _calls(source: str) -> set[str]:
    """The plain names called anywhere in a code cell (``f(...)``, not ``obj.f(...)``)."""
    tree = ast.parse(source)
    return {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}


def _defines(source: str) -> set[str]:
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return set()
    return {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}


def test_every_try_cell_comes_after_the_answers_it_calls():
    """Run top to bottom, a finished notebook never prints "write X below" from a try cell."""
    for path, nb in _notebooks():
        defined_at: dict[str, int] = {}
        for k, cell in enumerate(nb.cells):
            if cell.cell_type != "code":
                continue
            if cells.role(cell) == "try":
                for name in sorted(_calls(cell.source) & GRADED):
                    assert name in defined_at, (
                        f"{path.name}: cell {k} (try) calls {name}, whose answer cell comes later (or nowhere)"
                    )
            if cells.role(cell) == "answer" or cells.role(cell) == "try":
                for name in _defines(cell.source) & GRADED:
                    defined_at.setdefault(name, k)


def test_figure_cells_never_call_a_student_function():
    for path, nb in _notebooks():
        for k, cell in enumerate(nb.cells):
            if cells.role(cell) == "figure":
                called = _calls(cell.source) & GRADED
                assert not called, f"{path.name}: figure cell {k} calls {sorted(called)}"
                assert cell.metadata["nbgrader"]["grade_id"].startswith("figure_"), (path.name, k)


def test_each_first_cell_says_what_the_checks_check_and_what_they_do_not():
    for path, nb in _notebooks():
        first = nb.cells[0]
        assert first.cell_type == "markdown", path.name
        text = " ".join(first.source.split()).lower()
        assert "check cell" in text and "public cases" in text, path.name
        assert "hidden cases" in text and "grader" in text, path.name


def test_the_text_mentions_no_file_the_student_bundle_lacks(bundle):
    """The bundle is self-contained: every file name its notebooks and README mention is in it."""
    have = {p.relative_to(bundle).as_posix() for p in bundle.rglob("*") if p.is_file()}
    names = {p.rsplit("/", 1)[-1] for p in have}
    for p in sorted(bundle.rglob("*")):
        if p.suffix == ".ipynb":
            nb = nbformat.read(str(p), as_version=4)
            # the checks cell is machinery shipped as source; everything a student reads is checked
            texts = [(f"cell {k}", c.source) for k, c in enumerate(nb.cells) if cells.role(c) != "checks"]
        elif p.suffix == ".md":
            texts = [("text", p.read_text(encoding="utf-8"))]
        else:
            continue
        for where, text in texts:
            for mentioned in FILE_NAME.findall(text):
                assert mentioned in have or mentioned in names, (
                    f"{p.name} ({where}) mentions {mentioned!r}, which the bundle does not have"
                )


def test_the_file_name_scan_sees_the_names_students_met():
    found = FILE_NAME.findall("In the SCARA robot of the course (`scara.json`) and robots/puma-560.json, "
                              "see exercises/given.py or data.csv; not np.linalg.svd, e.g. or 1.5e-3.")
    assert found == ["scara.json", "robots/puma-560.json", "exercises/given.py", "data.csv"]


def test_the_text_names_no_robot_file_of_the_course(bundle):
    """The course's robot files (exercises/robots/) are not in the bundle, so the text describes its
    robots in place (a table in the text, built in a cell) instead of naming a file."""
    stems = [p.stem for p in (cells.EXERCISES_DIR / "robots").glob("*.json")]
    assert stems
    for p in sorted(bundle.glob("*.ipynb")):
        nb = nbformat.read(str(p), as_version=4)
        text = "\n".join(c.source for c in nb.cells if cells.role(c) != "checks")
        assert "robot file" not in text.lower(), p.name
        for stem in stems:
            assert f"`{stem}`" not in text and f"{stem}.json" not in text, (p.name, stem)


#: Calls that change what later code sees (the whole process's settings, or a file a student's
#: code could read): a handed-out cell makes them only inside a ``with`` that restores them.
STATEFUL = {"seed", "simplefilter", "filterwarnings", "init_printing", "use", "rc", "setrecursionlimit", "chdir",
            "putenv", "setattr", "delattr", "set_printoptions", "seterr", "seterrcall", "setlocale",
            "switch_backend", "ion", "ioff", "register", "settrace", "setprofile",
            "open", "savefig", "save", "savez", "savetxt", "tofile", "write_text", "write_bytes", "dump", "mkdir"}


def test_figure_try_and_check_cells_leave_no_state_behind():
    """Every cell runs before the grader's calls (AUTHORING.md): a handed-out cell that changed a
    setting or a shared random generator would have the student's functions graded under it."""
    for path, nb in _notebooks():
        for cell in nb.cells:
            if cell.cell_type != "code" or cells.role(cell) not in {"figure", "try", "checks", "check"}:
                continue
            tree = ast.parse("\n".join(line for line in cell.source.splitlines()
                                       if not line.lstrip().startswith(("%", "!"))))
            restored = {id(n) for w in ast.walk(tree) if isinstance(w, ast.With) for n in ast.walk(w)}
            for node in ast.walk(tree):
                assert not isinstance(node, (ast.Global, ast.Nonlocal)), (path.name, cell.source[:60])
                if isinstance(node, ast.Call) and id(node) not in restored:
                    called = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
                    assert called not in STATEFUL, (path.name, ast.unparse(node))
                    if isinstance(node.func, ast.Attribute) and "random" in ast.unparse(node.func).split("."):
                        assert called == "default_rng", (path.name, ast.unparse(node))  # a generator of its own
