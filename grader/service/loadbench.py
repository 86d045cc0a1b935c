"""``make bench-serve``: ``jgrade serve`` under a class's load, against ``jgrade grade`` on the same class.

Everything runs on this machine and talks only to loopback (127.0.0.1), bounded in count and time:

1. a class of ``students`` x 6 notebooks, built as ``make demo`` builds its students (the solved
   notebooks, and the same with the course's typical mistakes, ``samples/typical_mistakes.py``):
   every third notebook handed in is a wrong one;
2. ``jgrade grade`` on that class, a process of its own as an instructor runs it, with
   ``workers`` workers and ``--attempt 1`` (the cases the service's first attempts draw);
3. the same class handed in to a real ``jgrade serve`` process with as many grading workers:
   each student signs in through the link ``jgrade serve students import`` printed and hands in
   through the upload form (a multipart POST with the page's CSRF token), as a browser does, all
   hand-ins spread over ``window`` seconds (at most 10 minutes), while ``browsers`` students
   follow their pages as the pages ask (they refresh themselves every few seconds); then the
   queue drains;
4. with ``kills``, the same load again on a fresh course (``fault_students`` students), the
   service killed with SIGKILL that many times while it receives and grades, and started again;
   a browser whose upload got no answer hands it in again once the service is back, as a student
   would.

Figures: the service's grading throughput (hand-ins graded per second from the first hand-in
received to the last graded) against ``jgrade grade``'s (notebooks per second of its whole run),
time from upload to feedback (median, p95), page latency (median, p99), and the checks: nothing
lost (every acknowledged hand-in is a row), each graded exactly once (one ``grade_graded`` audit
line and one result a row), every result whole (it reads back as a ``SubmissionResult``), every
student's every notebook published in ``DIR/results``, and the service's scores against
``jgrade grade``'s. Printed, and written as JSON.

This module is the service's (it drives ``grader.service``'s command and reads its database),
beside ``grader/bench.py`` (``make bench``), and the fault test (``tests/service/
test_fault_load.py``) runs its load at a few students.

Examples
--------
>>> _percentile([1.0, 2.0, 3.0, 4.0], 0.5), _percentile([], 0.95)
(2.5, None)
>>> plan = _uploads(["a", "b"], ["n1", "n2", "n3"], random.Random(0))
>>> sorted((who, nb) for who, nbs in plan for nb in nbs) == [(w, n) for w in "ab" for n in ("n1", "n2", "n3")]
True
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import random
import re
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import httpx

from exercises.catalog import EXERCISES
from grader.service.treecpu import LEVEL_NAMES, TreeCPU

#: Seconds any one request may take before the browser gives up on it.
REQUEST_SECONDS = 60.0
#: Seconds a service may take to answer after it is started.
READY_SECONDS = 120.0
#: How the pages refresh themselves while a hand-in waits (``attempt.html.j2``'s meta refresh).
REFRESH_SECONDS = 3.0


# --------------------------------------------------------------------------------------------- the class

@dataclass(frozen=True)
class Class:
    """A class to hand in: each student's notebooks, by name (``<login>/<notebook>.ipynb`` under ``folder``)."""

    folder: Path
    logins: list[str]
    notebooks: list[str]
    wrong: frozenset[tuple[str, str]]

    def path(self, login: str, notebook: str) -> Path:
        return self.folder / login / f"{notebook}.ipynb"


def build_class(root: Path, students: int) -> Class:
    """``students`` students (``s000``, ...), each with every notebook: solved, or (every third)
    with the typical mistakes, as ``make demo``'s ada and ben."""
    from grader.course import demo

    samples = demo.build_submissions(root / "samples", copying=False)
    notebooks = sorted(EXERCISES)
    logins = [f"s{k:03d}" for k in range(students)]
    wrong = set()
    for k, login in enumerate(logins):
        (root / "class" / login).mkdir(parents=True)
        for j, notebook in enumerate(notebooks):
            bad = (k + j) % 3 == 0
            wrong.add((login, notebook)) if bad else None
            shutil.copy(samples / ("ben" if bad else "ada") / f"{notebook}.ipynb",
                        root / "class" / login / f"{notebook}.ipynb")
    shutil.rmtree(samples.parent / "samples")
    return Class(root / "class", logins, notebooks, frozenset(wrong))


# ------------------------------------------------------------------------------------------ jgrade grade

@dataclass(frozen=True)
class BatchRun:
    """``jgrade grade`` on the class: its whole run, as an instructor runs it."""

    seconds: float
    notebooks: int
    per_second: float
    scores: dict[str, float]
    #: CPU seconds of the batch itself, its workers, and their sandboxes (``treecpu.LEVEL_NAMES``).
    cpu: dict[str, float]


def grade_batch(klass: Class, out: Path, secret: Path, workers: int) -> BatchRun:
    """Time ``jgrade grade`` on ``klass`` (a child process, ``--attempt 1``); its scores by ``login/notebook``."""
    command = [sys.executable, "-m", "grader", "grade", str(klass.folder), "--out", str(out), "--secret-file",
               str(secret), "--workers", str(workers), "--attempt", "1"]
    start = time.perf_counter()
    with subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) as done:
        cpu = TreeCPU(done.pid)
        try:
            _, err = done.communicate(timeout=4 * 3600)
        finally:
            seconds = cpu.stop()
            done.kill()
    took = time.perf_counter() - start
    if done.returncode not in (0, 1):  # 1: some students did not pass, which the class means to happen
        raise RuntimeError(f"jgrade grade failed (exit {done.returncode}): {err[-2000:]}")
    scores = _scores(out, klass)
    return BatchRun(took, len(scores), len(scores) / took, scores, seconds)


def _scores(results: Path, klass: Class) -> dict[str, float]:
    scores = {}
    for login in klass.logins:
        for notebook in klass.notebooks:
            path = results / login / f"{notebook}.json"
            if path.exists():
                scores[f"{login}/{notebook}"] = json.loads(path.read_text())["score"]
    return scores


# ------------------------------------------------------------------------------------------ the service

def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Served:
    """A ``jgrade serve`` process on 127.0.0.1 in a session of its own; :meth:`close` ends it and
    everything it started, however the bench ends."""

    def __init__(self, course: Path, port: int, workers: int, log: Path):
        self.course, self.port, self.workers, self.log = course, port, workers, log
        self.url = f"http://127.0.0.1:{port}"
        self.process: subprocess.Popen | None = None
        self.starts = 0

    def start(self, ready_seconds: float = READY_SECONDS) -> float:
        """Start the service and wait until it answers; the seconds that took."""
        begun = time.perf_counter()
        with self.log.open("ab") as log:
            self.process = subprocess.Popen(
                [sys.executable, "-m", "grader", "serve", "--course", str(self.course), "--port", str(self.port),
                 "--workers", str(self.workers)], stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.starts += 1
        deadline = time.monotonic() + ready_seconds
        while True:
            if self.process.poll() is not None:
                raise RuntimeError(f"jgrade serve ended with {self.process.returncode}; see {self.log}")
            try:
                if httpx.get(self.url + "/", timeout=2, trust_env=False).status_code == 200:
                    return time.perf_counter() - begun
            except httpx.TransportError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"jgrade serve did not answer within {ready_seconds:.0f} s; see {self.log}")
            time.sleep(0.1)

    def kill9(self, seconds: float = 30.0) -> None:
        """SIGKILL the service (only the service: its workers and kernels must die with it), and wait
        until all of its family is gone."""
        import psutil

        family = psutil.Process(self.process.pid).children(recursive=True)
        os.kill(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=seconds)
        _, alive = psutil.wait_procs(family, timeout=seconds)
        if alive:
            raise RuntimeError(f"left running after kill -9 of the service: {[p.pid for p in alive]}")

    def close(self) -> None:
        if self.process is None:
            return
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(self.process.pid, signal.SIGKILL)  # whatever it left, in its own session
        except ProcessLookupError:
            pass
        self.process.wait(timeout=10)


def import_students(course: Path, logins: list[str], url: str) -> dict[str, str]:
    """``jgrade serve students import`` (the command, a process of its own); each login's sign-in link."""
    roster = course.parent / f"{course.name}-roster.csv"
    roster.write_text("login,name\n" + "".join(f"{who},Student {who}\n" for who in logins))
    done = subprocess.run([sys.executable, "-m", "grader", "serve", "students", "import", str(roster), "--course",
                           str(course), "--base-url", url], capture_output=True, text=True, check=True, timeout=300)
    rows = [line.split(",") for line in done.stdout.splitlines()[1:]]
    return {login: link for login, _, link in rows}


# ------------------------------------------------------------------------------------------ the browsers

@dataclass
class HandIn:
    """One notebook handed in: when its upload began, and its attempt's id when it was acknowledged."""

    login: str
    notebook: str
    sent_at: float
    id: int | None = None
    unanswered: int = 0  # uploads of it that got no answer (the service was killed meanwhile)


class Browser:
    """One student's browser: its cookie jar, signed in through the student's link."""

    def __init__(self, url: str, link: str, request_seconds: float = REQUEST_SECONDS):
        self.client = httpx.Client(base_url=url, timeout=request_seconds, trust_env=False)  # loopback, no proxy
        self.link = link.removeprefix(url)
        self.csrf = ""

    def sign_in(self) -> None:
        page = self.client.get(self.link)
        page.raise_for_status()
        token = re.search(r'name="token" value="([^"]+)"', page.text).group(1)
        done = self.client.post("/signin", data={"token": token})
        if done.status_code != 303:
            raise RuntimeError(f"sign-in refused ({done.status_code})")
        self.csrf = re.search(r'name="csrf" value="([^"]+)"', self.client.get("/").text).group(1)

    def form_key(self) -> str:
        """The key of the upload form on the student's page, as the page draws it (each drawing
        has its own): the browser sends it with the form, and sends it again if it sends the form again."""
        page = self.client.get("/")
        page.raise_for_status()
        return re.search(r'name="form_key" value="([^"]+)"', page.text).group(1)

    def hand_in(self, files: list[tuple[str, bytes]], form_key: str) -> dict[str, int]:
        """Upload ``files`` in one form; the attempt id of each notebook acknowledged (queued now,
        or by this form before: it was sent again), by notebook."""
        form = [("notebooks", (name, data, "application/x-ipynb+json")) for name, data in files]
        answer = self.client.post("/submit", data={"csrf": self.csrf, "form_key": form_key}, files=form)
        if answer.status_code != 200:
            raise RuntimeError(f"hand-in refused ({answer.status_code}): {_text(answer.text)[:300]}")
        found = re.findall(r"(?:received as|It is) (\w+), attempt \d+(?:, and queued\.|:)[^<]*<a href=\"[^\"]*"
                           r"/attempts/(\d+)\"", answer.text)
        return {nb: int(i) for nb, i in found}

    def close(self) -> None:
        self.client.close()


def _text(html: str) -> str:
    return " ".join(re.sub(r"<[^>]+>", " ", html).split())


def _uploads(logins: list[str], notebooks: list[str], rng: random.Random) -> list[tuple[str, list[str]]]:
    """Each student's notebooks dealt into uploads of 1 to 3 notebooks, the uploads of the whole
    class shuffled (a student's own uploads stay in order)."""
    plan = []
    for login in logins:
        left = list(notebooks)
        rng.shuffle(left)
        while left:
            k = rng.randint(1, 3)
            plan.append((login, left[:k]))
            left = left[k:]
    rng.shuffle(plan)
    return plan


@dataclass
class Load:
    """What a load did: every hand-in, page latencies, and the requests that failed, in words."""

    hand_ins: list[HandIn] = field(default_factory=list)
    pages: list[float] = field(default_factory=list)
    uploads: list[float] = field(default_factory=list)
    retries: int = 0
    errors: list[str] = field(default_factory=list)
    first_sent: float = 0.0
    last_acknowledged: float = 0.0


class Hand:
    """Hands in the class's notebooks over ``window`` seconds (``threads`` uploads at most at once),
    while ``browsers`` students follow their own pages. A request that gets no answer (the service
    is down) is tried again until ``deadline`` (``time.time()``)."""

    def __init__(self, url: str, klass: Class, links: dict[str, str], *, window: float, browsers: int,
                 threads: int = 8, deadline: float, seed: int = 0, request_seconds: float = REQUEST_SECONDS):
        self.url, self.klass, self.window, self.deadline = url, klass, window, deadline
        self.rng = random.Random(seed)
        self.browsers = {login: Browser(url, links[login], request_seconds) for login in klass.logins}
        self.load = Load()
        self.lock = threading.Lock()
        self.done = threading.Event()  # the followers stop
        self.closed = threading.Event()  # everything stops (the uploads not yet sent are not)
        self.threads, self.followers = threads, min(browsers, len(klass.logins))
        self._locks = {login: threading.Lock() for login in klass.logins}  # one request at a time per browser

    def _retrying(self, what, hand_in: list[HandIn] | None = None):
        while True:
            try:
                return what()
            except (httpx.TransportError, httpx.RemoteProtocolError) as exc:
                if time.time() > self.deadline or self.closed.is_set():
                    raise RuntimeError(f"the service did not answer before the bench's deadline: {exc}") from None
                with self.lock:
                    self.load.retries += 1
                    for h in hand_in or []:
                        h.unanswered += 1
                time.sleep(0.5)

    def sign_in_all(self) -> None:
        with ThreadPoolExecutor(self.threads) as pool:
            list(pool.map(lambda b: self._retrying(b.sign_in), self.browsers.values()))

    def run(self) -> Load:
        """Hand everything in, following pages meanwhile; returns when every upload is answered."""
        plan = _uploads(self.klass.logins, self.klass.notebooks, self.rng)
        followers = [threading.Thread(target=self._follow, args=(login,), daemon=True)
                     for login in self.rng.sample(self.klass.logins, self.followers)]
        for t in followers:
            t.start()
        start = time.time()
        self.load.first_sent = start
        step = self.window / max(1, len(plan))
        with ThreadPoolExecutor(self.threads) as pool:
            futures = [pool.submit(self._upload, start + k * step, login, notebooks)
                       for k, (login, notebooks) in enumerate(plan)]
            for f in futures:
                f.result()
        return self.load

    def stop_following(self) -> None:
        self.done.set()

    def _upload(self, at: float, login: str, notebooks: list[str]) -> None:
        if self.closed.wait(max(0.0, at - time.time())):
            return
        browser = self.browsers[login]
        files = [(f"{nb}.ipynb", self.klass.path(login, nb).read_bytes()) for nb in notebooks]
        hand_ins = [HandIn(login, nb, time.time()) for nb in notebooks]
        with self._locks[login]:
            key = self._retrying(browser.form_key)  # the student's page, its form drawn
            begun = time.perf_counter()
            ids = self._retrying(lambda: browser.hand_in(files, key), hand_ins)
            took = time.perf_counter() - begun
        now = time.time()
        missing = [nb for nb in notebooks if nb not in ids]
        with self.lock:
            self.load.uploads.append(took)
            for h in hand_ins:
                h.id = ids.get(h.notebook)
            self.load.hand_ins.extend(hand_ins)
            self.load.last_acknowledged = max(self.load.last_acknowledged, now)
            if missing:
                self.load.errors.append(f"{login}: {', '.join(missing)} not acknowledged")

    def _follow(self, login: str) -> None:
        """A student who keeps their page open: the home page, then each attempt's page, each as often
        as the page refreshes itself, until the load is over."""
        browser = self.browsers[login]
        while not self.done.is_set():
            for path in ["/", *self._attempt_pages(login)]:
                if self.done.wait(REFRESH_SECONDS):
                    return
                with self._locks[login]:
                    begun = time.perf_counter()
                    try:
                        page = browser.client.get(path)
                    except httpx.TransportError:
                        continue  # the service is down (the fault run): not a page's latency
                    took = time.perf_counter() - begun
                with self.lock:
                    if page.status_code == 200:
                        self.load.pages.append(took)
                    else:
                        self.load.errors.append(f"{login}: GET {path}: {page.status_code}")

    def _attempt_pages(self, login: str) -> list[str]:
        with self.lock:
            return [f"/attempts/{h.id}" for h in self.load.hand_ins if h.login == login and h.id is not None]

    def close(self) -> None:
        self.done.set()
        self.closed.set()
        for b in self.browsers.values():
            b.close()


# ------------------------------------------------------------------------------------------ the database

@dataclass(frozen=True)
class Rows:
    """The service's database after a load, read straight from its file (read-only)."""

    submissions: list[dict]
    graded_audits: dict[int, int]
    requeues: int


def read_rows(course: Path) -> Rows:
    with sqlite3.connect(f"file:{course / 'service.sqlite'}?mode=ro", uri=True, timeout=60) as db:
        db.row_factory = sqlite3.Row
        subs = [dict(r) for r in db.execute(
            "SELECT s.*, t.login FROM submissions s JOIN students t ON t.id = s.student_id ORDER BY s.id")]
        graded = dict(db.execute("SELECT submission_id, count(*) FROM audit WHERE action = 'grade_graded' "
                                 "GROUP BY submission_id").fetchall())
        requeues = db.execute("SELECT count(*) FROM audit WHERE action = 'requeue'").fetchone()[0]
    return Rows(subs, graded, requeues)


def counts(course: Path) -> dict[str, int]:
    """Hand-ins by state, and how many graded are published."""
    with sqlite3.connect(f"file:{course / 'service.sqlite'}?mode=ro", uri=True, timeout=60) as db:
        states = dict(db.execute("SELECT state, count(*) FROM submissions GROUP BY state").fetchall())
        states["published"] = db.execute("SELECT count(*) FROM submissions WHERE state = 'graded' "
                                         "AND published = 1").fetchone()[0]
    return states


def wait_drained(course: Path, expected: int, deadline: float, on_tick=None) -> None:
    """Until ``expected`` hand-ins are graded (or failed) and published, or ``deadline`` passes."""
    while True:
        now = counts(course)
        if on_tick is not None:
            on_tick(now)
        if now.get("graded", 0) + now.get("failed", 0) >= expected and now["published"] >= now.get("graded", 0):
            return
        if time.time() > deadline:
            raise RuntimeError(f"the queue did not drain before the bench's deadline: {now}")
        time.sleep(0.5)


# ------------------------------------------------------------------------------------------ the figures

@dataclass(frozen=True)
class Checks:
    """Nothing lost, each graded exactly once, no result half written, everything published."""

    acknowledged: int
    unanswered_uploads: int
    rows: int
    acknowledged_missing: int
    graded: int
    failed: int
    not_graded_once: int
    results_unreadable: int
    published_missing: int
    requeues: int
    score_mismatches: int
    scores_compared: int

    @property
    def ok(self) -> bool:
        # a form sent again (its upload got no answer) hands in nothing twice: one row each
        return (self.acknowledged_missing == self.not_graded_once == self.results_unreadable
                == self.published_missing == self.failed == 0 and self.rows == self.acknowledged)


@dataclass(frozen=True)
class ServiceRun:
    """One load on ``jgrade serve``."""

    students: int
    hand_ins: int
    uploads: int
    window_seconds: float
    kills: int
    #: Kills while uploads were still being sent (the rest while the queue drained).
    kills_during_hand_ins: int
    #: Hand-ins being graded at each kill (what the next start put back in the queue).
    grading_at_kills: list[int]
    start_seconds: list[float]
    grading_seconds: float
    per_second: float
    #: Seconds of ``grading_seconds`` when no hand-in was waiting or being graded (the workers had
    #: nothing to do: the throughput is then the hand-ins', not the service's).
    idle_seconds: float
    feedback_median: float | None
    feedback_p95: float | None
    page_requests: int
    page_median: float | None
    page_p99: float | None
    upload_median: float | None
    upload_p99: float | None
    retries: int
    errors: list[str]
    checks: Checks
    #: CPU seconds the bench's own browsers took meanwhile (this process: on the same cores as the service).
    browsers_cpu_seconds: float
    #: CPU seconds of the service itself (web pages, uploads, publishing), its workers, and their
    #: sandboxes (``treecpu.LEVEL_NAMES``), over every start.
    cpu: dict[str, float]


def check(course: Path, klass: Class, load: Load, batch_scores: dict[str, float] | None) -> tuple[Checks, Rows]:
    from grader.results import SubmissionResult

    rows = read_rows(course)
    ids = {r["id"] for r in rows.submissions}
    acknowledged = [h for h in load.hand_ins if h.id is not None]
    unreadable = 0
    for r in rows.submissions:
        try:
            if r["state"] == "graded":
                SubmissionResult.from_json(json.loads(r["result"]))
        except (TypeError, ValueError, KeyError):
            unreadable += 1
    once = sum(rows.graded_audits.get(r["id"], 0) != 1 or r["state"] != "graded" for r in rows.submissions)
    published = _scores(course / "results", klass)
    missing = sum(f"{login}/{nb}" not in published for login in klass.logins for nb in klass.notebooks)
    for login in klass.logins:
        for nb in klass.notebooks:
            try:
                SubmissionResult.from_json(json.loads((course / "results" / login / f"{nb}.json").read_text()))
            except (OSError, TypeError, ValueError, KeyError):
                unreadable += 1
    # the first attempt of each: the cases jgrade grade --attempt 1 drew
    first = {f"{r['login']}/{r['notebook']}": r["score"] for r in rows.submissions if r["attempt"] == 1}
    compared = [k for k in first if batch_scores and k in batch_scores]
    mismatches = sum(first[k] != batch_scores[k] for k in compared)
    return Checks(
        acknowledged=len(acknowledged), unanswered_uploads=sum(h.unanswered > 0 for h in load.hand_ins),
        rows=len(rows.submissions), acknowledged_missing=sum(h.id not in ids for h in acknowledged),
        graded=sum(r["state"] == "graded" for r in rows.submissions),
        failed=sum(r["state"] == "failed" for r in rows.submissions), not_graded_once=once,
        results_unreadable=unreadable, published_missing=missing, requeues=rows.requeues,
        score_mismatches=mismatches, scores_compared=len(compared)), rows


def _uncovered(spans: list[tuple[float, float]]) -> float:
    """Seconds between the first start and the last end of ``spans`` that none of them covers.

    >>> _uncovered([(0.0, 2.0), (1.0, 3.0), (5.0, 6.0)]), _uncovered([])
    (2.0, 0.0)
    """
    gaps, reach = 0.0, None
    for start, end in sorted(spans):
        if reach is not None and start > reach:
            gaps += start - reach
        reach = end if reach is None else max(reach, end)
    return gaps


def _percentile(values: list[float], q: float) -> float | None:
    """The ``q`` quantile of ``values`` (linear between the two nearest), ``None`` for none."""
    if not values:
        return None
    values = sorted(values)
    k = (len(values) - 1) * q
    low = int(k)
    high = min(low + 1, len(values) - 1)
    return values[low] + (values[high] - values[low]) * (k - low)


def serve_run(root: Path, klass: Class, *, workers: int, window: float, browsers: int, kills: int,
              secret: bytes | None, batch_scores: dict[str, float] | None, timeout: float, say,
              request_seconds: float = REQUEST_SECONDS) -> ServiceRun:
    """One load on a fresh course folder under ``root``: hand in ``klass``, kill the service ``kills``
    times meanwhile (and start it again), wait for the queue to drain, and check the database.

    Everything is bounded by ``timeout`` seconds (a ``RuntimeError`` past it), and the service
    and everything it started are ended however this ends."""
    from grader.service.course import prepare

    course = root / "course"
    course.mkdir(parents=True)
    if secret is not None:  # the secret jgrade grade used: the same cases, the same scores
        (course / "secret.key").write_bytes(secret)
        os.chmod(course / "secret.key", 0o600)
    prepare(course)
    port = free_port()
    served = Served(course, port, workers, root / "serve.log")
    deadline = time.time() + timeout
    expected = len(klass.logins) * len(klass.notebooks)
    hand = None
    trees: list[TreeCPU] = []
    try:
        ready = lambda: max(1.0, min(READY_SECONDS, deadline - time.time()))  # noqa: E731
        starts = [served.start(ready())]
        trees.append(TreeCPU(served.process.pid))
        links = import_students(course, klass.logins, served.url)
        hand = Hand(served.url, klass, links, window=window, browsers=browsers, deadline=deadline,
                    request_seconds=request_seconds)
        hand.sign_in_all()
        say(f"   {len(klass.logins)} students signed in through their links; handing in {expected} notebooks"
            f" over {window:.0f} s" + (f", the service killed with SIGKILL {kills} times meanwhile" if kills else ""))
        failure: list[BaseException] = []
        spent: list[dict[str, float]] = []  # each start's CPU seconds, by level

        def hand_all():
            try:
                hand.run()
            except BaseException as exc:  # noqa: BLE001 - said by the main thread
                failure.append(exc)

        handing = threading.Thread(target=hand_all, name="jgrade-bench-hand-in", daemon=True)
        cpu = time.process_time()
        handing.start()
        # kill when this share of the class is graded: the first two while hand-ins still arrive
        marks = [expected * (k + 1) / (kills + 2) * 0.9 for k in range(kills)]
        killed: list[tuple[bool, int]] = []  # (while uploads were being sent, hand-ins being graded)

        def tick(now):
            if marks and now.get("graded", 0) >= marks[0] and now.get("grading", 0) > 0:
                marks.pop(0)
                still = handing.is_alive()
                served.kill9()
                spent.append(trees.pop().stop())
                killed.append((still, now.get("grading", 0)))
                say(f"   kill -9 with {now.get('graded', 0)} graded, {now.get('grading', 0)} being graded,"
                    f" {now.get('queued', 0)} queued" + (", uploads still coming" if killed[-1][0] else ""))
                starts.append(served.start(ready()))
                trees.append(TreeCPU(served.process.pid))
            if failure:
                raise failure[0]

        while handing.is_alive() or marks:
            tick(counts(course))
            if time.time() > deadline:
                raise RuntimeError("the hand-ins did not end before the bench's deadline")
            now = counts(course)
            if not handing.is_alive() and marks and now.get("queued", 0) == now.get("grading", 0) == 0:
                raise RuntimeError(f"the queue ran dry before the service was killed {kills} times")
            handing.join(timeout=0.5)
        if failure:
            raise failure[0]
        # every upload is answered: the rows are all there (one of an upload that got no answer too)
        wait_drained(course, len(read_rows(course).submissions), deadline)
        hand.stop_following()
        cpu = time.process_time() - cpu
        spent.append(trees.pop().stop())
        load = hand.load
    finally:
        for tree in trees:
            tree.stop()
        if hand is not None:
            hand.close()
        served.close()
    checks, rows = check(course, klass, load, batch_scores)
    sent = {h.id: h.sent_at for h in load.hand_ins if h.id is not None}
    feedback = [r["graded_at"] - sent[r["id"]] for r in rows.submissions if r["id"] in sent and r["graded_at"]]
    received = [r["received_at"] for r in rows.submissions]
    graded_at = [r["graded_at"] for r in rows.submissions if r["graded_at"]]
    span = max(graded_at) - min(received) if graded_at else float("nan")
    idle = _uncovered([(r["received_at"], r["graded_at"]) for r in rows.submissions if r["graded_at"]])
    return ServiceRun(
        students=len(klass.logins), hand_ins=len(rows.submissions), uploads=len(load.uploads), window_seconds=window,
        kills=len(killed), kills_during_hand_ins=sum(h for h, _ in killed), grading_at_kills=[g for _, g in killed],
        start_seconds=starts, grading_seconds=span, per_second=len(graded_at) / span, idle_seconds=idle,
        feedback_median=_percentile(feedback, 0.5), feedback_p95=_percentile(feedback, 0.95),
        page_requests=len(load.pages), page_median=_percentile(load.pages, 0.5),
        page_p99=_percentile(load.pages, 0.99), upload_median=_percentile(load.uploads, 0.5),
        upload_p99=_percentile(load.uploads, 0.99), retries=load.retries, errors=load.errors[:20], checks=checks,
        browsers_cpu_seconds=cpu, cpu={k: round(sum(s[k] for s in spent), 2) for k in LEVEL_NAMES})


# ------------------------------------------------------------------------------------------ the bench

@dataclass(frozen=True)
class Figures:
    """What ``make bench-serve`` measured, as written to its JSON file."""

    students: int
    notebooks: int
    workers: int
    cores: int
    batch: BatchRun
    service: ServiceRun
    fault: ServiceRun | None
    throughput_ratio: float
    #: The machine's load average (1 min) when each part began and when the bench ended: a busy
    #: machine (other processes) makes every figure slower, and the ratio less sure.
    load_averages: dict[str, float]


def main(*, students: int = 300, workers: int | None = None, window: float = 300.0, browsers: int = 30,
         kills: int = 3, fault_students: int | None = None, out: Path | None = None,
         timeout: float = 3 * 3600.0, stream=sys.stdout) -> int:
    """Run the bench; 0 when every check held, 1 when one did not (the figures say which)."""
    from grader.batch import local

    say = lambda text="": print(text, file=stream, flush=True)  # noqa: E731
    cores = local.usable_cores()
    workers = workers or cores
    if window > 600:
        raise ValueError("the hand-ins must come within 10 minutes (window at most 600 s)")
    fault_students = students if fault_students is None else fault_students
    out = Path(out) if out is not None else Path("build") / "bench-serve.json"
    say(f"jgrade serve under load: {students} students x {len(EXERCISES)} notebooks, {workers} grading worker(s),"
        f" {cores} cores, loopback only")
    with tempfile.TemporaryDirectory(prefix="jgrade-bench-serve-") as tmp:
        tmp = Path(tmp)
        klass = build_class(tmp, students)
        secret = os.urandom(32).hex().encode()
        (tmp / "secret.key").write_bytes(secret)
        os.chmod(tmp / "secret.key", 0o600)

        loads = {"start": os.getloadavg()[0]}
        say(f"\n1. jgrade grade on the class, {workers} worker(s), --attempt 1")
        batch = grade_batch(klass, tmp / "batch", tmp / "secret.key", workers)
        say(f"   {batch.notebooks} notebooks in {batch.seconds:.1f} s: {batch.per_second:.2f} notebooks a second")
        say(f"   {_cpu_line(batch.cpu, batch.notebooks, 'the batch itself')}")

        loads["service"] = os.getloadavg()[0]
        say(f"\n2. the class handed in to jgrade serve over loopback, {workers} grading worker(s)")
        service = serve_run(tmp / "serve", klass, workers=workers, window=window, browsers=browsers, kills=0,
                            secret=secret, batch_scores=batch.scores, timeout=timeout, say=say)
        for line in _service_lines(service):
            say(line)
        ratio = service.per_second / batch.per_second
        say(f"   throughput: the service {service.per_second:.2f} hand-ins a second, jgrade grade"
            f" {batch.per_second:.2f} notebooks a second: {ratio:.0%} of it")

        fault = None
        if kills:
            loads["fault"] = os.getloadavg()[0]
            few = Class(klass.folder, klass.logins[:fault_students], klass.notebooks, klass.wrong)
            say(f"\n3. the fault run: {fault_students} students, the service killed with SIGKILL {kills} times"
                " while it receives and grades, and started again")
            fault = serve_run(tmp / "fault", few, workers=workers, window=window * fault_students / students,
                              browsers=browsers, kills=kills, secret=secret, batch_scores=batch.scores,
                              timeout=timeout, say=say)
            for line in _service_lines(fault):
                say(line)
        loads["end"] = os.getloadavg()[0]
        say(f"\nload average (1 min) at each part's start and at the end: "
            + ", ".join(f"{k} {v:.1f}" for k, v in loads.items()))
        figures = Figures(students, len(EXERCISES), workers, cores, batch, service, fault, ratio, loads)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(dataclasses.asdict(figures), indent=1, default=str) + "\n")
    say(f"\nfigures written to {out}")
    good = service.checks.ok and (fault is None or fault.checks.ok)
    if not good:
        say("A CHECK DID NOT HOLD: see the figures above")
    return 0 if good else 1


def _service_lines(run: ServiceRun) -> list[str]:
    c = run.checks
    ms = lambda s: "–" if s is None else f"{s * 1000:.0f} ms"  # noqa: E731
    sec = lambda s: "–" if s is None else f"{s:.1f} s"  # noqa: E731
    return [
        f"   {run.hand_ins} hand-ins in {run.uploads} uploads; graded in {run.grading_seconds:.1f} s from the first"
        f" received to the last graded: {run.per_second:.2f} a second (the queue empty {run.idle_seconds:.1f} s of it)",
        f"   service started in {', '.join(f'{s:.1f}' for s in run.start_seconds)} s" + (
            f"; killed with SIGKILL {run.kills} times, {run.kills_during_hand_ins} of them while uploads came,"
            f" with {', '.join(map(str, run.grading_at_kills))} hand-in(s) being graded" if run.kills else ""),
        f"   upload to feedback: median {sec(run.feedback_median)}, p95 {sec(run.feedback_p95)}",
        f"   pages followed by students meanwhile: {run.page_requests} requests, median {ms(run.page_median)},"
        f" p99 {ms(run.page_p99)}; uploads answered in median {ms(run.upload_median)}, p99 {ms(run.upload_p99)};"
        f" the browsers took {run.browsers_cpu_seconds:.0f} s of CPU on the same cores",
        f"   nothing lost: {c.acknowledged} acknowledged, {c.rows} rows, {c.acknowledged_missing} acknowledged"
        f" missing, {c.unanswered_uploads} uploads unanswered and handed in again",
        f"   graded exactly once: {c.graded} graded, {c.failed} failed, {c.not_graded_once} not graded exactly once,"
        f" {c.results_unreadable} results not whole, {c.published_missing} not published, {c.requeues} requeues",
        f"   scores against jgrade grade's (first attempts): {c.score_mismatches} differ of {c.scores_compared}",
        f"   {_cpu_line(run.cpu, run.hand_ins, 'the service itself')}",
        f"   requests retried: {run.retries}; errors: {len(run.errors)}"
        + (f" ({run.errors[0]})" if run.errors else ""),
        f"   {'all checks hold' if c.ok else 'A CHECK DID NOT HOLD'}",
    ]


def _cpu_line(cpu: dict[str, float], notebooks: int, itself: str) -> str:
    """CPU seconds by level, and per notebook.

    >>> _cpu_line({"itself": 10.0, "workers": 50.0, "sandboxes": 140.0}, 100, "the batch itself")
    'CPU seconds: the batch itself 10 (0.10 a notebook), workers 50 (0.50), sandboxes at least 140 (1.40)'
    """
    per = lambda s: s / notebooks if notebooks else float("nan")  # noqa: E731
    return (f"CPU seconds: {itself} {cpu['itself']:.0f} ({per(cpu['itself']):.2f} a notebook), workers"
            f" {cpu['workers']:.0f} ({per(cpu['workers']):.2f}), sandboxes at least {cpu['sandboxes']:.0f}"
            f" ({per(cpu['sandboxes']):.2f})")


def cli(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m grader.service.loadbench", description=__doc__.split("\n\n")[0])
    p.add_argument("--students", type=int, default=300, help="students in the class (6 notebooks each; default 300)")
    p.add_argument("--workers", type=int, default=None, help="grading workers of both (default: every usable core)")
    p.add_argument("--window", type=float, default=300.0, help="seconds the hand-ins are spread over (at most 600)")
    p.add_argument("--browsers", type=int, default=30, help="students following their pages meanwhile (default 30)")
    p.add_argument("--kills", type=int, default=3, help="SIGKILLs of the service in the fault run (0: no fault run)")
    p.add_argument("--fault-students", type=int, default=None, help="students of the fault run (default: all)")
    p.add_argument("--out", type=Path, default=Path("build") / "bench-serve.json", help="the figures' JSON file")
    p.add_argument("--timeout", type=float, default=3 * 3600.0,
                   help="seconds each load may take before the bench gives up (default 3 h)")
    args = p.parse_args(argv)
    return main(students=args.students, workers=args.workers, window=args.window, browsers=args.browsers,
                kills=args.kills, fault_students=args.fault_students, out=args.out, timeout=args.timeout)


if __name__ == "__main__":
    sys.exit(cli())
