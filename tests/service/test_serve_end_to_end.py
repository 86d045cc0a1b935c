"""``jgrade serve`` for real: a subprocess on loopback, a solved notebook handed in over HTTP, the
service killed with SIGKILL while it grades, started again, its grading worker killed while it
grades again, and the hand-in graded exactly once, with full marks."""

from __future__ import annotations

import io
import json
import os
import re
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import httpx
import psutil
import pytest

from grader.course import solve
from grader.outputs.gradebook import latest_results
from grader.service import command

from servicebench import free_port, wait_for

pytestmark = pytest.mark.kernel
NOTEBOOK = "01_rigid_motion"  # the quickest to grade: the kill must still find it grading


class Service:
    """One ``jgrade serve`` process on loopback, always stopped by the test that started it."""

    def __init__(self, course: Path, port: int, log: Path):
        self.url = f"http://127.0.0.1:{port}"
        self.log = log.open("ab")
        self.process = subprocess.Popen([sys.executable, "-m", "grader", "serve", "--course", str(course),
                                         "--port", str(port), "--workers", "1"], stdout=self.log,
                                        stderr=subprocess.STDOUT, start_new_session=True)

    def ready(self, seconds: float = 60) -> None:
        def up():
            if self.process.poll() is not None:
                raise AssertionError(f"jgrade serve ended with {self.process.returncode}")
            try:
                return httpx.get(self.url + "/", timeout=2, trust_env=False).status_code == 200 or None
            except httpx.TransportError:
                return None
        wait_for(up, seconds, step=0.2)

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(self.process.pid, signal.SIGKILL)  # anything it left, in its own session
        except ProcessLookupError:
            pass
        self.process.wait(timeout=10)
        self.log.close()


def row(course: Path) -> dict:
    with sqlite3.connect(f"file:{course / 'service.sqlite'}?mode=ro", uri=True, timeout=30) as db:
        db.row_factory = sqlite3.Row
        rows = [dict(r) for r in db.execute("SELECT * FROM submissions")]
    assert len(rows) == 1, rows
    return rows[0]


def test_a_hand_in_survives_kill_9_while_it_is_graded_and_is_graded_once(tmp_path):
    course, port = tmp_path / "course", free_port()
    solve.main(out=tmp_path / "solved")
    roster = tmp_path / "roster.csv"
    roster.write_text("login,name\nada,Ada\n")
    out = io.StringIO()
    assert command.import_students(course=course, roster=roster, base_url=f"http://127.0.0.1:{port}", stream=out) == 0
    link = out.getvalue().splitlines()[1].rsplit(",", 1)[1]
    log = tmp_path / "serve.log"
    first = Service(course, port, log)
    try:
        first.ready()
        with httpx.Client(base_url=first.url, timeout=30, trust_env=False) as browser:  # loopback only, no proxy
            page = browser.get(link.removeprefix(first.url))
            token = re.search(r'name="token" value="([^"]+)"', page.text).group(1)
            assert browser.post("/signin", data={"token": token}).status_code == 303
            csrf = re.search(r'name="csrf" value="([^"]+)"', browser.get("/").text).group(1)
            data = (tmp_path / "solved" / f"{NOTEBOOK}.ipynb").read_bytes()
            handed = browser.post("/submit", data={"csrf": csrf},
                                  files=[("notebooks", (f"{NOTEBOOK}.ipynb", data, "application/x-ipynb+json"))])
            assert handed.status_code == 200 and "and queued" in handed.text
            cookie = browser.cookies.get("jgrade_session")
        assert row(course)["state"] in ("queued", "grading")  # in the database before the answer came
        wait_for(lambda: row(course)["state"] == "grading" or None, 60)
        family = psutil.Process(first.process.pid).children(recursive=True)
        os.kill(first.process.pid, signal.SIGKILL)
        first.process.wait(timeout=10)
        gone, alive = psutil.wait_procs(family, timeout=15)
        assert not alive, f"left running after kill -9 of the service: {[p.pid for p in alive]}"
        killed = row(course)
        assert killed["state"] == "grading" and killed["result"] is None  # killed mid-grade, nothing half written
    finally:
        first.stop()
    second = Service(course, port, log)
    try:
        second.ready()
        # then its grading worker is killed while it grades: the service queues the hand-in again
        wait_for(lambda: row(course)["state"] == "grading" or None, 60)
        (grading,) = [p for p in psutil.Process(second.process.pid).children()
                      if "spawn_main" in " ".join(p.cmdline())]
        grading.kill()
        # graded, then published into DIR/results (a service stopped in between publishes at its next start)
        graded = wait_for(lambda: (r := row(course))["state"] == "graded" and r["published"] and r or None, 120,
                          step=0.2)
        with httpx.Client(base_url=second.url, timeout=30, cookies={"jgrade_session": cookie},
                          trust_env=False) as browser:
            page = browser.get(f"/attempts/{graded['id']}")
            assert page.status_code == 200 and "Graded: <strong>4 / 4</strong>" in page.text
            assert "Feedback for" in browser.get(f"/attempts/{graded['id']}/feedback").text
    finally:
        second.stop()
    assert graded["tries"] == 3 and graded["score"] == graded["max_score"] == 4.0 and graded["published"]
    result = json.loads((course / "results" / "ada" / f"{NOTEBOOK}.json").read_text())
    assert (result["score"], result["max_score"], result["attempt"], result["error"]) == (4.0, 4.0, "1", None)
    assert [(r.student, r.notebook, r.score) for r in latest_results(course / "results")] == [("ada", NOTEBOOK, 4.0)]
    with sqlite3.connect(course / "results" / "gradebook.sqlite") as book:
        assert book.execute("SELECT count(*) FROM results").fetchone() == (1,)
    with sqlite3.connect(course / "service.sqlite") as db:
        actions = [a for (a,) in db.execute("SELECT action FROM audit ORDER BY id")]
    assert actions.count("grade_graded") == 1 and actions.count("requeue") == 2 and actions.count("hand_in") == 1
    assert "queued again" in log.read_text() and "a grading worker ended" in log.read_text()
