"""Where one student stands on each notebook: the rows of their own page and of the instructor's
page of them.

Read in three queries whatever the class and the queue (the student's hand-ins, their grants,
the queue ahead of their queued ones), then worked out by the same rules the service enforces:
the window a deadline and grants of time give (``deadlines.window_with``), the attempts left
(``queue.allowance_of``), the place in line (``queue.positions``), the attempt that counts
(``publish.counted``). Students' pages refresh themselves while a hand-in waits, so this is
what the service does most often under load: read with a query for each notebook and each
place in line, a page's rows took 8.6 ms of CPU with 300 students' 1,800 hand-ins queued; read
this way 3.7 ms (one run each, on a loaded machine).
"""

from __future__ import annotations

from dataclasses import dataclass

from sqlalchemy import select
from sqlalchemy.orm import Session

from exercises.catalog import EXERCISES

from grader.service import deadlines, queue
from grader.service.bucket import Allowance
from grader.service.deadlines import Window
from grader.service.models import Grant, Submission
from grader.service.publish import counted
from grader.service.settings import Policy, Settings


@dataclass(frozen=True)
class NotebookStanding:
    """One notebook of one student's, at ``now``."""

    name: str
    title: str
    max_score: float
    policy: Policy
    #: The deadline and late window, moved by the student's grants of time.
    window: Window
    #: ``open``, ``late`` or ``closed`` at ``now``.
    standing: str
    #: What each graded attempt earns, its late penalty taken off, by attempt id.
    earned: dict[int, float | None]
    #: The attempt that is the grade, if any.
    counted: Submission | None
    allowance: Allowance
    #: Every attempt, the latest first, with its place in line when it is queued.
    attempts: list[tuple[Submission, int | None]]
    grants: list[Grant]
    now: float


def of_student(db: Session, settings: Settings, student_id: int, now: float) -> list[NotebookStanding]:
    """Every notebook of the course, in order, as ``student_id`` stands on it at ``now``."""
    subs = db.scalars(select(Submission).where(Submission.student_id == student_id)
                      .order_by(Submission.notebook, Submission.attempt.desc())).all()
    grants = db.scalars(select(Grant).where(Grant.student_id == student_id).order_by(Grant.id)).all()
    places = queue.positions(db, subs)
    rows = []
    for name, exercise in EXERCISES.items():
        policy = settings.policy(name)
        mine = [s for s in subs if s.notebook == name]
        given = [g for g in grants if g.notebook == name]
        win = deadlines.window_with(policy, given)
        rows.append(NotebookStanding(
            name=name, title=exercise.title, max_score=exercise.max_score, policy=policy, window=win,
            standing=win.standing(now),
            earned={s.id: deadlines.earned_score(s.score, s.received_at, win) for s in mine},
            counted=counted(mine, policy.counts, win), allowance=queue.allowance_of(policy, mine, given, now),
            attempts=[(s, places.get(s.id)) for s in mine], grants=given, now=now))
    return rows
