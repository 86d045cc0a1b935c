"""The six notebooks as students receive them, and as solved by the reference."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from exercises.catalog import EXERCISES
from grader.course import cells, solve

from nbrun import errors_of, execute, text_of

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
    """`make notebooks` must have been run: the committed given and checks cells are what a release writes."""
    for path, exercise in cells.course_notebooks():
        committed = cells.read(path)
        fresh = cells.refresh(cells.read(path), exercise)
        for a, b in zip(committed.cells, fresh.cells):
            assert a.source == b.source, f"{path.name}: {cells.role(a)} cell is stale; run `make notebooks`"


@pytest.mark.kernel
def test_released_notebooks_run_to_the_end_and_every_check_says_not_implemented(executed_released):
    assert sorted(executed_released) == sorted(EXERCISES)
    for name, nb in executed_released.items():
        failed = [f"cell {k} (check): PublicCheckFailed: {cells.function_of(c)}: not implemented yet (it raises "
                  "NotImplementedError)" for k, c in enumerate(nb.cells) if cells.role(c) == "check"]
        assert errors_of(nb) == failed, name  # every check fails, nothing else does
        for cell in nb.cells:
            if cells.role(cell) == "check":
                assert "not implemented yet" in text_of(cell), (name, cells.function_of(cell), text_of(cell))


@pytest.mark.kernel
def test_solved_notebooks_pass_every_public_check(executed_solved):
    assert sorted(executed_solved) == sorted(EXERCISES)
    for name, nb in executed_solved.items():
        assert errors_of(nb) == [], name
        for cell in nb.cells:
            if cells.role(cell) == "check":
                out = text_of(cell)
                assert out.startswith("✓"), (name, cells.function_of(cell), out)


def test_solution_cells_are_the_reference_source():
    import inspect

    import reference

    for name in ("skew", "basic_jacobian", "singular_conditions", "E_rotation"):
        src = solve.solution_source(name, set(solve.GIVEN) | {name})
        assert inspect.getsource(getattr(reference, name)) in src


@pytest.mark.kernel
def test_a_known_mistake_is_named_by_the_public_check(bundle, tmp_path):
    nb = cells.read(bundle / "01_rigid_motion.ipynb")
    for cell in nb.cells:
        if cells.role(cell) == "answer" and cells.function_of(cell) == "skew":
            cell.source = ("def skew(w):\n    w1, w2, w3 = w\n"
                           "    return np.array([[0, w3, -w2], [-w3, 0, w1], [w2, -w1, 0.0]])\n")
    path = tmp_path / "01_rigid_motion.ipynb"
    nbformat.write(nb, str(path))
    ran = execute(path)
    out = [text_of(c) for c in ran.cells if cells.role(c) == "check" and cells.function_of(c) == "skew"][0]
    assert out.startswith("✗ skew: case 1")
    assert "skew transposed" in out
    assert "expected:" in out and "got:" in out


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


@pytest.mark.kernel
def test_released_notebooks_render_to_html_with_their_figures(executed_released):
    from nbconvert import HTMLExporter

    for name, nb in executed_released.items():
        html, _ = HTMLExporter().from_notebook_node(nb)
        figures = sum(1 for c in nb.cells if cells.role(c) == "figure")
        assert figures >= 2, name
        assert html.count("data:image/png;base64") >= figures, name


@pytest.mark.kernel
def test_a_solved_notebook_never_asks_for_an_answer_it_has(executed_solved):
    prompt = re.compile(r"(?i)\b(write|paste)\b[^\n]*\b(below|above|first|then run)\b|not ready yet|not implemented yet")
    for name, nb in executed_solved.items():
        for k, cell in enumerate(nb.cells):
            if cell.cell_type == "code":
                out = text_of(cell)
                assert not prompt.search(out), f"{name}: cell {k} ({cells.role(cell)}) printed {out[:300]!r}"
