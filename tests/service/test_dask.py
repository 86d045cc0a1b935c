"""``jgrade serve --scheduler``: the service's queue graded on a (local) Dask cluster, exactly once."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

from grader.batch import cluster, jobs  # noqa: E402
from grader.options import Options  # noqa: E402
from grader.service import dispatch, queue, uploads  # noqa: E402
from grader.service.models import Submission  # noqa: E402
from grader.submissions import Submission as File  # noqa: E402

from servicebench import free_port, notebook_bytes, wait_for  # noqa: E402


def states(bench) -> list[str]:
    with bench.factory() as db:
        return [s.state for s in db.query(Submission).order_by(Submission.id)]


@pytest.mark.kernel
def test_hand_ins_are_graded_on_the_cluster_as_a_local_worker_grades_them(bench):
    ada = bench.sign_in("ada")
    assert ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes())).status_code == 200
    assert ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes())).status_code == 200  # attempt 2: its own cases
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as local:
        d = dispatch.Dispatcher(bench.course, bench.factory, Options(scheduler=local.scheduler_address))
        try:
            wait_for(lambda: states(bench) == ["graded"] * 2 or None, 120, step=0.1)
        finally:
            d.stop()
    with bench.factory() as db:
        subs = db.query(Submission).order_by(Submission.id).all()
    assert [s.tries for s in subs] == [1, 1] and d.graded == 2
    for s in subs:  # the same result a local worker gives the same file and attempt (its own seed)
        path = uploads.path_of(bench.course.uploads, s.folder, s.notebook)
        here = jobs.grade_job(File("ada", path), s.notebook, bench.course.secret, Options(attempt=str(s.attempt)))
        there = json.loads(s.result)
        assert there["seed"] == here.seed and there["score"] == here.score
        assert [t["passed"] for t in there["tasks"]] == [t.passed for t in here.tasks]
    assert len({json.loads(s.result)["seed"] for s in subs}) == 2


@pytest.fixture()
def threads_cluster():
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None,
                                  scheduler_kwargs={"allowed_failures": 0}) as local:
        with distributed.Client(local, set_as_default=False) as client:
            yield client


CALLS: list[str] = []
RELEASE = threading.Event()


def broken(*args, **kwargs):
    """A task whose worker fails (run in a thread of this process: the cluster's workers are threads)."""
    CALLS.append(args[0])
    raise RuntimeError("the worker lost its disk")


def slow(student, filename, data, name, secret, options):
    CALLS.append(name)
    RELEASE.wait(30)
    return jobs.failed(File(student, Path(filename)), name, "never stored")  # what a task that ends late returns


def test_a_task_that_fails_is_a_grader_failure_tried_again_then_given_up(bench, threads_cluster, monkeypatch):
    CALLS.clear()
    calls = CALLS
    monkeypatch.setattr(cluster, "grade_bytes", broken)
    ada = bench.sign_in("ada")
    ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes()))
    d = dispatch.Dispatcher(bench.course, bench.factory, Options(scheduler="unused"), client=threads_cluster)
    try:
        wait_for(lambda: states(bench) == ["failed"] or None, 30, step=0.1)
    finally:
        d._stopping.set()
        d._thread.join(timeout=30)
    assert len(calls) == queue.MAX_TRIES
    with bench.factory() as db:
        (sub,) = db.query(Submission).all()
    assert "the worker lost its disk" in json.loads(sub.result)["error"]


def test_tasks_out_when_the_service_stops_are_queued_again_and_graded_once_later(bench, threads_cluster, monkeypatch):
    CALLS.clear()
    RELEASE.clear()
    started, release = CALLS, RELEASE
    monkeypatch.setattr(cluster, "grade_bytes", slow)
    ada = bench.sign_in("ada")
    ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes()), ("02.ipynb", notebook_bytes("02_velocity_propagation")))
    d = dispatch.Dispatcher(bench.course, bench.factory, Options(scheduler="unused"), client=threads_cluster)
    wait_for(lambda: len(started) == 2 or None, 30, step=0.1)
    assert states(bench) == ["grading", "grading"]
    d._stopping.set()
    d._thread.join(timeout=30)
    assert states(bench) == ["queued", "queued"]  # at once, not when the leases run out
    release.set()  # the cluster's tasks finish after the service stopped: their results reach no one
    time.sleep(0.5)
    assert states(bench) == ["queued", "queued"]
    with bench.factory() as db:
        assert all(s.result is None for s in db.query(Submission))


class ServiceOnCluster:
    """``jgrade serve --scheduler ADDRESS`` as an instructor starts it, on loopback; always stopped."""

    def __init__(self, course: Path, port: int, log: Path, scheduler: str):
        import subprocess
        import sys

        self.url = f"http://127.0.0.1:{port}"
        self.log = log
        with log.open("ab") as out:
            self.process = subprocess.Popen([sys.executable, "-m", "grader", "serve", "--course", str(course),
                                             "--port", str(port), "--scheduler", scheduler], stdout=out,
                                            stderr=subprocess.STDOUT, start_new_session=True)

    def stop(self) -> None:
        import os
        import signal

        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=20)
            except Exception:  # noqa: BLE001 - killed below whatever it does
                pass
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.process.wait(timeout=10)


@pytest.mark.kernel
def test_jgrade_serve_with_a_scheduler_grades_a_hand_in_on_the_cluster(tmp_path):
    import io
    import re

    import httpx

    from grader.course import solve
    from grader.service import command

    course, port = tmp_path / "course", free_port()
    solve.main(out=tmp_path / "solved")
    roster = tmp_path / "roster.csv"
    roster.write_text("login,name\nada,Ada\n")
    out = io.StringIO()
    assert command.import_students(course=course, roster=roster, base_url=f"http://127.0.0.1:{port}", stream=out) == 0
    link = out.getvalue().splitlines()[1].rsplit(",", 1)[1]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as local:
        served = ServiceOnCluster(course, port, tmp_path / "serve.log", local.scheduler_address)
        try:
            def up():
                assert served.process.poll() is None, (tmp_path / "serve.log").read_text()
                try:
                    return httpx.get(served.url + "/", timeout=2, trust_env=False).status_code == 200 or None
                except httpx.TransportError:
                    return None
            wait_for(up, 60, step=0.2)
            with httpx.Client(base_url=served.url, timeout=30, trust_env=False) as browser:
                page = browser.get(link.removeprefix(served.url))
                token = re.search(r'name="token" value="([^"]+)"', page.text).group(1)
                assert browser.post("/signin", data={"token": token}).status_code == 303
                csrf = re.search(r'name="csrf" value="([^"]+)"', browser.get("/").text).group(1)
                data = (tmp_path / "solved" / "01_rigid_motion.ipynb").read_bytes()
                handed = browser.post("/submit", data={"csrf": csrf}, files=[
                    ("notebooks", ("01_rigid_motion.ipynb", data, "application/x-ipynb+json"))])
                assert handed.status_code == 200 and "and queued" in handed.text
            shown = course / "results" / "ada" / "01_rigid_motion.json"
            wait_for(lambda: shown.exists() or None, 120, step=0.2)  # graded on the cluster, published here
        finally:
            served.stop()
    result = json.loads(shown.read_text())
    assert result["score"] == result["max_score"] == 4.0
    assert f"the Dask cluster at {local.scheduler_address}" in (tmp_path / "serve.log").read_text()


def test_jgrade_serve_with_a_scheduler_that_does_not_answer_stops_naming_it(tmp_path, monkeypatch, capsys):
    from grader.service import command

    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", 1.0)
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    assert command.main(course=tmp_path / "course", port=free_port(), scheduler=address) == 2
    assert address in capsys.readouterr().err
