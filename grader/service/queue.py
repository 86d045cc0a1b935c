"""The queue is a table: hand-ins wait in the database, never in a process's memory.

* :func:`enqueue` takes an attempt out of the student's bucket and queues the hand-in, in one
  transaction (refused, as a value, when no attempt is left);
* :func:`claim` gives a worker the oldest queued hand-in: a conditional ``UPDATE`` that only one
  worker's can win, on SQLite and PostgreSQL alike;
* :func:`finish` writes the result and the new state in one transaction, so no result is ever
  half written, and no hand-in is graded twice;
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


class CourseBusy(Exception):
    """Another ``jgrade serve`` holds this course folder."""


@dataclass(frozen=True)
class Queued:
    """A hand-in the queue took: its id and attempt number."""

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


#: One hand-in at a time within this process: the bucket's check and the insert must not
#: interleave (it takes milliseconds; on SQLite, every transaction holds the write lock anyway).
_ENQUEUE = threading.Lock()


def allowance(db: Session, student_id: int, notebook: str, policy: Policy, now: float) -> Allowance:
    """The attempts ``student_id`` has left of ``notebook`` at ``now`` (a failed hand-in costs none)."""
    times = db.scalars(select(Submission.received_at).where(
        Submission.student_id == student_id, Submission.notebook == notebook, Submission.state != "failed")).all()
    granted = db.scalar(select(func.coalesce(func.sum(Grant.attempts), 0)).where(
        Grant.student_id == student_id, Grant.notebook == notebook)) or 0
    return attempts_left(policy, list(times), now, int(granted))


def enqueue(factory: sessionmaker, *, student_id: int, login: str, notebook: str, policy: Policy, now: float,
            folder: str, original_name: str, content_hash: str, size: int) -> Queued | NoAttemptsLeft:
    """Queue a hand-in whose file is already on disk, if an attempt is left; committed on return."""
    with _ENQUEUE, factory() as db, db.begin():
        left = allowance(db, student_id, notebook, policy, now)
        if left.left < 1:
            return NoAttemptsLeft(notebook, left)
        attempt = 1 + (db.scalar(select(func.max(Submission.attempt)).where(
            Submission.student_id == student_id, Submission.notebook == notebook)) or 0)
        sub = Submission(student_id=student_id, notebook=notebook, attempt=attempt, state="queued", folder=folder,
                         original_name=original_name, content_hash=content_hash, size=size, received_at=now,
                         tries=0, published=False)
        db.add(sub)
        db.flush()
        db.add(AuditEvent(at=now, actor=login, action="hand_in", student_id=student_id, submission_id=sub.id,
                          detail=json.dumps({"notebook": notebook, "attempt": attempt, "bytes": size})))
        return Queued(sub.id, attempt)


def claim(factory: sessionmaker, worker: str, now: float | None = None) -> Claimed | None:
    """The oldest queued hand-in, now ``grading`` by ``worker``; ``None`` when the queue is empty.

    The ``UPDATE ... WHERE state = 'queued'`` succeeds for one claimer only; a worker that loses
    the race tries the next oldest.
    """
    now = time.time() if now is None else now
    while True:
        with factory() as db, db.begin():
            oldest = db.scalar(select(Submission.id).where(Submission.state == "queued")
                               .order_by(Submission.id).limit(1))
            if oldest is None:
                return None
            won = db.execute(update(Submission).where(Submission.id == oldest, Submission.state == "queued")
                             .values(state="grading", worker=worker, claimed_at=now, tries=Submission.tries + 1))
            if won.rowcount != 1:
                continue
            sub = db.get(Submission, oldest)
            return Claimed(sub.id, sub.student.login, sub.notebook, sub.attempt, sub.folder)


def finish(factory: sessionmaker, claimed: Claimed, result: SubmissionResult, worker: str,
           now: float | None = None) -> str:
    """Store ``result`` of ``claimed`` with its new state, in one transaction; returns the state.

    A grader failure (``result.infrastructure``) puts the hand-in back in the queue, until it
    has been tried ``MAX_TRIES`` times (then ``failed``: the student is told, and keeps the attempt).
    Only the worker that holds the hand-in can finish it.
    """
    now = time.time() if now is None else now
    with factory() as db, db.begin():
        sub = db.get(Submission, claimed.id)
        if sub is None or sub.state != "grading" or sub.worker != worker:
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
        for sub in subs:
            sub.worker, sub.claimed_at = None, None
            sub.state = "queued" if sub.tries < MAX_TRIES else "failed"
            if sub.state == "failed":
                sub.graded_at = now
        if subs:
            db.add(AuditEvent(at=now, actor="service", action="requeue", detail=json.dumps(
                {"submissions": [s.id for s in subs], "worker": worker,
                 "failed": [s.id for s in subs if s.state == "failed"]})))
        return sum(s.state == "queued" for s in subs)


def position(db: Session, sub: Submission) -> int | None:
    """1 for the next hand-in to be graded, 2 for the one after, ...; ``None`` unless queued."""
    if sub.state != "queued":
        return None
    return 1 + (db.scalar(select(func.count()).select_from(Submission).where(
        Submission.state == "queued", Submission.id < sub.id)) or 0)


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
