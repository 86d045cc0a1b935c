"""Every default of the grader, in one frozen object. The command line only translates into it."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path


@dataclass(frozen=True)
class Options:
    """How a submission is graded.

    Attributes
    ----------
    cell_timeout : float
        Seconds a top-level notebook cell may run before it is interrupted.
    call_timeout : float
        Seconds one call of a student's function may take on one case.
    max_restarts : int
        Kernel restarts per submission before the remaining tasks score 0.
    cases : dict
        Hidden cases per task, overriding the task's own ``k`` (``{"basic_jacobian": 40}``).
    max_value_bytes : int
        Largest encoded return value of one call; a larger one is ``bad_output``.
    max_notebook_bytes : int
        Largest submission file that is graded at all.
    workers : int
        Submissions graded in parallel (0: one per core).
    force : bool
        Regrade even when the gradebook holds a result for the same content and grader version.
    kernel_name : str
        The Jupyter kernel that runs submissions.
    """

    cell_timeout: float = 60.0
    call_timeout: float = 10.0
    max_restarts: int = 3
    cases: dict[str, int] = field(default_factory=dict)
    max_value_bytes: int = 1_000_000
    max_notebook_bytes: int = 64 * 1024 * 1024
    workers: int = 0
    force: bool = False
    kernel_name: str = "python3"
    gradebook: Path | None = None

    def with_(self, **changes) -> "Options":
        return replace(self, **changes)


DEFAULT = Options()
