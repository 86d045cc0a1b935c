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
    #: Cells an earlier grader left out (handed-out figure, try and check cells): found in old
    #: results only, which are graded again, never reused (:attr:`every_cell_ran`); every cell runs now.
    cells_not_needed: list[int] = field(default_factory=list)
    #: ``grader.kernels.versions.kernel_versions``: the Python, numpy, sympy and matplotlib the
    #: kernel ran, as installed in its environment (read by the grader, not told by the kernel);
    #: empty in a result written before they were recorded.
    kernel_versions: dict[str, str] = field(default_factory=dict)

    def to_json(self) -> dict:
        out = {"cells_run": self.cells_run, "cells_raised": list(self.cells_raised),
                "cells_timed_out": list(self.cells_timed_out),
                "cells_that_killed_the_kernel": list(self.cells_that_killed_the_kernel),
                "cells_skipped_over_budget": list(self.cells_skipped_over_budget), "restarts": self.restarts,
                "output_dropped": self.output_dropped, "killed_for_memory": self.killed_for_memory,
                "memory_guard": self.memory_guard, "isolation": self.isolation, "limits": self.limits}
        if self.cells_not_needed:  # an old result is written back as it was
            out["cells_not_needed"] = list(self.cells_not_needed)
        if self.kernel_versions:  # a result written before they were recorded is written back as it was
            out["kernel_versions"] = dict(self.kernel_versions)
        return out

    @property
    def every_cell_ran(self) -> bool:
        """Whether every cell of the notebook ran (earlier graders left some out)."""
        return not self.cells_not_needed

    @classmethod
    def from_json(cls, d: dict) -> RunLog:
        return cls(**{k: d[k] for k in cls.__dataclass_fields__ if k in d})


@dataclass(frozen=True)
class Late:
    """A hand-in after its deadline, taken in the late window: how late, and what it cost.

    The result's ``score`` is what the attempt earns now, ``score_before`` times one less the
    ``penalty``; the tasks keep the scores the grading gave them.
    """

    #: How long after the student's deadline it was handed in.
    seconds: float
    #: The share of the score taken off (0 to 1).
    penalty: float
    #: The score the grading gave, before the penalty.
    score_before: float

    def to_json(self) -> dict:
        return {"seconds": self.seconds, "penalty": self.penalty, "score_before": self.score_before}

    @classmethod
    def from_json(cls, d: dict) -> Late:
        return cls(float(d["seconds"]), float(d["penalty"]), float(d["score_before"]))


@dataclass(frozen=True)
class SubmissionResult:
    """One submitted notebook, graded or not (``error`` says why not).

    ``infrastructure`` marks a result the grader itself could not produce (no kernel could
    start, a worker died): it is shown and written, and kept as the gradebook's latest for its
    notebook (so no output shows an earlier file's grade instead), but never reused, so the next
    run grades that submission again. It is not part of the JSON.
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
    #: Set when the hand-in came after its deadline (``jgrade serve``'s late window): ``score`` is after the penalty.
    late: Late | None = None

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
        if self.late is not None:
            out["late"] = self.late.to_json()
        return out

    @classmethod
    def from_json(cls, d: dict) -> SubmissionResult:
        run, late = d.get("run"), d.get("late")
        return cls(d["student"], d["notebook"], d.get("score", 0.0), d.get("max_score", 0.0),
                   [TaskResult.from_json(t) for t in d.get("tasks", [])], d.get("error"), d.get("seed"),
                   d.get("grader_version", ""), d.get("attempt", ""), RunLog.from_json(run) if run else None,
                   late=Late.from_json(late) if late else None)


def kernel_versions_changed(old: SubmissionResult | None, new: SubmissionResult) -> str | None:
    """What changed in the kernel's versions since ``old`` was graded, in a sentence; ``None`` when
    nothing did, or when either result does not say (no kernel ran, or it was written before the
    versions were recorded).

    A regrade draws the same cases and expected values from the same secret, but a new numpy or
    SymPy can still change what the same answer computes: this names what to look at when a
    grade moved.

    Examples
    --------
    >>> def graded(**versions):
    ...     return SubmissionResult("ada", "01_rigid_motion", 4.0, 4.0, run=RunLog(kernel_versions=versions))
    >>> before = graded(python="3.11.7", numpy="2.4.6", sympy="1.14.0", matplotlib="3.11.2")
    >>> kernel_versions_changed(before, graded(python="3.11.7", numpy="2.5.0", sympy="1.15.0", matplotlib="3.11.2"))
    'graded before with other kernel versions: numpy 2.4.6 -> 2.5.0, sympy 1.14.0 -> 1.15.0'
    >>> kernel_versions_changed(before, graded(python="3.11.7", numpy="2.4.6", sympy="1.14.0"))
    'graded before with other kernel versions: matplotlib 3.11.2 -> none'
    >>> kernel_versions_changed(before, before) is None, kernel_versions_changed(None, before) is None
    (True, True)
    >>> unrecorded = SubmissionResult("ada", "01_rigid_motion", 4.0, 4.0, run=RunLog())
    >>> kernel_versions_changed(unrecorded, before) is None
    True
    """
    was = old.run.kernel_versions if old is not None and old.run is not None else {}
    now = new.run.kernel_versions if new.run is not None else {}
    changed = [f"{name} {was.get(name, 'none')} -> {now.get(name, 'none')}" for name in dict.fromkeys([*was, *now])
               if was.get(name) != now.get(name)]
    if not was or not now or not changed:
        return None
    return "graded before with other kernel versions: " + ", ".join(changed)
