"""Grades and names do not depend on the BLAS kernels either side runs.

A kernel gets the machine's OpenBLAS settings as the grader has them (``sandbox.machine_settings``).
Here the kernel is started with another ``OPENBLAS_CORETYPE`` than the grader's OpenBLAS runs (it
read its own when it was loaded), so the two sides compute a wide singular J's SVD differently:
the right answers still pass, and the mistakes whose values rounding or an SVD's choice decides
are still named.
"""

from __future__ import annotations

import json

import nbformat
import numpy as np
import pytest

from exercises.catalog import EXERCISES
from exercises.checks import allclose_up_to_sign
from grader.course import cells, demo, solve
from grader.judging.cases import plan
from grader.kernels import sandbox
from grader.kernels.session import Session
from grader.options import Options
from grader.pipeline import grade_notebook
from openblas import CORENAME_SOURCE, corename, other_coretype

NOTEBOOK = "06_singularities"
SECRET, STUDENT = b"b" * 32, "ben"
#: Fewer cases of the symbolic tasks (right answers here; planning them is SymPy's slow part).
FEWER = {"jacobian_determinant": 3, "singular_conditions": 3}
#: The answers with a mistake whose value the machine decides, and the name each must get.
MISTAKES = {"lost_direction": "right singular vector", "manipulability": "literal square root of det(J J^T)",
            "is_singular": "singular only when exactly singular"}
DET_EXACTLY = '''
def is_singular(J, tol=1e-9):
    J = np.asarray(J, dtype=float)
    return bool(np.linalg.det(J @ J.T) == 0.0)   # det(J J^T) of a singular J is rarely exactly 0
'''


def test_a_kernel_gets_the_machines_blas_settings_and_nothing_else_of_the_graders(monkeypatch):
    monkeypatch.setenv("OPENBLAS_CORETYPE", "Sandybridge")
    monkeypatch.setenv("OPENBLAS_L2_SIZE", "1024")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "64")
    monkeypatch.setenv("JGRADE_SECRET_LOOKALIKE", "s3cr3t")
    env = sandbox.kernel_env()
    assert env["OPENBLAS_CORETYPE"] == "Sandybridge" and env["OPENBLAS_L2_SIZE"] == "1024"
    assert env["OPENBLAS_NUM_THREADS"] == "1" and "JGRADE_SECRET_LOOKALIKE" not in env
    monkeypatch.setenv("OPENBLAS_CORETYPE", "Haswell\n--setenv LD_PRELOAD /tmp/x.so")
    monkeypatch.delenv("OPENBLAS_L2_SIZE")
    env = sandbox.kernel_env()
    assert "OPENBLAS_CORETYPE" not in env and "OPENBLAS_L2_SIZE" not in env


def _handed_in(folder, answers: dict[str, str]):
    """The solved notebook with ``answers`` (function name -> source) in place of its own."""
    path, exercise = next((p, e) for p, e in cells.course_notebooks() if e.name == NOTEBOOK)
    nb = solve.solve_notebook(cells.refresh(cells.read(path), exercise), exercise)
    for cell in nb.cells:
        if cells.role(cell) == "answer" and cells.function_of(cell) in answers:
            cell.source = answers[cells.function_of(cell)].strip() + "\n"
    out = folder / f"{NOTEBOOK}.ipynb"
    cells.write(nb, out)
    return out


def _kernel_says(options: Options, source: str) -> dict:
    """What one cell printed (as JSON) in a kernel started as the grader starts them."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(source)])
    with Session(nb, options) as session:
        session.client.execute_cell(nb.cells[0], 0)
    printed = "".join(o.get("text", "") for o in nb.cells[0].outputs if o.get("output_type") == "stream")
    assert printed, nb.cells[0].outputs
    return json.loads(printed.strip().splitlines()[-1])


@pytest.mark.kernel
def test_a_kernel_running_other_blas_kernels_than_the_grader_is_graded_and_named_the_same(tmp_path, monkeypatch):
    coretype = other_coretype()
    if coretype is None:
        pytest.skip("this machine's OpenBLAS runs one kind of kernels only")
    monkeypatch.setenv("OPENBLAS_CORETYPE", coretype)  # the kernel's; this process's OpenBLAS keeps its own
    options = Options(warm_kernels=False, cases=FEWER)  # cold: a warm parent started earlier keeps its settings
    planned = plan(EXERCISES[NOTEBOOK], SECRET, STUDENT, options)["lost_direction"]
    Js = [np.asarray(p.case.args[0], dtype=float).tolist() for p in planned]
    said = _kernel_says(options, CORENAME_SOURCE + (
        "import json, numpy as np\n"
        f"print(json.dumps({{'core': openblas_corename(), 'Vt': [np.linalg.svd(np.array(J))[2][-1].tolist() "
        f"for J in {Js!r}]}}))\n"))
    assert said["core"].lower() != corename().lower(), said["core"]
    # the student's Vt[-1] differs from the grader's on some case: matched by equality, it would not be named
    mine = [np.linalg.svd(np.array(J))[2][-1] for J in Js]
    assert any(not allclose_up_to_sign(a, b)[0] for a, b in zip(mine, said["Vt"]))

    sources = {**demo._load_mistakes()[NOTEBOOK], "is_singular": DET_EXACTLY}
    assert set(MISTAKES) <= set(sources)
    result = grade_notebook(_handed_in(tmp_path, {name: sources[name] for name in MISTAKES}), STUDENT, SECRET,
                            options)
    assert result.error is None
    for t in result.tasks:
        if t.name in MISTAKES:
            assert t.score < t.max_score, t.name
            assert t.feedback.mistakes == {MISTAKES[t.name]: t.total - t.passed}, (t.name, t.feedback)
        else:
            assert t.score == t.max_score, (t.name, t.feedback)
