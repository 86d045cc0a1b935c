"""The roles of a course notebook's cells, and the refresh that fills its given and check cells."""

from __future__ import annotations

import json
from pathlib import Path

import nbformat

from exercises.catalog import EXERCISES
from exercises.encode import encode
from exercises.spec import Exercise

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
            mistakes = [{"name": m.name, "hint": m.hint, "value": encode(value)}
                        for m, value in task.known_wrong(case, expected)]
            cases.append({"label": case.label, "args": encode(list(case.args)), "kwargs": encode(dict(case.kwargs)),
                          "expected": encode(expected), "mistakes": mistakes})
        data[task.name] = {"compare": task.compare, "options": dict(task.compare_options), "cases": cases}
    return data


def checks_source(exercise: Exercise) -> str:
    machinery = (EXERCISES_DIR / "checks.py").read_text(encoding="utf-8") + "\n" + (
        EXERCISES_DIR / "public_checks.py"
    ).read_text(encoding="utf-8")
    data = json.dumps(public_data(exercise), separators=(",", ":"), allow_nan=False)
    return (
        "# Public checks (given; do not edit). Defines check(name, func), used after each answer.\n"
        "import json as _json_, types as _types_\n"
        "_checks_ = _types_.ModuleType('jacobian_public_checks')\n"
        f"exec(compile({json.dumps(machinery)}, 'jacobian_public_checks', 'exec'), _checks_.__dict__)\n"
        f"_checks_._PUBLIC = _json_.loads({json.dumps(data)})\n"
        "check = _checks_.check\n"
        "del _json_, _types_\n"
    )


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
