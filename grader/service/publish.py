"""The counted attempt of each student's notebook, written where ``jgrade report`` and ``export`` read.

``DIR/results`` is a results folder as ``jgrade grade`` writes it, through the same functions:
the gradebook (``Gradebook.store``: the counted attempt is the latest of its student and
notebook), the result file (``write_result``), ``grades.csv`` (``write_grades_csv``) and the
student's ``feedback.md`` and ``.html`` (``write_feedback``). Which attempt counts is the
course's setting: the last graded, or the best (of equal scores, the later).

The service's own database says what is graded (``finish`` commits the result first); this is
done after, and marked done (``Submission.published``), so a service killed in between does it
again at its next start (:func:`publish_pending`): writing the same counted attempt twice
changes nothing. One publisher at a time (a lock file), so that ``grades.csv`` is never
written from an older view of the gradebook over a newer one.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import time
from pathlib import Path

from sqlalchemy import select, update
from sqlalchemy.orm import sessionmaker

from exercises.catalog import EXERCISES

from grader.batch.run import gradebook_path
from grader.options import Options
from grader.outputs.feedback import write_feedback
from grader.outputs.gradebook import Gradebook, write_atomic, write_grades_csv, write_result
from grader.results import SubmissionResult
from grader.seeds import fingerprint
from grader.service.deadlines import NO_DEADLINE, Window, earned, earned_score, window_of
from grader.service.models import AuditEvent, Student, Submission
from grader.service.settings import Settings


def results_dir(course: Path) -> Path:
    """``DIR/results``: the course's results folder (``jgrade report DIR/results`` reads it)."""
    return Path(course) / "results"


def counted(subs: list[Submission], counts: str, win: Window = NO_DEADLINE) -> Submission | None:
    """The hand-in that is the grade, of one student's graded hand-ins of one notebook: the last,
    or the one that earns most (its late penalty taken off; of equal ones, the later)."""
    graded = [s for s in subs if s.state == "graded" and s.result is not None]
    if not graded:
        return None
    if counts == "last":
        return max(graded, key=lambda s: s.attempt)
    return max(graded, key=lambda s: (earned_score(s.score or 0.0, s.received_at, win), s.attempt))


def publish(factory: sessionmaker, course: Path, secret: bytes, settings: Settings, student_id: int,
            notebook: str) -> int:
    """Write the counted attempt of ``student_id``'s ``notebook`` into ``DIR/results`` (its result
    file, ``grades.csv``, the student's feedback); returns 1."""
    return _publish(factory, course, secret, settings, {(student_id, notebook)})


def publish_pending(factory: sessionmaker, course: Path, secret: bytes, settings: Settings) -> int:
    """Publish, in one round, every student's notebook with a graded hand-in not yet published;
    returns how many notebooks.

    A round opens the gradebook once and writes ``grades.csv`` once, and each student's feedback
    once: done once per hand-in it cost a share of grading that grew with the class (with 300
    students x 6 in the gradebook, 164-171 ms of CPU per hand-in published alone, 18 ms in rounds
    of 10). The service's publisher runs a round every few seconds; its start runs one for what a
    killed service left.
    """
    with factory() as db:
        pending = set(db.execute(select(Submission.student_id, Submission.notebook).where(
            Submission.state == "graded", Submission.published.is_(False)).distinct()).all())
    return _publish(factory, course, secret, settings, pending) if pending else 0


def _publish(factory: sessionmaker, course: Path, secret: bytes, settings: Settings,
             pairs: set[tuple[int, str]]) -> int:
    """Write the counted attempt (its late penalty taken off) of each (student id, notebook) of
    ``pairs``, then mark their graded hand-ins published.

    Only the hand-ins read graded at the start are marked (one graded meanwhile waits for the
    next round), and only after their files are written: a service killed in between writes them
    again at its next start, to the same effect.
    """
    out = results_dir(course)
    with _one_publisher(course):
        with factory() as db:  # read, and let go of the database before the files are written
            students = {sid for sid, _ in pairs}
            logins = dict(db.execute(select(Student.id, Student.login).where(Student.id.in_(students))).all())
            subs = [s for s in db.scalars(select(Submission).where(Submission.student_id.in_(students))).all()
                    if (s.student_id, s.notebook) in pairs]
            picks = []
            for student_id, notebook in sorted(pairs):
                policy = settings.policy(notebook)
                win = window_of(db, student_id, notebook, policy)
                pick = counted([s for s in subs if (s.student_id, s.notebook) == (student_id, notebook)],
                               policy.counts, win)
                if pick is not None:
                    picks.append((pick, win))
        book = Gradebook(gradebook_path(out, Options()))
        try:
            book.hold_secret(fingerprint(secret), matches_results=lambda r: True)
            book.note_students(sorted(logins.values()))
            for pick, win in picks:
                result = earned(SubmissionResult.from_json(json.loads(pick.result)), pick.received_at, win)
                book.store(result, pick.content_hash)
                write_result(out, result)
            latest = book.latest()
            write_grades_csv(out, book.students(), latest)
            for login in sorted(logins.values()):
                write_feedback(out, login, [r for r in latest if r.student == login])
        finally:
            book.close()
        with factory() as db, db.begin():
            seen = [s.id for s in subs if s.state == "graded"]
            db.execute(update(Submission).where(Submission.id.in_(seen)).values(published=True))
    return len(pairs)


def policies_published(course: Path) -> Path:
    """``DIR/.jgrade-published-policies.json``: the policies the results folder was last written under."""
    return Path(course) / ".jgrade-published-policies.json"


def republish_if_policies_changed(factory: sessionmaker, course: Path, secret: bytes, settings: Settings) -> int:
    """Write every graded notebook again when a policy that decides its grade (which attempt
    counts, the deadline, the late window or penalty) changed in ``course.toml`` since the
    results folder was written; returns how many were written (0 when nothing changed).

    The notebooks are marked unpublished first, so a service killed meanwhile does the rest at
    its next start; the policies are recorded only once every one is written.
    """
    now = {name: [p.counts, p.deadline, p.late_seconds, p.late_penalty]
           for name in EXERCISES for p in [settings.policy(name)]}
    record = policies_published(course)
    try:
        before = json.loads(record.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        before = None
    if before == now:
        return 0
    if before is not None:  # a first start has nothing written under other policies
        changed = [name for name in EXERCISES if before.get(name) != now[name]]
        with factory() as db, db.begin():
            db.execute(update(Submission).where(Submission.notebook.in_(changed), Submission.state == "graded")
                       .values(published=False))
            keys = ("counts", "deadline", "late_seconds", "late_penalty")
            db.add(AuditEvent(at=time.time(), actor="course.toml", action="policy", detail=json.dumps(
                {name: {"before": dict(zip(keys, before.get(name) or [None] * 4)), "now": dict(zip(keys, now[name]))}
                 for name in changed})))
    written = publish_pending(factory, course, secret, settings)
    write_atomic(record, json.dumps(now, sort_keys=True))
    return written


@contextlib.contextmanager
def _one_publisher(course: Path):
    with open(Path(course) / ".jgrade-publish.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
