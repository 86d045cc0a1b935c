"""The queue is a table: hand-ins wait in the database, never in a process's memory.

* :func:`enqueue` takes an attempt out of the student's bucket and queues the hand-in, in one
  transaction (refused, as a value, when no attempt is left);
* :func:`claim` gives a worker the oldest queued hand-in: on PostgreSQL a ``SELECT ... FOR UPDATE
  SKIP LOCKED``, so many workers (on several machines) each take a different one at once, none
  waiting or retrying; on SQLite (one writer at a time) a conditional ``UPDATE`` only one can win;
* a claim is a lease: ``claimed_at`` is when its worker last said it still grades (:func:`renew`,
  every few seconds, from ``worker.py``'s heartbeat). A lease not renewed for ``LEASE_SECONDS``
  (a worker that died on another machine, where no process monitor sees it) is put back in the
  queue by the next :func:`claim`;
* :func:`finish` writes the result and the new state in one transaction, so no result is ever
  half written, and no hand-in is graded twice: only the claim that still holds the hand-in
  can finish it (not one whose lease expired meanwhile);
* :func:`requeue_abandoned`, at start and before any worker runs, puts back what a killed
  service left ``grading``: after ``kill -9`` at any moment, every hand-in is graded once;
* :func:`hold_course` refuses a second service on the same course folder.
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy import func, select, update
from sqlalchemy.orm import Session, sessionmaker

from grader.results import SubmissionResult
from grader.service.bucket import Allowance, attempts_left
from grader.service.models import AuditEvent, Grant, Submission
from grader.service.settings import Policy

#: Times a worker takes a hand-in up before the service gives up on it (``failed``): a hand-in
#: that keeps killing its worker must not block the queue, nor cost the student an attempt.
MAX_TRIES = 3

#: Seconds a claim holds its hand-in without being renewed; a worker renews every ``HEARTBEAT_SECONDS``.
LEASE_SECONDS = 60.0
HEARTBEAT_SECONDS = 5.0


class CourseBusy(Exception):
    """Another ``jgrade serve`` holds this course folder."""


@dataclass(frozen=True)
class Queued:
    """A hand-in the queue took: its id and attempt number."""

    id: int
    attempt: int


@dataclass(frozen=True)
class SentAgain:
    """A file of a form sent before: its notebook was handed in under the form's key already
    (the attempt it made), so nothing is handed in again."""

    id: int
    attempt: int


@dataclass(frozen=True)
class NoAttemptsLeft:
    """A hand-in refused by the token bucket: the student has no attempt of this notebook left."""

    notebook: str
    allowance: Allowance


@dataclass(frozen=True)
class Claimed:
    """What a worker needs to grade one hand-in."""

    id: int
    login: str
    notebook: str
    attempt: int
    folder: str
    #: The hand-in's ``tries`` when claimed: which claim this is (a lease lost and claimed again is another).
    tries: int = 0


#: One hand-in at a time within this process: the bucket's check and the insert must not
#: interleave (it takes milliseconds; on SQLite, every transaction holds the write lock anyway).
_ENQUEUE = threading.Lock()


def allowance(db: Session, student_id: int, notebook: str, policy: Policy, now: float) -> Allowance:
    """The attempts ``student_id`` has left of ``notebook`` at ``now`` (a failed hand-in costs none)."""
    subs = db.execute(select(Submission.received_at, Submission.state).where(
        Submission.student_id == student_id, Submission.notebook == notebook)).all()
    grants = db.scalars(select(Grant).where(Grant.student_id == student_id, Grant.notebook == notebook)).all()
    return allowance_of(policy, subs, grants, now)


def allowance_of(policy: Policy, subs, grants: list[Grant], now: float) -> Allowance:
    """The allowance at ``now`` after the hand-ins ``subs`` (anything with ``received_at`` and
    ``state``: a failed one costs no attempt) and the attempts ``grants`` gave (one student's, of
    one notebook)."""
    times = [s.received_at for s in subs if s.state != "failed"]
    return attempts_left(policy, times, now, int(sum(g.attempts or 0 for g in grants)))


def sent_with(db: Session, student_id: int, notebook: str, form_key: str) -> Submission | None:
    """The hand-in of ``notebook`` that ``student_id``'s form ``form_key`` made, if it made one."""
    return db.scalars(select(Submission).where(
        Submission.student_id == student_id, Submission.notebook == notebook, Submission.form_key == form_key)
        .order_by(Submission.id).limit(1)).first()


def enqueue(factory: sessionmaker, *, student_id: int, login: str, notebook: str, policy: Policy, now: float,
            folder: str, original_name: str, content_hash: str, size: int,
            form_key: str | None = None) -> Queued | SentAgain | NoAttemptsLeft:
    """Queue a hand-in whose file is already on disk, if an attempt is left and the form
    ``form_key`` has not handed this notebook in already; committed on return."""
    with _ENQUEUE, factory() as db, db.begin():
        earlier = sent_with(db, student_id, notebook, form_key) if form_key is not None else None
        if earlier is not None:
            return SentAgain(earlier.id, earlier.attempt)
        left = allowance(db, student_id, notebook, policy, now)
        if left.left < 1:
            return NoAttemptsLeft(notebook, left)
        attempt = 1 + (db.scalar(select(func.max(Submission.attempt)).where(
            Submission.student_id == student_id, Submission.notebook == notebook)) or 0)
        sub = Submission(student_id=student_id, notebook=notebook, attempt=attempt, state="queued", folder=folder,
                         original_name=original_name, content_hash=content_hash, size=size, received_at=now,
                         tries=0, published=False, form_key=form_key)
        db.add(sub)
        db.flush()
        db.add(AuditEvent(at=now, actor=login, action="hand_in", student_id=student_id, submission_id=sub.id,
                          detail=json.dumps({"notebook": notebook, "attempt": attempt, "bytes": size})))
        return Queued(sub.id, attempt)


def claim(factory: sessionmaker, worker: str, now: float | None = None, *,
          lease_seconds: float = LEASE_SECONDS) -> Claimed | None:
    """The oldest queued hand-in, now ``grading`` by ``worker``; ``None`` when the queue is empty.

    Leases older than ``lease_seconds`` are put back in the queue first. On PostgreSQL the row
    is taken with ``SELECT ... FOR UPDATE SKIP LOCKED``: a row another claimer holds is passed
    over, so concurrent claims neither wait nor retry. On SQLite every transaction holds the
    write lock (``BEGIN IMMEDIATE``), and the ``UPDATE ... WHERE state = 'queued'`` succeeds for
    one claimer only; one that loses tries the next oldest.
    """
    now = time.time() if now is None else now
    while True:
        with factory() as db, db.begin():
            _expire(db, now, lease_seconds)
            oldest = select(Submission).where(Submission.state == "queued").order_by(Submission.id).limit(1)
            if db.get_bind().dialect.name == "postgresql":
                sub = db.scalars(oldest.with_for_update(skip_locked=True)).first()
                if sub is None:
                    return None
                sub.state, sub.worker, sub.claimed_at, sub.tries = "grading", worker, now, sub.tries + 1
            else:
                sub_id = db.scalar(oldest.with_only_columns(Submission.id))
                if sub_id is None:
                    return None
                won = db.execute(update(Submission).where(Submission.id == sub_id, Submission.state == "queued")
                                 .values(state="grading", worker=worker, claimed_at=now, tries=Submission.tries + 1))
                if won.rowcount != 1:
                    continue
                sub = db.get(Submission, sub_id, populate_existing=True)
            db.flush()
            return Claimed(sub.id, sub.student.login, sub.notebook, sub.attempt, sub.folder, sub.tries)


def renew(factory: sessionmaker, claimed: Claimed, worker: str, now: float | None = None) -> bool:
    """Renew the lease of ``claimed`` (``claimed_at = now``), only while that claim still holds it;
    ``False`` once it does not (its lease expired and the hand-in was queued again, or it was finished)."""
    now = time.time() if now is None else now
    with factory() as db, db.begin():
        held = db.execute(update(Submission).where(
            Submission.id == claimed.id, Submission.state == "grading", Submission.worker == worker,
            Submission.tries == claimed.tries).values(claimed_at=now))
        return held.rowcount == 1


def requeue_expired(factory: sessionmaker, now: float | None = None, *, lease_seconds: float = LEASE_SECONDS) -> int:
    """Put back in the queue every hand-in whose lease was not renewed for ``lease_seconds``; how many."""
    now = time.time() if now is None else now
    with factory() as db, db.begin():
        return _expire(db, now, lease_seconds)


def _expire(db: Session, now: float, lease_seconds: float) -> int:
    expired = select(Submission).where(Submission.state == "grading", Submission.claimed_at < now - lease_seconds)
    if db.get_bind().dialect.name == "postgresql":
        expired = expired.with_for_update(skip_locked=True)  # another claimer putting it back already: leave it
    subs = db.scalars(expired).all()
    return _put_back(db, subs, now, {"lease_expired": True, "lease_seconds": lease_seconds}) if subs else 0


def finish(factory: sessionmaker, claimed: Claimed, result: SubmissionResult, worker: str,
           now: float | None = None) -> str:
    """Store ``result`` of ``claimed`` with its new state, in one transaction; returns the state.

    A grader failure (``result.infrastructure``) puts the hand-in back in the queue, until it
    has been tried ``MAX_TRIES`` times (then ``failed``: the student is told, and keeps the attempt).
    Only the worker that holds the hand-in can finish it.
    """
    now = time.time() if now is None else now
    with factory() as db, db.begin():
        # on PostgreSQL the row is locked first: a claim putting back its expired lease meanwhile is
        # waited for (then this finish is refused), never overwritten
        sub = db.get(Submission, claimed.id, with_for_update=True)
        if sub is None or sub.state != "grading" or sub.worker != worker or \
                (claimed.tries and sub.tries != claimed.tries):  # its lease ran out: another claim holds it
            return sub.state if sub is not None else "gone"  # requeued meanwhile: the other grading counts
        if result.infrastructure and sub.tries < MAX_TRIES:
            sub.state, sub.worker, sub.claimed_at = "queued", None, None
        elif result.infrastructure:
            sub.state, sub.graded_at, sub.result = "failed", now, json.dumps(result.to_json(), allow_nan=False)
        else:
            sub.state, sub.graded_at = "graded", now
            sub.score, sub.max_score = result.score, result.max_score
            sub.result = json.dumps(result.to_json(), allow_nan=False)
        db.add(AuditEvent(at=now, actor="service", action=f"grade_{sub.state}", student_id=sub.student_id,
                          submission_id=sub.id, detail=json.dumps({"score": result.score, "worker": worker})))
        return sub.state


def requeue_abandoned(factory: sessionmaker, now: float | None = None, *, worker: str | None = None) -> int:
    """Put back in the queue every hand-in left ``grading`` (by ``worker``, when given: a worker
    that ended; else by anyone: run it at start, before any worker runs); returns how many.

    One already taken up ``MAX_TRIES`` times is ``failed`` instead (it costs no attempt): a
    notebook that kills whatever grades it must not hold the queue for ever.
    """
    now = time.time() if now is None else now
    with factory() as db, db.begin():
        held = select(Submission).where(Submission.state == "grading")
        subs = db.scalars(held if worker is None else held.where(Submission.worker == worker)).all()
        return _put_back(db, subs, now, {"worker": worker}) if subs else 0


def _put_back(db: Session, subs: list[Submission], now: float, why: dict) -> int:
    """Queue ``subs`` again (``failed`` after ``MAX_TRIES``), with one audit line; how many are queued."""
    held_by = {s.id: s.worker for s in subs}
    for sub in subs:
        sub.worker, sub.claimed_at = None, None
        sub.state = "queued" if sub.tries < MAX_TRIES else "failed"
        if sub.state == "failed":
            sub.graded_at = now
    db.add(AuditEvent(at=now, actor="service", action="requeue", detail=json.dumps(
        {"submissions": [s.id for s in subs], **why, "held_by": held_by,
         "failed": [s.id for s in subs if s.state == "failed"]})))
    return sum(s.state == "queued" for s in subs)


def regrade(factory: sessionmaker, *, actor: str, now: float, student_id: int | None = None,
            notebook: str | None = None) -> list[int]:
    """Put graded and failed hand-ins back in the queue, audited as ``actor``'s; returns their ids.

    All of them, or ``student_id``'s, or ``student_id``'s of ``notebook``. Each is graded again as
    it was first (its own attempt's cases), with its tries counted afresh; one queued or being
    graded now is left as it is. Its old result stays in ``DIR/results`` until the new one is
    published.
    """
    with factory() as db, db.begin():
        chosen = select(Submission).where(Submission.state.in_(("graded", "failed")))
        if student_id is not None:
            chosen = chosen.where(Submission.student_id == student_id)
        if notebook is not None:
            chosen = chosen.where(Submission.notebook == notebook)
        subs = db.scalars(chosen.order_by(Submission.id)).all()
        for sub in subs:
            sub.state, sub.worker, sub.claimed_at, sub.graded_at, sub.tries = "queued", None, None, None, 0
            sub.score, sub.max_score, sub.result, sub.published = None, None, None, False
        db.add(AuditEvent(at=now, actor=actor, action="regrade", student_id=student_id, detail=json.dumps(
            {"submissions": [s.id for s in subs], "notebook": notebook})))
        return [s.id for s in subs]


def position(db: Session, sub: Submission) -> int | None:
    """1 for the next hand-in to be graded, 2 for the one after, ...; ``None`` unless queued."""
    return positions(db, [sub]).get(sub.id)


def positions(db: Session, subs: list[Submission]) -> dict[int, int]:
    """The place in line (:func:`position`) of each queued one of ``subs``, by id, in one query:
    the queue is graded oldest first, so a hand-in's place is one more than the queued ones before it."""
    waiting = sorted(s.id for s in subs if s.state == "queued")
    if not waiting:
        return {}
    ahead = db.scalars(select(Submission.id).where(Submission.state == "queued", Submission.id <= waiting[-1])
                       .order_by(Submission.id)).all()
    place = {sub_id: k + 1 for k, sub_id in enumerate(ahead)}
    return {sub_id: place[sub_id] for sub_id in waiting if sub_id in place}


def hold_course(course: Path):
    """Hold ``DIR/.jgrade-serve.lock`` for this process's life; ``CourseBusy`` names the holder.

    The lock is the kernel's (``flock``): a service killed with ``kill -9`` lets go of it at once.
    Returns the open file, which must stay open.
    """
    lock = open(Path(course) / ".jgrade-serve.lock", "a+")  # noqa: SIM115 - held for the service's life
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        lock.seek(0)
        holder = lock.read().strip() or "another process"
        lock.close()
        raise CourseBusy(f"{course}: another jgrade serve is running on this course ({holder}); stop it first, "
                         "or serve another course folder") from None
    lock.seek(0)
    lock.truncate()
    lock.write(f"pid {os.getpid()} on {socket.gethostname()}, started {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
    lock.flush()
    return lock
