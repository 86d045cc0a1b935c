"""The batch's progress: how many graded, how many could not be, and when it ends.

On a terminal it is a :mod:`tqdm` bar that redraws itself in place; anywhere else (a pipe, a log
file, a CI job) it is plain lines, one each time another twentieth of the batch is done and one
at the end, with no carriage returns. The time left is said only once a few submissions have
been graded in this run, from the pace since the first of them (the first pays for starting
kernels; reused ones are done from the start and say nothing of the pace).
"""

from __future__ import annotations

import time

from tqdm import tqdm

from grader.results import SubmissionResult
from grader.untrusted import one_line

#: What the terminal's line shows: the bar, graded of all, how many could not be graded and when
#: it ends (the description), and after a comma the last student/notebook (the postfix).
BAR_FORMAT = "[{bar:24}] {n_fmt}/{total_fmt} graded · {desc}{postfix}"
#: How much of the last student/notebook is shown.
LAST_CHARS = 40
#: Submissions graded in this run before the time left is estimated.
GRADED_BEFORE_ETA = 3
#: Plain lines: one each time this share of the batch more is done.
LINE_EVERY = 1 / 20


class _Bar(tqdm):
    """A bar without tqdm's monitor thread: the batch forks worker processes, and a thread in the
    parent at a fork is one more thing to go wrong."""

    monitor_interval = 0


def time_left(graded_at: list[float], left: int) -> str:
    """The time left, as a person says it, from when each submission of this run was graded;
    ``""`` until :data:`GRADED_BEFORE_ETA` have been.

    Examples
    --------
    >>> time_left([0.0, 1.0], 10)
    ''
    >>> time_left([5.0, 6.0, 7.0], 30), time_left([0.0, 30.0, 60.0], 30), time_left([0.0, 1.0, 2.0], 0)
    ('about 30 s left', 'about 15 min left', '')
    """
    if len(graded_at) < GRADED_BEFORE_ETA or left <= 0:
        return ""
    pace = (graded_at[-1] - graded_at[0]) / (len(graded_at) - 1)  # seconds per submission, start-up left out
    seconds = pace * left
    if seconds < 90:
        return f"about {max(1, round(seconds))} s left"
    if seconds < 90 * 60:
        return f"about {round(seconds / 60)} min left"
    return f"about {seconds / 3600:.1f} h left"


class Progress:
    """The progress of a batch of ``total`` submissions, ``already`` of them reused.

    Parameters
    ----------
    total : int
        Submissions in the batch.
    already : int
        Those already done (reused from the gradebook) when grading starts.
    stream : text stream or None
        Where the progress goes; ``None`` says nothing. A terminal gets a bar drawn in place,
        anything else plain lines.
    clock : callable
        Seconds, for the time left (``time.monotonic``; a test passes its own).

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> bar = Progress(3, 1, out)
    >>> bar.step(SubmissionResult("ada", "01_rigid_motion", 0.0, 4.0, [], error="not a notebook"))
    >>> bar.close()
    >>> print(out.getvalue(), end="")
    2/3 graded · 1 could not be graded · last: ada/01_rigid_motion
    """

    def __init__(self, total: int, already: int, stream, clock=time.monotonic):
        self.total, self.count, self.errors = total, already, 0
        self._stream, self._clock, self._graded_at = stream, clock, []
        self._last, self._said = "", already
        self._bar = None
        if stream is not None and _is_terminal(stream):
            self._bar = _Bar(total=total, initial=already, file=stream, bar_format=BAR_FORMAT, desc=self._desc(),
                             ascii=".#", smoothing=0, mininterval=0.2)

    def step(self, result: SubmissionResult) -> None:
        """Count one more submission done, ``result`` its result."""
        self.count += 1
        self.errors += not result.graded
        self._graded_at.append(self._clock())
        self._last = one_line(f"{result.student}/{result.notebook}", LAST_CHARS)
        if self._bar is not None:
            self._bar.set_description_str(self._desc(), refresh=False)
            self._bar.set_postfix_str(self._last, refresh=False)
            self._bar.update(1)
        elif self._stream is not None and self.count - self._said >= max(1, round(self.total * LINE_EVERY)):
            self._line()

    def _desc(self) -> str:
        left = time_left(self._graded_at, self.total - self.count)
        return f"{self.errors} could not be graded" + (f" · {left}" if left else "")

    def _line(self) -> None:
        self._said = self.count
        print(f"{self.count}/{self.total} graded · {self._desc()} · last: {self._last}", file=self._stream, flush=True)

    def close(self) -> None:
        """Say the last count (a plain line only if it was not said yet) and end the bar's line."""
        if self._bar is not None:
            self._bar.close()
        elif self._stream is not None and self.count != self._said:
            self._line()


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False
