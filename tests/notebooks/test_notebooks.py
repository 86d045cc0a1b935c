"""The six notebooks as students receive them, and as solved by the reference (without a kernel)."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat

from exercises.catalog import EXERCISES
from grader.course import cells, solve

REPO = Path(__file__).resolve().parents[2]


def test_every_exercise_has_its_notebook_with_one_answer_and_one_check_per_task():
    for path, exercise in cells.course_notebooks():
        nb = cells.read(path)
        assert cells.exercise_name(nb) == exercise.name
        answers = [cells.function_of(c) for c in nb.cells if cells.role(c) == "answer"]
        checks = [cells.function_of(c) for c in nb.cells if cells.role(c) == "check"]
        names = [t.name for t in exercise.tasks]
        assert answers == names, path.name
        assert checks == names, path.name
        for c in nb.cells:
            meta = c.metadata.get("nbgrader")
            if cells.role(c) == "check":
                assert meta["grade"] is True and meta["grade_id"] == cells.function_of(c)
                assert meta["schema_version"] == 3
            if cells.role(c) == "answer":
                assert meta["solution"] is True and "raise NotImplementedError" in c.source
            if cells.role(c) in ("setup", "given", "checks", "figure"):
                assert meta["locked"] is True
        ids = [c.metadata["nbgrader"]["grade_id"] for c in nb.cells if "nbgrader" in c.metadata]
        assert len(ids) == len(set(ids)), f"{path.name}: duplicate grade_id"


def test_committed_notebooks_are_current_with_the_given_helpers_and_public_data(tmp_path):
    """`make notebooks` must have been run: the committed given and checks cells are what a release writes
    (the public data's floats as this machine's NumPy computes them, to 12 digits)."""
    for path, exercise in cells.course_notebooks():
        committed = cells.read(path)
        fresh = cells.refresh(cells.read(path), exercise)
        for a, b in zip(committed.cells, fresh.cells):
            assert cells.same_source(a, b), f"{path.name}: {cells.role(a)} cell is stale; run `make notebooks`"


def test_solution_cells_are_the_reference_source():
    import inspect

    import reference

    for name in ("skew", "basic_jacobian", "singular_conditions", "E_rotation"):
        src = solve.solution_source(name, set(solve.GIVEN) | {name})
        assert inspect.getsource(getattr(reference, name)) in src


def test_bundle_reveals_no_reference_source_and_no_hidden_data(bundle):
    files = [p for p in bundle.rglob("*") if p.is_file()]
    assert sorted(p.name for p in files) == sorted([f"{n}.ipynb" for n in EXERCISES] + ["README.md"])
    ref_lines = set()
    for src in (REPO / "reference").glob("*.py"):
        for line in src.read_text().splitlines():
            s = line.strip()
            is_code = any(token in s for token in (" = ", "return ", "np.", "raise "))
            if len(s) > 30 and is_code and not s.startswith(("#", '"', "'", ">>>", "...")) and "import" not in s:
                ref_lines.add(s)
    for p in files:
        text = p.read_text()
        assert not re.search(r"\b(from|import) (reference|grader|exercises)\b", text), p.name
        assert "secret" not in text.lower(), p.name
        if p.suffix == ".ipynb":
            nb = nbformat.reads(text, as_version=4)
            code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
            leaked = sorted(line for line in ref_lines if line in code)
            assert leaked == [], f"{p.name} holds reference code: {leaked[:3]}"


# Running the notebooks: tests/notebooks/test_nbgrader_course.py (nbgrader runs each once there).


def test_the_checks_bundle_is_built_even_while_another_thread_parses(monkeypatch):
    """CPython 3.11 keeps the AST constructor's depth per interpreter: a parse in another thread at
    the same moment fails a correct one with SystemError (seen in CI, a batch's fixture releasing
    the notebooks). The bundle's parse tries again."""
    import ast

    real, failures = ast.parse, []

    def flaky(text, *args, **kwargs):
        if len(failures) < 3:
            failures.append(1)
            raise SystemError("AST constructor recursion depth mismatch (before=171, after=222)")
        return real(text, *args, **kwargs)

    expected = cells.public_checks_source()
    monkeypatch.setattr(ast, "parse", flaky)
    assert cells.public_checks_source() == expected and len(failures) == 3
