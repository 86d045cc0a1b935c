"""Deadlines: when a student may still hand in a notebook, and what a late attempt earns.

A notebook's policy may give a deadline, a late window after it and a penalty
(``course.toml``, :mod:`grader.service.settings`); an instructor's grants of time move one
student's deadline and late window later. A hand-in is *on time* up to the deadline, *late* in
the window after it, and refused after that. A late attempt earns its score less the penalty
(:func:`earned`), worked out from when it was handed in and the grants as they are now, so a
grant of time given after a late hand-in takes its penalty away, and every output of record
(the gradebook, ``grades.csv``, the feedback) is written again when one is given.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from sqlalchemy import select
from sqlalchemy.orm import Session

from grader.results import Late, SubmissionResult
from grader.service.models import Grant
from grader.service.settings import Policy

Standing = Literal["open", "late", "closed"]


@dataclass(frozen=True)
class Window:
    """One student's deadline of one notebook, with their grants of time in it."""

    #: Seconds since the epoch; ``None``: no deadline, hand-ins all term.
    deadline: float | None
    #: The end of the late window (the deadline itself when there is none).
    late_until: float | None
    penalty: float

    def standing(self, at: float) -> Standing:
        """Whether a hand-in at ``at`` is on time, late, or refused.

        >>> w = Window(100.0, 160.0, 0.5)
        >>> w.standing(100.0), w.standing(100.5), w.standing(160.0), w.standing(160.5)
        ('open', 'late', 'late', 'closed')
        >>> Window(None, None, 0.0).standing(1e12)
        'open'
        """
        if self.deadline is None or at <= self.deadline:
            return "open"
        return "late" if at <= self.late_until else "closed"


def window(policy: Policy, granted_seconds: float = 0.0) -> Window:
    """The window of ``policy`` moved ``granted_seconds`` later.

    >>> window(Policy(deadline=100.0, late_seconds=60.0, late_penalty=0.25), 10.0)
    Window(deadline=110.0, late_until=170.0, penalty=0.25)
    """
    if policy.deadline is None:
        return Window(None, None, 0.0)
    deadline = policy.deadline + granted_seconds
    return Window(deadline, deadline + policy.late_seconds, policy.late_penalty)


def window_of(db: Session, student_id: int, notebook: str, policy: Policy) -> Window:
    """``student_id``'s window of ``notebook``: the policy's, moved by every grant of time they have."""
    return window_with(policy, db.scalars(select(Grant).where(Grant.student_id == student_id,
                                                              Grant.notebook == notebook)).all())


def window_with(policy: Policy, grants: list[Grant]) -> Window:
    """The window of ``policy`` moved by the time of every one of ``grants`` (one student's, of
    one notebook)."""
    return window(policy, float(sum(g.seconds or 0.0 for g in grants)))


def earned_score(score: float | None, received_at: float, win: Window) -> float | None:
    """What a hand-in graded ``score`` earns, handed in at ``received_at``.

    >>> earned_score(8.0, 130.0, Window(100.0, 160.0, 0.25)), earned_score(8.0, 90.0, Window(100.0, 160.0, 0.25))
    (6.0, 8.0)
    """
    if score is None or win.standing(received_at) == "open":
        return score
    return round(score * (1.0 - win.penalty), 9)


def earned(result: SubmissionResult, received_at: float, win: Window) -> SubmissionResult:
    """``result`` as it counts: with its late penalty when it was handed in after the deadline.

    Examples
    --------
    >>> r = SubmissionResult("ada", "01_rigid_motion", 8.0, 10.0)
    >>> late = earned(r, 130.0, Window(100.0, 160.0, 0.25))
    >>> late.score, late.late
    (6.0, Late(seconds=30.0, penalty=0.25, score_before=8.0))
    >>> earned(r, 90.0, Window(100.0, 160.0, 0.25)) is r
    True
    """
    if win.standing(received_at) == "open" or not result.graded:
        return result.with_(late=None) if result.late is not None else result
    before = result.late.score_before if result.late is not None else result.score
    return result.with_(score=earned_score(before, received_at, win),
                        late=Late(received_at - win.deadline, win.penalty, before))


#: The window of a notebook with no deadline.
NO_DEADLINE = Window(None, None, 0.0)
