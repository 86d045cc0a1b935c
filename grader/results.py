"""What grading one submission gives: typed results, and their JSON (the result file, the gradebook).

One submission is one :class:`SubmissionResult`: its score, a :class:`TaskResult` per graded
function and, when its kernel ran, a :class:`RunLog`. ``to_json`` is the one place the format of
``<student>/<notebook>.json`` and of the gradebook's rows is written; ``from_json`` reads it
back. The key order is fixed, so that a regrade of an unchanged submission is byte-identical.

Examples
--------
>>> r = SubmissionResult.refused("ada", "01_rigid_motion", 4.0, "x.ipynb: the file is empty")
>>> r.to_json()["error"], r.graded
('x.ipynb: the file is empty', False)
>>> SubmissionResult.from_json(r.to_json()) == r
True
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from grader import __version__


@dataclass(frozen=True)
class FirstFailure:
    """The first case of a task that did not pass, as the student's feedback shows it."""

    #: 1-based, in the task's drawn order.
    case: int
    label: str
    #: The case's inputs, as shown to the student (JSON values).
    inputs: Any
    status: str
    message: str
    #: The mistake named for the task (``pipeline.name_task``), and its hint.
    mistake: str | None = None
    hint: str | None = None
    #: Whether the name is a generic diagnosis (transposed, negated, ...) rather than a declared mistake.
    diagnosis: bool = False

    def to_json(self) -> dict:
        out = {"case": self.case, "label": self.label, "inputs": self.inputs, "status": self.status,
               "message": self.message}
        if self.mistake:
            out["mistake"] = self.mistake
            out["hint"] = self.hint
            if self.diagnosis:
                out["diagnosis"] = True
        return out

    @classmethod
    def from_json(cls, d: dict) -> FirstFailure:
        return cls(d["case"], d["label"], d.get("inputs"), d["status"], d["message"], d.get("mistake"),
                   d.get("hint"), bool(d.get("diagnosis", False)))


@dataclass(frozen=True)
class TaskFeedback:
    """How a task's cases went: a count per status, the first failure, and the mistakes named."""

    statuses: dict[str, int]
    first_failure: FirstFailure | None = None
    #: Mistake name -> how many of the task's cases it was named on.
    mistakes: dict[str, int] = field(default_factory=dict)

    def to_json(self) -> dict:
        out: dict[str, Any] = {"statuses": dict(self.statuses)}
        if self.first_failure is not None:
            out["first_failure"] = self.first_failure.to_json()
        if self.mistakes:
            out["mistakes"] = dict(self.mistakes)
        return out

    @classmethod
    def from_json(cls, d: dict) -> TaskFeedback:
        first = d.get("first_failure")
        return cls(dict(d.get("statuses", {})), FirstFailure.from_json(first) if first else None,
                   dict(d.get("mistakes", {})))


@dataclass(frozen=True)
class TaskResult:
    """One graded function: its points, and how many of its hidden cases passed."""

    name: str
    score: float
    max_score: float
    passed: int
    total: int
    feedback: TaskFeedback

    @property
    def complete(self) -> bool:
        """Every case passed (and there was at least one)."""
        return self.total > 0 and self.passed == self.total

    def to_json(self) -> dict:
        return {"name": self.name, "score": self.score, "max_score": self.max_score, "passed": self.passed,
                "total": self.total, "feedback": self.feedback.to_json()}

    @classmethod
    def from_json(cls, d: dict) -> TaskResult:
        return cls(d["name"], d["score"], d["max_score"], d["passed"], d["total"],
                   TaskFeedback.from_json(d.get("feedback", {})))


@dataclass(frozen=True)
class RunLog:
    """What happened to the notebook in its kernel, and under which isolation and limits."""

    cells_run: int = 0
    #: Indices of the notebook's cells (0-based) that raised, timed out, killed the kernel, or
    #: were not run because the notebook had spent its time budget.
    cells_raised: list[int] = field(default_factory=list)
    cells_timed_out: list[int] = field(default_factory=list)
    cells_that_killed_the_kernel: list[int] = field(default_factory=list)
    cells_skipped_over_budget: list[int] = field(default_factory=list)
    restarts: int = 0
    output_dropped: bool = False
    killed_for_memory: bool = False
    #: ``cgroup v1``, ``cgroup v2`` or ``watchdog``: what held the kernel's memory.
    memory_guard: str | None = None
    #: ``sandbox.Isolation.summary()``: which isolation mechanisms held.
    isolation: dict | None = None
    #: ``pipeline.limits(options)``: the limits the kernel ran under.
    limits: dict = field(default_factory=dict)
    #: Handed-out cells, left as they were, that the graded run did not need, so did not run
    #: (figures, try cells, public checks: ``grader.course.needed``).
    cells_not_needed: list[int] = field(default_factory=list)

    def to_json(self) -> dict:
        return {"cells_run": self.cells_run, "cells_raised": list(self.cells_raised),
                "cells_timed_out": list(self.cells_timed_out),
                "cells_that_killed_the_kernel": list(self.cells_that_killed_the_kernel),
                "cells_skipped_over_budget": list(self.cells_skipped_over_budget), "restarts": self.restarts,
                "output_dropped": self.output_dropped, "killed_for_memory": self.killed_for_memory,
                "memory_guard": self.memory_guard, "isolation": self.isolation, "limits": self.limits,
                "cells_not_needed": list(self.cells_not_needed)}

    @classmethod
    def from_json(cls, d: dict) -> RunLog:
        return cls(**{k: d[k] for k in cls.__dataclass_fields__ if k in d})


@dataclass(frozen=True)
class SubmissionResult:
    """One submitted notebook, graded or not (``error`` says why not).

    ``infrastructure`` marks a result the grader itself could not produce (no kernel could
    start, a worker died): it is shown and written, but never stored in the gradebook, so the
    next run grades that submission again. It is not part of the JSON.
    """

    student: str
    notebook: str
    score: float
    max_score: float
    tasks: list[TaskResult] = field(default_factory=list)
    error: str | None = None
    #: The seed's public label (``seeds.seed_label``), never the seed.
    seed: str | None = None
    grader_version: str = __version__
    #: The attempt graded (a Gradescope submission id); empty for the first.
    attempt: str = ""
    run: RunLog | None = None
    infrastructure: bool = False

    @property
    def graded(self) -> bool:
        """Whether the notebook was graded (its tasks have scores); else ``error`` says why not."""
        return not self.error

    @classmethod
    def refused(cls, student: str, notebook: str, max_score: float, error: str, *, seed: str | None = None,
                attempt: str = "", infrastructure: bool = False) -> SubmissionResult:
        """A submission that was not graded, scoring 0, with the reason."""
        return cls(student, notebook, 0.0, max_score, [], error, seed, __version__, attempt,
                   infrastructure=infrastructure)

    def with_(self, **changes) -> SubmissionResult:
        return replace(self, **changes)

    def to_json(self) -> dict:
        out: dict[str, Any] = {"student": self.student, "notebook": self.notebook, "score": self.score,
                               "max_score": self.max_score, "tasks": [t.to_json() for t in self.tasks],
                               "error": self.error, "seed": self.seed, "grader_version": self.grader_version}
        if self.attempt:
            out["attempt"] = self.attempt
        if self.run is not None:
            out["run"] = self.run.to_json()
        return out

    @classmethod
    def from_json(cls, d: dict) -> SubmissionResult:
        run = d.get("run")
        return cls(d["student"], d["notebook"], d.get("score", 0.0), d.get("max_score", 0.0),
                   [TaskResult.from_json(t) for t in d.get("tasks", [])], d.get("error"), d.get("seed"),
                   d.get("grader_version", ""), d.get("attempt", ""), RunLog.from_json(run) if run else None)
