"""One submission's grading as a batch runs it: whatever goes wrong costs that submission only.

The same job runs in this process, in a pool worker (:mod:`grader.batch.local`) and on a Dask
worker (:mod:`grader.batch.cluster`), so a result does not depend on where it was graded.
"""

from __future__ import annotations

import time

from grader import pipeline
from grader.options import Options
from grader.results import SubmissionResult
from grader.submissions import Submission, max_for


def grade_job(sub: Submission, name: str, secret: bytes, options: Options) -> SubmissionResult:
    """Grade ``sub`` (whose result is called ``name``); a failure of the grader is a result too."""
    try:
        return pipeline.grade_notebook(sub.path, sub.student, secret, options)
    except RuntimeError as exc:  # no kernel could run it: an infrastructure failure, not cached
        return failed(sub, name, f"no kernel could run it: {exc}")
    except Exception as exc:  # noqa: BLE001 - whatever one submission does to the grader costs only that submission
        return failed(sub, name, f"the grader failed on this submission ({type(exc).__name__}: {str(exc)[:200]})")


def timed_job(sub: Submission, name: str, secret: bytes, options: Options) -> tuple[SubmissionResult, float]:
    """``grade_job`` and the seconds it took (what the pool's order learns from)."""
    start = time.perf_counter()
    result = grade_job(sub, name, secret, options)
    return result, time.perf_counter() - start


def worker_failed(sub: Submission, name: str, exc: BaseException) -> SubmissionResult:
    """The result of a submission whose worker died or failed while grading it."""
    return failed(sub, name, f"the grader's worker failed on this submission: {type(exc).__name__}: {exc}")


def failed(sub: Submission, name: str, error: str) -> SubmissionResult:
    """The result of a submission the grader itself could not grade (not stored in the gradebook)."""
    return SubmissionResult.refused(sub.student, name, max_for(sub.path), error, infrastructure=True)
