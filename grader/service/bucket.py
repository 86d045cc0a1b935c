"""Attempts as a token bucket, worked out from the hand-ins themselves (no counter to drift).

The bucket starts full; each hand-in takes one attempt; one attempt comes back every refill
period, never more than the capacity saved up. An instructor's grant adds attempts on top of
the bucket, used only once the bucket is empty. Given the times of a student's hand-ins of one
notebook, :func:`attempts_left` says how many are left now and when the next one comes, so the
same history always gives the same answer, whatever clock the caller passes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from grader.service.settings import Policy


@dataclass(frozen=True)
class Allowance:
    """What a student may hand in of one notebook, now."""

    #: Attempts that may be handed in now (the bucket's whole ones and any granted ones left).
    left: int
    #: When one more attempt comes (seconds since the epoch), or ``None`` when the bucket is full.
    next_at: float | None
    capacity: int
    #: Granted attempts not used yet (counted in ``left``).
    granted_left: int = 0


def attempts_left(policy: Policy, handed_in: list[float], now: float, granted: int = 0) -> Allowance:
    """The allowance at ``now`` after hand-ins at the times ``handed_in`` (any order).

    Examples
    --------
    >>> p = Policy(capacity=2, refill_seconds=60.0)
    >>> attempts_left(p, [], 0.0)
    Allowance(left=2, next_at=None, capacity=2, granted_left=0)
    >>> attempts_left(p, [0.0, 1.0], 1.0)
    Allowance(left=0, next_at=60.0, capacity=2, granted_left=0)
    >>> attempts_left(p, [0.0, 1.0], 61.0).left, attempts_left(p, [0.0, 1.0], 121.0)
    (1, Allowance(left=2, next_at=None, capacity=2, granted_left=0))
    >>> attempts_left(p, [0.0, 1.0, 2.0], 2.0, granted=1)
    Allowance(left=0, next_at=60.0, capacity=2, granted_left=0)
    """
    rate = 1.0 / policy.refill_seconds
    tokens = float(policy.capacity)
    extra = granted
    last = None
    for at in sorted(handed_in):
        if last is not None:
            tokens = min(float(policy.capacity), tokens + (at - last) * rate)
        last = at
        if tokens >= 1.0 - 1e-9:
            tokens -= 1.0
        else:
            extra -= 1  # the service refuses a hand-in with nothing left; a grant's attempt paid for it
    if last is not None:
        tokens = min(float(policy.capacity), tokens + max(0.0, now - last) * rate)
    whole = int(math.floor(tokens + 1e-9))
    extra = max(0, extra)
    if whole >= policy.capacity:
        next_at = None
    else:
        since = last if last is not None else now
        gained_then = tokens - max(0.0, now - since) * rate  # the bucket right after the last hand-in
        next_at = round(since + (whole + 1 - gained_then) * policy.refill_seconds, 3)
    return Allowance(whole + extra, next_at, policy.capacity, extra)
