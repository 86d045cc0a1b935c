"""The service's test bench (the fixture ``bench`` is in ``conftest.py``): a course folder, its app
under Starlette's TestClient, a clock the test moves, students signed in, and hand-ins graded by a
stand-in grader (no kernel)."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import nbformat
from starlette.testclient import TestClient

from grader.options import Options
from grader.results import FirstFailure, SubmissionResult, TaskFeedback, TaskResult
from grader.service import command, models, queue, worker
from grader.service.app import create_app
from grader.service.course import Course, prepare
from grader.service.settings import Settings

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


class Clock:
    """The service's time, moved by the test (seconds since the epoch)."""

    def __init__(self, now: float = 1_800_000_000.0):
        self.now = now

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


@dataclass
class Bench:
    course: Course
    factory: object
    clock: Clock
    app: object

    def client(self) -> TestClient:
        return TestClient(self.app, base_url="http://testserver", follow_redirects=False)

    def add_students(self, *logins: str) -> dict[str, str]:
        """Import ``logins`` through the command; their sign-in links' tokens, by login."""
        roster = self.course.folder / "roster.csv"
        roster.write_text("login,name\n" + "".join(f"{who},{who.title()}\n" for who in logins))
        import io

        out = io.StringIO()
        assert command.import_students(course=self.course.folder, roster=roster, base_url="http://testserver",
                                       stream=out, now=self.clock()) == 0
        rows = [line.split(",") for line in out.getvalue().splitlines()[1:]]
        return {login: link.rsplit("/", 1)[1] for login, _, link in rows}

    def sign_in(self, login: str) -> "Student":
        token = self.add_students(login)[login]
        client = self.client()
        page = client.get(f"/signin/{token}")
        assert page.status_code == 200
        done = client.post("/signin", data={"token": token})
        assert done.status_code == 303, done.text
        home = client.get("/")
        return Student(login, client, csrf_of(home.text))

    def grade_queued(self, score: float = 3.0) -> list[str]:
        """Grade everything queued with a stand-in grader (``score`` of 4); the new states."""
        states = []
        while (claimed := queue.claim(self.factory, "test-worker")) is not None:
            states.append(worker.grade_one(self.factory, self.course, claimed, "test-worker", Options(),
                                           grade=lambda sub, name, secret, options: fake_result(
                                               sub.student, name, score, options.attempt)))
        return states


@dataclass
class Student:
    login: str
    client: TestClient
    csrf: str

    def hand_in(self, *files: tuple[str, bytes], csrf: str | None = None):
        return self.client.post("/submit", data={"csrf": self.csrf if csrf is None else csrf},
                                files=[("notebooks", (name, data, "application/x-ipynb+json")) for name, data in files])


def csrf_of(html: str) -> str:
    return re.search(r'name="csrf" value="([^"]+)"', html).group(1)


def notebook_bytes(name: str = "01_rigid_motion") -> bytes:
    """The released notebook, as a student hands it in unchanged."""
    return (NOTEBOOKS / f"{name}.ipynb").read_bytes()


def stripped_notebook() -> bytes:
    """A notebook with no metadata: only its file name says which it is."""
    nb = nbformat.v4.new_notebook()
    nb.cells.append(nbformat.v4.new_code_cell("x = 1"))
    return nbformat.writes(nb).encode()


def fake_result(student: str, notebook: str, score: float, attempt: str = "1") -> SubmissionResult:
    first = None if score == 4.0 else FirstFailure(1, "a random rotation", {"w": [1, 2, 3]}, "wrong", "entry (0, 1)")
    task = TaskResult("skew", score, 4.0, 20 if score == 4.0 else 3, 20,
                      TaskFeedback({"passed": 20} if first is None else {"passed": 3, "wrong": 17}, first))
    return SubmissionResult(student, notebook, score, 4.0, [task], None, f"seed-test-{attempt}", attempt=attempt)


def new_bench(folder: Path) -> Bench:
    """A prepared course folder with the default settings, its database, a clock and the app."""
    course, _ = prepare(folder)
    course = Course(course.folder, course.secret, Settings())
    factory = models.open_database(models.database_url(course.folder))
    clock = Clock()
    return Bench(course, factory, clock, create_app(course, factory, clock=clock))


def with_settings(bench: Bench, settings: Settings) -> Bench:
    course = Course(bench.course.folder, bench.course.secret, settings)
    return Bench(course, bench.factory, bench.clock, create_app(course, bench.factory, clock=bench.clock))


def results_json(bench: Bench, login: str, notebook: str) -> dict:
    return json.loads((bench.course.results / login / f"{notebook}.json").read_text())


def free_port() -> int:
    """A TCP port of loopback that nothing listens on now."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what, seconds: float, step: float = 0.05):
    """The first value of ``what()`` that is not ``None``, within ``seconds``; else an AssertionError."""
    import time

    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if (value := what()) is not None:
            return value
        time.sleep(step)
    raise AssertionError(f"gave up waiting after {seconds} s")
