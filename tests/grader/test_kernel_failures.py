"""A kernel that dies or hangs: restarted, the notebook re-run, grading goes on, nothing judged is lost."""

from __future__ import annotations

import nbformat
import pytest

from grader.course import cells, solve
from grader.options import Options
from grader.pipeline import grade_notebook

pytestmark = pytest.mark.kernel


@pytest.fixture(scope="module")
def solved_01(tmp_path_factory):
    out = tmp_path_factory.mktemp("solved")
    solve.main(out=out)
    return cells.read(out / "01_rigid_motion.ipynb")


def _with(nb, tmp_path, *, answer=None, extra=()):
    nb = nbformat.from_dict(nb)
    for cell in nb.cells:
        if answer and cells.role(cell) == "answer" and cells.function_of(cell) == answer[0]:
            cell.source = answer[1]
    for index, source in extra:
        nb.cells.insert(index, nbformat.v4.new_code_cell(source))
    # die only when the grader calls, not while the notebook's own check and try cells run
    nb.cells.insert(0, nbformat.v4.new_code_cell("NOTEBOOK_DONE = False"))
    nb.cells.append(nbformat.v4.new_code_cell("NOTEBOOK_DONE = True"))
    path = tmp_path / "01_rigid_motion.ipynb"
    nbformat.write(nb, str(path))
    return path


def _statuses(result, task):
    t = next(t for t in result.tasks if t.name == task)
    return t.feedback.statuses, t


def test_a_function_that_kills_the_kernel_on_a_case_costs_that_case_only(solved_01, tmp_path):
    # (nothing survives a restart to let a function die just once: each start finds the work
    # folder as the first did, so this one dies on an input instead: the zero vector, 2 of 20 cases)
    dying_skew = (
        "import os\n"
        "def skew(w):\n"
        "    if NOTEBOOK_DONE and not np.any(w):\n"
        "        os._exit(1)\n"
        "    w1, w2, w3 = w\n"
        "    return np.array([[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0.0]])\n"
    )
    r = grade_notebook(_with(solved_01, tmp_path, answer=("skew", dying_skew)), "s", b"k" * 32, Options())
    statuses, skew = _statuses(r, "skew")
    assert statuses == {"kernel_died": 2, "passed": skew.total - 2}
    # the first death, in a call of many cases, blames no case (the results the kernel had not sent
    # yet died with it); then one case per call, each death that case's own
    assert r.run.restarts == 3
    assert skew.feedback.first_failure.inputs["w"] == [0.0, 0.0, 0.0]
    assert r.error is None
    assert all(t.passed == t.total for t in r.tasks if t.name != "skew")


def test_a_top_level_infinite_loop_is_interrupted_and_the_run_goes_on(solved_01, tmp_path):
    path = _with(solved_01, tmp_path, extra=[(2, "while True:\n    pass\n")])
    r = grade_notebook(path, "s", b"k" * 32, Options(cell_timeout=3))
    assert r.run.cells_timed_out == [3]  # index 3 after the inserted first cell
    assert r.score == r.max_score


def test_a_cell_that_kills_the_kernel_is_skipped_on_the_rerun(solved_01, tmp_path):
    path = _with(solved_01, tmp_path, extra=[(3, "import os\nos._exit(3)\n")])
    r = grade_notebook(path, "s", b"k" * 32, Options())
    assert r.run.cells_that_killed_the_kernel == [4]  # index 4 after the inserted first cell
    assert r.run.restarts == 1
    assert r.score == r.max_score


def test_a_function_that_always_kills_the_kernel_costs_its_own_task_only(solved_01, tmp_path):
    """Restarts are bounded per task; the next tasks are graded in a fresh kernel (a security
    review saw the correct point_velocity score 0 because unskew had spent every restart)."""
    always_dies = "import os\ndef unskew(S):\n    if NOTEBOOK_DONE:\n        os._exit(1)\n"
    r = grade_notebook(_with(solved_01, tmp_path, answer=("unskew", always_dies)), "s", b"k" * 32,
                       Options(max_restarts=2))
    statuses, unskew = _statuses(r, "unskew")
    assert statuses == {"kernel_died": unskew.total}
    for name in ("skew", "point_velocity", "point_velocity_in_base"):
        task = next(t for t in r.tasks if t.name == name)
        assert task.passed == task.total, name
    # one after the first death (in a call of many cases: it blames no case), two more spent inside
    # unskew, one for a fresh kernel after it
    assert r.run.restarts == 4


def test_every_socket_to_the_kernel_retries_its_connection_every_10_ms():
    """The grader connects before the kernel has bound its sockets. jupyter_client gives a client
    a ZeroMQ context of its own, so an option set on the manager's context alone never reaches
    the channels; with ZeroMQ's default (100 ms) every kernel start waited about 0.1 s."""
    import zmq

    from grader.kernels.session import Session

    session = Session(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1")]), Options())
    try:
        session.start()
        kc = session.client.kc
        channels = [kc.shell_channel, kc.iopub_channel, kc.stdin_channel, kc.control_channel]
        sockets = [c.socket for c in channels] + [session.client.km.context.socket(zmq.DEALER)]
        assert [s.getsockopt(zmq.RECONNECT_IVL) for s in sockets] == [10] * len(sockets)
        sockets[-1].close()
    finally:
        session.close()
