"""The batch's progress line on the terminal: how many graded, how many could not be, and when it ends.

The line is a :mod:`tqdm` bar: it redraws itself in place, estimates the time left from the
submissions graded in this run (reused ones are counted as done from the start, not as fast), and
ends with a line break when closed.
"""

from __future__ import annotations

from tqdm import tqdm

from grader.results import SubmissionResult
from grader.untrusted import one_line

#: What the line shows: the bar, graded of all, how many could not be graded (the description), when
#: it ends, and after a comma the last student/notebook (the postfix).
BAR_FORMAT = "[{bar:24}] {n_fmt}/{total_fmt} graded · {desc} · ETA {remaining}{postfix}"
#: How much of the last student/notebook is shown.
LAST_CHARS = 40


class _Bar(tqdm):
    """A bar without tqdm's monitor thread: the batch forks worker processes, and a thread in the
    parent at a fork is one more thing to go wrong."""

    monitor_interval = 0


class Progress:
    """The progress line of a batch of ``total`` submissions, ``already`` of them reused.

    Parameters
    ----------
    total : int
        Submissions in the batch.
    already : int
        Those already done (reused from the gradebook) when grading starts.
    stream : text stream or None
        Where the line is drawn; ``None`` draws nothing.

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> bar = Progress(3, 1, out)
    >>> bar.step(SubmissionResult("ada", "01_rigid_motion", 0.0, 4.0, [], error="not a notebook"))
    >>> bar.close()
    >>> line = out.getvalue().split("\\r")[-1]
    >>> "2/3 graded" in line, "1 could not be graded" in line, "ada/01_rigid_motion" in line
    (True, True, True)
    """

    def __init__(self, total: int, already: int, stream):
        self.count, self.errors = already, 0  # kept here too: a disabled bar counts nothing
        self._bar = _Bar(total=total, initial=already, file=stream, disable=stream is None, bar_format=BAR_FORMAT,
                         desc=self._errors_text(), ascii=".#", smoothing=0, mininterval=0.2)

    def step(self, result: SubmissionResult) -> None:
        """Count one more submission done, ``result`` its result."""
        self.count += 1
        self.errors += not result.graded
        self._bar.set_description_str(self._errors_text(), refresh=False)
        self._bar.set_postfix_str(one_line(f"{result.student}/{result.notebook}", LAST_CHARS), refresh=False)
        self._bar.update(1)

    def _errors_text(self) -> str:
        return f"{self.errors} could not be graded"

    def close(self) -> None:
        """Draw the line a last time and end it."""
        self._bar.close()
