"""A graded run runs every cell of the notebook handed in, in order, before the grader's calls:
the figure, try and check cells too, as the student's JupyterLab does. Earlier graders left
handed-out cells out by a reading of the student's code, and eight red teams in turn wrote
answers that graded differently the two ways; now there is one way.

The number of calls the notebook's own cells make is counted independently (plain nbclient, no
grader), and answers that are wrong on exactly that many first calls, or one more, are graded.
"""

from __future__ import annotations

import io
import json
import sqlite3

import nbformat
import pytest
from nbclient import NotebookClient

from exercises.catalog import EXERCISES
from grader.batch import command as grade
from grader.course import cells, solve
from grader.layout import NOTEBOOKS_DIR
from grader.options import Options
from grader.pipeline import grade_notebook

pytestmark = pytest.mark.kernel
SECRET = b"every-cell-secret-0123456789abcdef"
NOTEBOOK = "01_rigid_motion"


def solved():
    return solve.solve_notebook(cells.read(NOTEBOOKS_DIR / f"{NOTEBOOK}.ipynb"), EXERCISES[NOTEBOOK])


def with_skew(wrong_calls: int | None):
    """The solved notebook whose ``skew`` counts its calls and is wrong on the first ``wrong_calls``."""
    nb = solved()
    at = next(i for i, c in enumerate(nb.cells) if cells.role(c) == "answer" and cells.function_of(c) == "skew")
    nb.cells[at].source = (
        "def skew(w, calls=[]):\n"
        "    calls.append(1)\n"
        "    x, y, z = np.asarray(w, dtype=float)\n"
        "    M = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])\n"
        f"    return -M if len(calls) <= {wrong_calls or 0} else M\n")
    return nb


@pytest.fixture(scope="module")
def calls_the_notebook_makes():
    """How often the notebook's own cells call ``skew``, run top to bottom by plain nbclient."""
    nb = with_skew(None)
    nb.cells.append(nbformat.v4.new_code_cell("print(len(skew.__defaults__[0]))"))
    NotebookClient(nb, kernel_name="python3", timeout=120, allow_errors=True).execute()
    count = int(nb.cells[-1].outputs[0]["text"])
    assert count >= 1, "no cell of the notebook calls skew: this test would show nothing"
    return count


def graded(nb, tmp_path):
    path = tmp_path / f"{NOTEBOOK}.ipynb"
    cells.write(nb, path)
    return grade_notebook(path, "s1", SECRET, Options())


def test_every_code_cell_of_a_solved_notebook_runs(tmp_path):
    nb = solved()
    result = graded(nb, tmp_path)
    assert result.score == result.max_score
    assert result.run.cells_run == sum(c.cell_type == "code" for c in nb.cells)
    assert result.run.every_cell_ran and "cells_not_needed" not in result.to_json()["run"]


def test_the_calls_the_notebooks_own_cells_make_all_come_before_the_graders(calls_the_notebook_makes, tmp_path):
    """Wrong on exactly the notebook's own calls: every graded call is right. One more wrong call
    and exactly one of the grader's cases fails: the cells ran once each, before the first of them."""
    k = calls_the_notebook_makes
    right_after = graded(with_skew(k), tmp_path)
    assert right_after.score == right_after.max_score, [t.feedback for t in right_after.tasks if t.passed < t.total]
    one_more = graded(with_skew(k + 1), tmp_path)
    assert sum(t.total - t.passed for t in one_more.tasks) == 1


def test_a_result_that_left_cells_out_is_graded_again_not_reused(tmp_path):
    """A gradebook kept by an earlier grader holds results with cells left out: the file is graded
    again (every cell), and what every output shows is the new grade."""
    folder = tmp_path / "class" / "ada"
    folder.mkdir(parents=True)
    cells.write(solved(), folder / f"{NOTEBOOK}.ipynb")
    secret = tmp_path / "secret.key"
    secret.write_bytes(SECRET)
    out = tmp_path / "out"
    assert grade.main(paths=[folder.parent], out=out, secret_file=secret, options=Options(workers=1),
                      stream=io.StringIO()) == 0
    book = sqlite3.connect(out / "gradebook.sqlite")
    (text,) = book.execute("SELECT result FROM results").fetchone()
    old = json.loads(text)
    old["score"], old["run"]["cells_not_needed"] = 1.5, [7, 9]  # as an earlier grader would have left it
    book.execute("UPDATE results SET result=?", (json.dumps(old),))
    book.commit()
    book.close()
    said = io.StringIO()
    assert grade.main(paths=[folder.parent], out=out, secret_file=secret, options=Options(workers=1), stream=said) == 0
    assert "graded 1 submission(s), reused 0" in said.getvalue()
    now = json.loads((out / "ada" / f"{NOTEBOOK}.json").read_text())
    assert now["score"] == EXERCISES[NOTEBOOK].max_score and "cells_not_needed" not in now["run"]
