"""``jgrade serve``: the course's submission service, and ``jgrade serve students import``.

``main`` prepares the course folder (its secret made on the first start, the database
upgraded to the newest revision), holds it against a second service, puts back in the queue
whatever a killed service left being graded, publishes what it left unpublished, and only then
starts the grading workers, the publisher and the web server (uvicorn). The workers end with it,
however it ends.

The workers only grade and store; the publisher (a thread of the service) writes what they
graded into ``DIR/results`` in rounds (``publish.publish_pending``), where ``jgrade report`` and the
instructor's pages read it: publishing rewrites the class's ``grades.csv`` from the whole
gradebook, which done once per hand-in cost the workers a share of their time that grew with
the class. Students' pages read their results from the database, as soon as they are stored.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import multiprocessing
import os
import sys
import threading
import time
import uuid
from pathlib import Path

from sqlalchemy import select
from sqlalchemy.exc import SQLAlchemyError

from grader.options import Options
from grader.service import auth, models, publish, queue, worker
from grader.service import hub as hubsignin
from grader.service.course import prepare
from grader.service.models import AuditEvent, Student
from grader.service.settings import SettingsError
from grader.submissions import UsageError
from grader.untrusted import clashing_id, csv_cell, one_line


def main(*, course: Path, host: str = "127.0.0.1", port: int = 8000, workers: int = 1,
         database: str | None = None, options: Options = Options(), stream=None, hub: bool = False,
         environ=None, scheduler: str | None = None) -> int:
    """Serve ``course`` on ``host:port`` with ``workers`` grading processes until stopped.

    ``database`` is a SQLAlchemy URL (``postgresql://user@host/db``); by default the course's
    own ``DIR/service.sqlite``. Exit status 2 when the course folder or the database cannot be
    served (bad settings, another secret's results, another service on it, a database that does
    not answer); 0 after a stop (Ctrl-C, SIGTERM).

    With ``hub`` the service is a JupyterHub service (``hub.py``): it serves under
    ``JUPYTERHUB_SERVICE_PREFIX`` on the address of ``JUPYTERHUB_SERVICE_URL`` (not ``host:port``),
    and a Hub user signs in through the Hub; ``environ`` (default: this process's) must hold the
    Hub's variables, else exit status 2 naming the one missing.

    With ``scheduler`` (a Dask scheduler's address) the hand-ins are graded on that cluster's
    workers (``dispatch.py``) instead of ``workers`` processes here; exit status 2 when no usable
    cluster answers there.
    """
    stream = stream or sys.stdout
    service = None
    if hub:
        try:
            service = hubsignin.from_env(environ)
        except hubsignin.HubSetupError as exc:
            print(f"jgrade serve --hub: {exc}", file=sys.stderr)
            return 2
        host, port = service.host, service.port
    try:
        served, created = prepare(course)
        url = models.database_for(served.folder, database)
        lock = queue.hold_course(served.folder)
    except (SettingsError, UsageError, queue.CourseBusy, OSError, ValueError) as exc:
        print(f"jgrade serve: {exc}", file=sys.stderr)
        return 2
    if service is not None and served.settings.hub_roster_only:
        service = dataclasses.replace(service, roster_only=True)
    try:
        if created:
            print(f"created a new instructor secret in {served.folder / 'secret.key'} — keep it; the same secret "
                  "gives the same grades", file=stream)
        try:
            factory = models.open_database(url)
        except SQLAlchemyError as exc:
            print(f"jgrade serve: the database {models.shown(url)} cannot be used: {type(exc).__name__}: "
                  f"{str(exc).splitlines()[0] if str(exc) else ''}", file=sys.stderr)
            return 2
        back = queue.requeue_abandoned(factory)
        if back:
            print(f"{back} hand-in(s) left being graded by a stopped service are queued again", file=stream)
        # what a killed service left unpublished, and, when course.toml's deadlines or counting changed, everything
        publish.republish_if_policies_changed(factory, served.folder, served.secret, served.settings)
        from grader.batch.command import describe_kernels

        describe_kernels(options, command="serve", stream=stream)
        if scheduler is not None:
            from grader.service.dispatch import Dispatcher

            try:
                pool = Dispatcher(served, factory, options.with_(scheduler=scheduler))
            except UsageError as exc:
                print(f"jgrade serve: {exc}", file=sys.stderr)
                return 2
            graders = f"the Dask cluster at {scheduler} grading"
        else:
            pool = _Workers(served.folder, url, workers, options, factory)
            graders = f"{workers} grading worker(s)"
        publisher = _Publisher(served, factory)
        print(f"serving {served.folder} on http://{host}:{port}{service.prefix if service else ''}/ with {graders}; "
              f"results in {served.results}; database {models.shown(url)}"
              f"{'; students sign in through JupyterHub' if service else ''}", file=stream, flush=True)
        try:
            _serve(served, factory, host, port, hub=service)
        finally:
            pool.stop()
            publisher.stop()
    finally:
        lock.close()
    return 0


class _Workers:
    """The grading processes, each dying with this one; one that ends (a crash, the kernel's OOM
    killer) is replaced, by the same thread that started it (the one whose end kills them).

    Each run's workers have fresh names, so a worker of an earlier run could never finish a
    hand-in that was queued again.
    """

    def __init__(self, folder: Path, url: str, count: int, options: Options, factory, check_seconds: float = 2.0):
        from grader.batch import local

        self._args = (str(folder), url, options)
        # one core each, as jgrade grade's workers (and a replacement takes the core of the one it replaces)
        self._cores = local._cores_for(count, options)
        self._factory = factory
        self._context = multiprocessing.get_context("spawn")  # nothing of this process (database, lock) inherited
        self._run = uuid.uuid4().hex[:8]
        self._started = 0
        self._stopping = threading.Event()
        self._ready = threading.Event()
        self.processes: list = []
        self._thread = threading.Thread(target=self._keep, args=(count, check_seconds), name="jgrade-serve-workers",
                                        daemon=True)
        self._thread.start()
        self._ready.wait(timeout=60)

    def _start(self, k: int):
        folder, url, options = self._args
        name = f"{self._run}-{self._started}"
        self._started += 1
        core = None if self._cores is None else self._cores[k]
        p = self._context.Process(target=worker.run, name=name, args=(folder, url, name, os.getpid(), options, core))
        p.start()
        return p

    def _keep(self, count: int, check_seconds: float) -> None:
        self.processes = [self._start(k) for k in range(count)]
        self._ready.set()
        while not self._stopping.wait(check_seconds):
            for k, p in enumerate(self.processes):
                if p.is_alive() or self._stopping.is_set():
                    continue
                print(f"jgrade serve: a grading worker ended (exit code {p.exitcode}); starting another",
                      file=sys.stderr, flush=True)
                try:
                    queue.requeue_abandoned(self._factory, worker=p.name)  # what it held is graded again
                except Exception as exc:  # noqa: BLE001 - the next start queues it again all the same
                    print(f"jgrade serve: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
                self.processes[k] = self._start(k)
        for p in self.processes:
            p.kill()  # its warm parent and kernels follow it (their tethers)
        for p in self.processes:
            p.join(timeout=10)

    def stop(self) -> None:
        self._stopping.set()
        self._thread.join(timeout=30)


#: Seconds between the publisher's rounds: how long a result may wait before ``DIR/results`` has it
#: (the instructor's class page refreshes itself every 30 s). A round costs about one hand-in's
#: publishing plus a little for each more, so the more it gathers the less each costs: with 300
#: students x 6 in the gradebook, 171 ms of CPU per hand-in published by itself, 18 ms in rounds of 10.
PUBLISH_SECONDS = 3.0


#: The largest share of the service's time its publisher takes: a round costs more as the class
#: grows (the whole class's latest results are read, ``grades.csv`` is written), and it runs on
#: the cores that grade.
PUBLISH_SHARE = 0.05


def publish_wait(every: float, took: float) -> float:
    """Seconds before the next publishing round, after one that took ``took`` seconds: ``every``,
    or longer when the rounds grow, so that publishing takes at most :data:`PUBLISH_SHARE` of the time.

    >>> publish_wait(3.0, 0.05), round(publish_wait(3.0, 0.5), 6)
    (3.0, 9.5)
    """
    return max(every, took * (1.0 - PUBLISH_SHARE) / PUBLISH_SHARE)


class _Publisher:
    """Publishes what the workers graded into ``DIR/results``, a round every ``every`` seconds (or
    less often, when rounds grow long: :func:`publish_wait`), in a thread of the service; a last
    round when it stops. A round that fails is said, and its
    hand-ins stay unpublished for the next (and, the service stopped, for the next start)."""

    def __init__(self, course, factory, every: float = PUBLISH_SECONDS):
        self._course, self._factory = course, factory
        self._stopping = threading.Event()
        self._thread = threading.Thread(target=self._loop, args=(every,), name="jgrade-serve-publisher", daemon=True)
        self._thread.start()

    def _round(self) -> None:
        try:
            publish.publish_pending(self._factory, self._course.folder, self._course.secret, self._course.settings)
        except Exception as exc:  # noqa: BLE001 - the results folder or the database failed: the next round tries
            print(f"jgrade serve: publishing into {self._course.results} failed: {type(exc).__name__}: {exc}",
                  file=sys.stderr, flush=True)

    def _loop(self, every: float) -> None:
        took = 0.0
        while not self._stopping.wait(publish_wait(every, took)):
            start = time.monotonic()
            self._round()
            took = time.monotonic() - start
        self._round()

    def stop(self) -> None:
        self._stopping.set()
        self._thread.join(timeout=60)


def _serve(course, factory, host: str, port: int, hub=None) -> None:
    import uvicorn

    from grader.service.app import create_app

    app = create_app(course, factory, prefix=hub.prefix if hub else "", hub=hub)
    # proxy headers are believed only from 127.0.0.1 (uvicorn's default): an HTTPS proxy on this machine
    config = uvicorn.Config(app, host=host, port=port, log_level="warning",
                            proxy_headers=True, forwarded_allow_ips="127.0.0.1", server_header=False,
                            date_header=False)
    uvicorn.Server(config).run()


def import_students(*, course: Path, roster: Path, base_url: str = "http://127.0.0.1:8000",
                    database: str | None = None, stream=None, now: float | None = None) -> int:
    """Add the students of ``roster`` (a CSV file with columns ``login`` and ``name``) to ``course``
    and print a sign-in link for each, as CSV (login, name, link).

    A login is checked as a student id is (``untrusted.clashing_id``); a roster with any bad row
    adds no one, and every bad row is named. A student already there keeps their attempts and
    gets a new link (their old links still work until they expire).
    """
    now = time.time() if now is None else now
    stream = stream or sys.stdout
    try:
        served, created = prepare(course)
        url = models.database_for(served.folder, database)
        rows = _read_roster(Path(roster))
    except (SettingsError, UsageError, OSError, ValueError) as exc:
        print(f"jgrade serve students import: {exc}", file=sys.stderr)
        return 2
    factory = models.open_database(url)
    links = []
    with factory() as db, db.begin():
        instructors = [login for login, _ in rows if _is_instructor(db, login)]
        if instructors:  # their link would open the instructor's pages: no student row may be one
            print(f"jgrade serve students import: {', '.join(map(repr, instructors))} sign(s) in as an instructor "
                  "of this course; a student needs a login of their own (no one was added)", file=sys.stderr)
            return 2
        for login, name in rows:
            student = db.scalar(select(Student).where(Student.login == login))
            if student is None:
                student = Student(login=login, name=name, created_at=now)
                db.add(student)
                db.flush()
                db.add(AuditEvent(at=now, actor="instructor", action="student_added", student_id=student.id))
            else:
                student.name = name or student.name
            token = auth.issue_link(db, student, now, served.settings.link_seconds)
            links.append((login, name, f"{base_url.rstrip('/')}/signin/{token}"))
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["login", "name", "link"])
    writer.writerows([(csv_cell(login), csv_cell(name), link) for login, name, link in links])
    stream.write(out.getvalue())
    days = served.settings.link_seconds / 86400
    print(f"jgrade serve: {len(links)} student(s) in {served.folder}; each link signs its student in for "
          f"{days:g} day(s) — send each student their own", file=sys.stderr)
    return 0


def _is_instructor(db, login: str) -> bool:
    from grader.service.models import Instructor

    person = db.scalar(select(Student).where(Student.login == login))
    return person is not None and db.get(Instructor, person.id) is not None


def add_instructor(*, course: Path, login: str, name: str = "", base_url: str = "http://127.0.0.1:8000",
                   database: str | None = None, stream=None, now: float | None = None) -> int:
    """Give ``login`` the instructor's role on ``course`` and print their sign-in link (to the
    instructor's pages); adding an instructor again gives a new link.

    The link is stored and expires as a student's does. A login that is already a student's is
    refused: an instructor signs in under a login of their own, so no student's hand-ins or
    results are ever theirs.
    """
    from grader.service.models import Instructor

    now = time.time() if now is None else now
    stream = stream or sys.stdout
    login, name = login.strip(), one_line(name.strip(), 200)
    why = clashing_id(login) or ("longer than 200 characters" if len(login) > 200 else None)
    try:
        if why:
            raise ValueError(f"login {login!r}: {why}")
        served, _ = prepare(course)
        url = models.database_for(served.folder, database)
    except (SettingsError, UsageError, OSError, ValueError) as exc:
        print(f"jgrade serve instructors add: {exc}", file=sys.stderr)
        return 2
    factory = models.open_database(url)
    with factory() as db, db.begin():
        person = db.scalar(select(Student).where(Student.login == login))
        if person is not None and db.get(Instructor, person.id) is None:
            print(f"jgrade serve instructors add: {login!r} is a student of this course; an instructor needs "
                  "a login of their own", file=sys.stderr)
            return 2
        if person is None:
            person = Student(login=login, name=name, created_at=now)
            db.add(person)
            db.flush()
            db.add(Instructor(student_id=person.id, created_at=now))
            db.add(AuditEvent(at=now, actor="instructor", action="instructor_added", student_id=person.id))
        elif name:
            person.name = name
        token = auth.issue_link(db, person, now, served.settings.link_seconds)
    print(f"{base_url.rstrip('/')}/instructor/signin/{token}", file=stream)
    print(f"jgrade serve: {login} may open the instructor's pages of {served.folder}; the link signs them in for "
          f"{served.settings.link_seconds / 86400:g} day(s)", file=sys.stderr)
    return 0

def _read_roster(path: Path) -> list[tuple[str, str]]:
    """The roster's (login, name) rows; ``ValueError`` naming every bad row."""
    text = path.read_text(encoding="utf-8-sig")
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is None or "login" not in reader.fieldnames:
        raise ValueError(f"{path}: expected a CSV file whose first line names the columns login and name")
    rows, problems, seen = [], [], set()
    for n, row in enumerate(reader, start=2):
        login = (row.get("login") or "").strip()
        name = one_line((row.get("name") or "").strip(), 200)
        why = clashing_id(login) or ("longer than 200 characters" if len(login) > 200 else None) or \
            ("a second row of the same login" if login in seen else None)
        if why:
            problems.append(f"line {n}: login {login!r}: {why}")
            continue
        seen.add(login)
        rows.append((login, name))
    if problems:
        raise ValueError(f"{path}: no student added, fix these rows first: " + "; ".join(problems))
    return rows
