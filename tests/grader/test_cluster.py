"""`jgrade grade --scheduler`: the same grading on a (local) Dask cluster, and its failures."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import threading
import time
from pathlib import Path

import nbformat
import pytest

distributed = pytest.importorskip("distributed")

from grader.batch import run as batch, cluster, command as grade
from grader.course import cells, demo, solve
from grader import cli  # noqa: E402
from grader.options import Options  # noqa: E402
from grader import __version__  # noqa: E402
from grader.seeds import seed_label  # noqa: E402
from grader.submissions import UsageError, content_hash  # noqa: E402
from grader.outputs.gradebook import Gradebook  # noqa: E402

SECRET = "cluster-secret-0123456789abcdef0123456789"
NOTEBOOK = "01_rigid_motion"


@pytest.fixture(scope="module")
def dask_cluster():
    """Two single-threaded worker processes on localhost; a task whose worker dies is not retried."""
    local = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                     scheduler_kwargs={"allowed_failures": 0})
    try:
        yield local
    finally:
        local.close()


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    """ada: notebook 01 solved; ben: notebook 01 with typical mistakes, and a broken notebook 02."""
    root = tmp_path_factory.mktemp("cluster")
    (root / "secret.key").write_text(SECRET)
    solve.main(out=root / "solved")
    solved = root / "solved" / f"{NOTEBOOK}.ipynb"
    subs = root / "submissions"
    for student in ("ada", "ben"):
        (subs / student).mkdir(parents=True)
    shutil.copy(solved, subs / "ada")
    mistakes = {k: v for k, v in demo._load_mistakes()[NOTEBOOK].items() if v is not None}
    assert mistakes
    nb = cells.read(solved)
    for cell in nb.cells:
        if cells.role(cell) == "answer" and cells.function_of(cell) in mistakes:
            cell.source = mistakes[cells.function_of(cell)].strip() + "\n"
    cells.write(nb, subs / "ben" / f"{NOTEBOOK}.ipynb")
    shutil.copy(demo.SAMPLES / "broken" / "02_velocity_propagation.ipynb", subs / "ben")
    return root


def files(out: Path) -> dict[str, bytes]:
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
            if p.is_file() and p.suffix in (".json", ".csv", ".md", ".html")}


@pytest.mark.kernel
def test_a_cluster_gives_the_same_results_as_a_local_run(klass, dask_cluster, monkeypatch):
    monkeypatch.setattr(cluster, "_window", lambda client: 2)  # fewer than the submissions: refills are used too
    secret = klass / "secret.key"
    local, remote = klass / "local", klass / "remote"
    assert grade.main(paths=[klass / "submissions"], out=local, secret_file=secret, options=Options(workers=1)) == 0
    options = Options(scheduler=dask_cluster.scheduler_address)
    assert grade.main(paths=[klass / "submissions"], out=remote, secret_file=secret, options=options) == 0
    here, there = files(local), files(remote)
    assert set(here) == set(there) >= {"grades.csv", f"ada/{NOTEBOOK}.json", f"ben/{NOTEBOOK}.json",
                                       "ben/02_velocity_propagation.json"}
    assert here == there
    assert b'"error": null' in here[f"ben/{NOTEBOOK}.json"] and b'"mistakes"' in here[f"ben/{NOTEBOOK}.json"]
    # the gradebook written by the client holds them: a second run over the cluster reuses both graded
    # notebooks (the broken file, having no seed, is refused again: that needs no kernel)
    summary = batch.run(paths=[klass / "submissions"], out=remote, secret=SECRET.encode(), options=options,
                        progress=None)
    assert summary.reused >= 2 and summary.reused + summary.graded_now == 3
    assert files(remote) == there


@pytest.mark.kernel
def test_a_worker_that_dies_makes_an_infrastructure_failure_and_the_batch_goes_on(klass, dask_cluster, tmp_path):
    subs = tmp_path / "submissions"
    (subs / "ada").mkdir(parents=True)
    (subs / "eve").mkdir(parents=True)
    shutil.copy(klass / "submissions" / "ada" / f"{NOTEBOOK}.ipynb", subs / "ada")
    nb = cells.read(klass / "submissions" / "ada" / f"{NOTEBOOK}.ipynb")
    nb.cells.insert(0, nbformat.v4.new_code_cell("import time\ntime.sleep(40)"))
    cells.write(nb, subs / "eve" / f"{NOTEBOOK}.ipynb")
    options = Options(scheduler=dask_cluster.scheduler_address)
    done: dict = {}
    runner = threading.Thread(target=lambda: done.update(summary=batch.run(
        paths=[subs], out=tmp_path / "out", secret=SECRET.encode(), options=options, progress=None)))
    runner.start()
    with distributed.Client(dask_cluster.scheduler_address, set_as_default=False) as watcher:
        deadline = time.time() + 30
        while time.time() < deadline:
            busy = [w for w, keys in watcher.processing().items()
                    if any(str(k).startswith("jgrade-eve/") for k in keys)]
            if busy:
                break
            time.sleep(0.1)
        assert busy, "eve's task never started"
        pid = watcher.run(os.getpid, workers=busy)[busy[0]]
        os.kill(pid, signal.SIGKILL)
        runner.join(60)
    assert not runner.is_alive()
    summary = done["summary"]
    assert summary.infrastructure_failures == 1 and summary.submissions == 2
    eve = (tmp_path / "out" / "eve" / f"{NOTEBOOK}.json").read_text()
    assert "the grader's worker failed on this submission: KilledWorker" in eve
    ada = (tmp_path / "out" / "ada" / f"{NOTEBOOK}.json").read_text()
    assert '"error": null' in ada
    book = Gradebook(tmp_path / "out" / "gradebook.sqlite")
    try:  # eve's shows as not graded (never as an earlier grade), and is never reused: the next run grades it again
        assert [(r.student, r.notebook, r.infrastructure) for r in book.latest()] == [
            ("ada", NOTEBOOK, False), ("eve", NOTEBOOK, True)]
        assert book.lookup("eve", NOTEBOOK, content_hash(subs / "eve" / f"{NOTEBOOK}.ipynb"), __version__,
                           seed_label(SECRET.encode(), "eve", NOTEBOOK)) is None
    finally:
        book.close()


def test_an_unreachable_scheduler_is_a_usage_error_naming_it(tmp_path, capsys, monkeypatch):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", 1.0)
    (tmp_path / "secret.key").write_text(SECRET)
    (tmp_path / "zoe").mkdir()
    shutil.copy(demo.SAMPLES / "broken" / "my_notes.ipynb", tmp_path / "zoe")
    code = cli.main(["grade", str(tmp_path / "zoe"), "--out", str(tmp_path / "out"), "--secret-file",
                     str(tmp_path / "secret.key"), "--scheduler", address])
    err = capsys.readouterr().err
    assert code == 2
    assert f"jgrade grade: --scheduler {address}: cannot reach a Dask scheduler there" in err
    assert "Traceback" not in err


def test_without_distributed_the_message_says_what_to_install(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_distributed(name, *args, **kwargs):
        if name == "distributed" or name.startswith("distributed."):
            raise ImportError(name)
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    with pytest.raises(UsageError, match=r"pip install 'jacobian-course\[cluster\]'"):
        cluster.connect("tcp://127.0.0.1:8786")
