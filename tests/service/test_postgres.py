"""``jgrade serve --database postgresql://...``: the migration, the claim by ``FOR UPDATE SKIP
LOCKED`` and many claimers at once, on a real PostgreSQL cluster (``conftest.postgres``; skipped,
saying why, where none is installed). The queue's other tests run on it too (``test_queue.py``)."""

from __future__ import annotations

import multiprocessing
import threading
import time
import uuid

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from sqlalchemy import select
from sqlalchemy.orm import sessionmaker

from grader import cli
from grader.results import SubmissionResult
from grader.service import command, migrations, models, queue
from grader.service.models import Student, Submission

@pytest.fixture()
def database(postgres):
    """A new database of the session's cluster, migrated; its URL and session factory."""
    url = postgres.new_database()
    factory = models.open_database(url)
    yield url, factory
    factory.kw["bind"].dispose()


def queue_up(factory, count: int) -> list[int]:
    """``count`` hand-ins of one student, queued; their ids."""
    with factory() as db, db.begin():
        student = Student(login="ada", name="Ada", created_at=0.0)
        db.add(student)
        db.flush()
        subs = [Submission(student_id=student.id, notebook="01_rigid_motion", attempt=k + 1, state="queued",
                           folder=str(uuid.uuid4()), content_hash="0" * 64, size=1, received_at=float(k))
                for k in range(count)]
        db.add_all(subs)
        db.flush()
        return [s.id for s in subs]


def test_the_migration_makes_the_models_on_postgresql_and_running_it_again_changes_nothing(database):
    url, factory = database
    engine = factory.kw["bind"]
    assert engine.dialect.name == "postgresql" and engine.dialect.driver == "psycopg"
    with engine.connect() as connection:
        assert compare_metadata(MigrationContext.configure(connection), models.Base.metadata) == []
        assert MigrationContext.configure(connection).get_current_revision() == migrations.head()
    models.open_database(url).kw["bind"].dispose()  # a second start


def test_a_claim_passes_over_a_row_another_claimer_holds_without_waiting(database):
    _, factory = database
    first, second = queue_up(factory, 2)
    with factory() as other, other.begin():  # another machine's claim, in the middle of its transaction
        other.scalars(select(Submission).where(Submission.id == first).with_for_update()).one()
        got: list = []
        thread = threading.Thread(target=lambda: got.append(queue.claim(factory, "w")), daemon=True)
        started = time.monotonic()
        thread.start()
        thread.join(timeout=10)
        assert got and got[0].id == second, "the claim waited for the locked row"
        assert time.monotonic() - started < 5
    assert queue.claim(factory, "w").id == first  # once let go, it is claimed
    assert queue.claim(factory, "w") is None


def test_a_finish_waits_for_its_expired_lease_being_put_back_then_is_refused(database):
    _, factory = database
    queue_up(factory, 1)
    stale = queue.claim(factory, "far-away", now=1_000.0)
    result = SubmissionResult("ada", "01_rigid_motion", 4.0, 4.0, [], None, "seed-test-1")
    with factory() as other, other.begin():  # another worker's claim, putting the expired lease back
        assert queue._expire(other, 1_000.0 + queue.LEASE_SECONDS + 1, queue.LEASE_SECONDS) == 1
        got: list = []
        thread = threading.Thread(target=lambda: got.append(queue.finish(factory, stale, result, "far-away")),
                                  daemon=True)
        thread.start()
        thread.join(timeout=1)
        assert thread.is_alive() and not got  # the finish waits for the row ...
    thread.join(timeout=10)
    assert got == ["queued"]  # ... then sees it was taken away: nothing stored
    with factory() as db:
        (sub,) = db.scalars(select(Submission)).all()
        assert (sub.state, sub.result, sub.score) == ("queued", None, None)


def claim_all(url: str, name: str, go, out) -> None:
    """A claimer process (another machine's worker): its own engine, claims until the queue is empty."""
    factory = sessionmaker(models.engine_for(url), expire_on_commit=False)
    factory().close()
    go.wait(30)  # all together
    got = []
    while (c := queue.claim(factory, name)) is not None:
        got.append(c.id)
    out.put((name, got))


def test_claimers_in_many_processes_get_each_hand_in_exactly_once(database):
    url, factory = database
    ids = queue_up(factory, 120)
    context = multiprocessing.get_context("fork")  # this process's imports, none of its connections used
    go, out = context.Event(), context.Queue()
    claimers = [context.Process(target=claim_all, args=(url, f"p{k}", go, out), daemon=True) for k in range(4)]
    try:
        for p in claimers:
            p.start()
        go.set()
        won = dict(out.get(timeout=60) for _ in claimers)
        for p in claimers:
            p.join(timeout=10)
            assert p.exitcode == 0
    finally:
        for p in claimers:
            if p.is_alive():
                p.kill()
    assert sorted(i for got in won.values() for i in got) == ids  # each exactly once
    assert sum(bool(got) for got in won.values()) >= 2  # and they did claim side by side
    assert all(got == sorted(got) for got in won.values())  # each claimer took the oldest left
    with factory() as db:
        rows = db.scalars(select(Submission)).all()
        assert {(s.state, s.tries) for s in rows} == {("grading", 1)}
        assert {s.worker for s in rows if s.id in won["p0"]} == {"p0"}


def test_threads_claiming_get_each_hand_in_exactly_once(database):
    _, factory = database
    ids = queue_up(factory, 60)
    won, lock = [], threading.Lock()

    def claimer(name):
        while (c := queue.claim(factory, name)) is not None:
            with lock:
                won.append(c.id)

    threads = [threading.Thread(target=claimer, args=(f"t{k}",)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert sorted(won) == ids


def test_serve_and_the_import_take_the_database(postgres, tmp_path, monkeypatch):
    url = postgres.new_database()
    roster = tmp_path / "roster.csv"
    roster.write_text("login,name\nada,Ada\n")
    out = __import__("io").StringIO()
    assert command.import_students(course=tmp_path / "c", roster=roster, database=url, stream=out) == 0
    factory = models.open_database(url)
    with factory() as db:
        assert db.scalars(select(Student.login)).all() == ["ada"]
    factory.kw["bind"].dispose()
    assert not (tmp_path / "c" / "service.sqlite").exists()
    seen = {}
    monkeypatch.setattr(command, "main", lambda **kw: seen.update(kw) or 7)
    assert cli.main(["serve", "--course", "c", "--database", url]) == 7
    assert seen["database"] == url


@pytest.mark.parametrize("url,why", [
    ("mysql://u@h/db", "expected postgresql://USER@HOST/DATABASE or sqlite:///FILE, got 'mysql://u@h/db'"),
    ("postgresql://u:hunter2@/db?host=/nonexistent-jgrade", "the database postgresql://u:***@/db?host="),
])
def test_a_database_that_cannot_be_used_stops_serve_naming_it_and_no_password(tmp_path, capsys, url, why):
    pytest.importorskip("psycopg")
    assert command.main(course=tmp_path, port=1, database=url) == 2
    err = capsys.readouterr().err
    assert why in err and "hunter2" not in err
