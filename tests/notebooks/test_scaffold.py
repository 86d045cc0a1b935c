"""`make notebooks` (``release.refresh_in_place``) gives a declared task that a notebook lacks its
answer and check cells, on a copy of the course's notebooks (never on notebooks/ itself).

No kernel: the new answer cell is executed in this process, as a student's kernel would."""

from __future__ import annotations

import contextlib
import copy
import inspect
import io
import shutil
from pathlib import Path

import pytest

from exercises.catalog import EXERCISES
from grader.course import cells, release


@pytest.fixture
def course(tmp_path) -> Path:
    """A copy of the six notebooks, as `make notebooks` would find them."""
    for path, _ in cells.course_notebooks():
        shutil.copy(path, tmp_path / path.name)
    return tmp_path


def _remove(path: Path, name: str, roles=("answer", "check")) -> dict:
    """Take ``name``'s cells of the given roles out of the notebook at ``path``; return them by role."""
    nb = cells.read(path)
    removed = {cells.role(c): c for c in nb.cells if cells.function_of(c) == name and cells.role(c) in roles}
    assert sorted(removed) == sorted(roles)
    nb.cells = [c for c in nb.cells if not (cells.function_of(c) == name and cells.role(c) in roles)]
    cells.write(nb, path)
    return removed


def _refresh_quietly(source: Path) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert release.refresh_in_place(source) == 0
    return out.getvalue()


def _roles(nb) -> list[tuple[str | None, str | None]]:
    return [(cells.role(c), cells.function_of(c)) for c in nb.cells]


def test_a_task_without_cells_gets_an_answer_and_a_check_cell_at_the_end(course):
    path, ex = course / "01_rigid_motion.ipynb", EXERCISES["01_rigid_motion"]
    removed = _remove(path, "unskew")
    trimmed = cells.read(path)
    said = _refresh_quietly(course)
    after = cells.read(path)

    assert "01_rigid_motion.ipynb: added the missing answer or check cell of unskew" in said
    assert len(after.cells) == len(trimmed.cells) + 2
    answer, check = after.cells[-2:]
    assert _roles(after)[-2:] == [("answer", "unskew"), ("check", "unskew")]
    # the metadata the course's own cells for unskew had, and the same check cell
    assert answer.metadata == removed["answer"].metadata
    assert check.metadata == removed["check"].metadata
    assert check.source == removed["check"].source
    # the other cells are refreshed as they always were
    expected = cells.refresh(copy.deepcopy(trimmed), ex)
    assert [(c.source, c.metadata) for c in after.cells[:-2]] == [(c.source, c.metadata) for c in expected.cells]


def test_the_new_answer_cell_is_the_reference_signature_and_docstring_and_not_implemented(course):
    path, ex = course / "06_singularities.ipynb", EXERCISES["06_singularities"]
    task = ex.task("is_singular")
    removed = _remove(path, task.name)
    _refresh_quietly(course)
    answer = cells.read(path).cells[-2]

    assert answer.source.startswith("# YOUR ANSWER: is_singular\n")
    assert answer.source.splitlines()[1] == removed["answer"].source.splitlines()[1].replace("1e-9", "1e-09")
    ns: dict = {}
    exec(compile(answer.source, "answer", "exec"), ns)  # noqa: S102 - the course's own cell
    func = ns[task.name]
    reference = inspect.signature(task.reference)
    assert [(p.name, p.default, p.kind) for p in inspect.signature(func).parameters.values()] == [
        (p.name, p.default, p.kind) for p in reference.parameters.values()]
    assert inspect.getdoc(func) == inspect.getdoc(task.reference)
    with pytest.raises(NotImplementedError):
        func([[1.0, 0.0], [0.0, 1.0]])


def test_the_scaffolded_cells_run_with_the_public_check(course):
    """The notebook's own checks cell, then the new answer and check cells: the check says the
    function is not implemented yet, as it does for every unanswered task."""
    path = course / "04_jacobian_frames.ipynb"
    _remove(path, "tool_jacobian")
    _refresh_quietly(course)
    nb = cells.read(path)
    ns: dict = {}
    checks = next(c for c in nb.cells if cells.role(c) == "checks")
    exec(compile(checks.source, "checks", "exec"), ns)  # noqa: S102 - the course's own cells
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        answer, check = nb.cells[-2:]
        exec(compile(answer.source, "answer", "exec"), ns)  # noqa: S102
        with pytest.raises(AssertionError, match="tool_jacobian: not implemented yet"):
            exec(compile(check.source, "check", "exec"), ns)  # noqa: S102
    assert "not implemented yet" in out.getvalue()
    assert "tool_jacobian" in out.getvalue()


def test_a_missing_check_cell_goes_right_after_its_answer(course):
    path = course / "03_explicit_jacobian.ipynb"
    removed = _remove(path, "p_in_vectors", roles=("check",))
    _refresh_quietly(course)
    roles = _roles(cells.read(path))
    k = roles.index(("answer", "p_in_vectors"))
    assert roles[k + 1] == ("check", "p_in_vectors")
    assert cells.read(path).cells[k + 1].metadata == removed["check"].metadata


def test_a_missing_answer_cell_goes_right_before_its_check(course):
    path = course / "02_velocity_propagation.ipynb"
    _remove(path, "propagate_velocities", roles=("answer",))
    _refresh_quietly(course)
    roles = _roles(cells.read(path))
    k = roles.index(("check", "propagate_velocities"))
    assert roles[k - 1] == ("answer", "propagate_velocities")
    assert [r for r in roles if r[0] in ("answer", "check")] == [
        (role, t.name) for t in EXERCISES["02_velocity_propagation"].tasks for role in ("answer", "check")]


def test_a_second_refresh_adds_nothing(course):
    path = course / "05_representations.ipynb"
    _remove(path, "representation_singular")
    assert "representation_singular" in _refresh_quietly(course)
    once = path.read_bytes()
    assert "added" not in _refresh_quietly(course)
    assert path.read_bytes() == once


def test_a_complete_notebook_gets_no_new_cell(course):
    for path, ex in cells.course_notebooks(course):
        nb = cells.read(path)
        assert cells.scaffold(nb, ex) == [], path.name
