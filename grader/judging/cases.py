"""A submission's hidden cases: drawn from the student's seed, with their expected and known-wrong values.

Planned in the grader's process (in a thread, while the kernel starts and runs the notebook);
only a case's ``wire`` (its arguments, encoded) ever enters the kernel, and only at the calls.
A case's known-wrong values (its known mistakes' and the generic ones) are worked out the first
time they are asked for: only a task with a wrong answer needs them.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from typing import Any

from exercises.checks import generic_hypotheses
from exercises.wire import encode
from exercises.spec import Case, Exercise, Task

from grader.options import Options
from grader.seeds import rng_for


@dataclass
class PlannedCase:
    """One hidden case as planned: the case, its expected value, what goes into the kernel.

    ``mistakes`` and ``generic`` are worked out from ``task`` when first read, unless given: the
    values of a case's known mistakes and generic wrong answers, and their comparisons with
    ``expected``, were half of all planning (0.49 s of 1.02 s for one student's six notebooks),
    and they serve only to judge and name a wrong answer. A task whose answers all pass never
    reads them; a task with a wrong answer gets the same values as if they had been planned.
    """

    case: Case
    expected: Any
    #: ``(name, hint, wrong value)`` of the known mistakes wrong here; ``None``: not worked out yet.
    _mistakes: list[tuple[str, str, Any]] | None
    wire: dict  # what is sent into the kernel
    #: Where a comparison draws its own test points (SymPy answers): from the student's seed,
    #: so that no one can know them in advance.
    seed: int = 0
    #: ``(name, hint, value)`` of the generic wrong answers (transposed, negated, in the other
    #: frame...) wrong here, none named like a known mistake; ``None``: not worked out yet.
    _generic: list[tuple[str, str, Any]] | None = None
    #: The task the case is of, which works out what is not given; ``None``: nothing to work out.
    task: Task | None = field(default=None, repr=False)

    @property
    def mistakes(self) -> list[tuple[str, str, Any]]:
        """The known mistakes wrong on this case, as ``(name, hint, wrong value)``."""
        if self._mistakes is None:
            self._mistakes = ([] if self.task is None else
                              [(m.name, m.hint, value) for m, value in self.task.known_wrong(self.case, self.expected)])
        return self._mistakes

    @property
    def generic(self) -> list[tuple[str, str, Any]]:
        """The generic wrong answers wrong on this case, as ``(name, hint, value)``."""
        if self._generic is None:
            self._generic = [] if self.task is None else _generic(self.task, self.case, self.expected)
        return self._generic

    def work_out(self) -> None:
        """Work out ``mistakes`` and ``generic`` now (before a child process judges the case)."""
        self.mistakes, self.generic  # noqa: B018 - read for their side effect


def plan(exercise: Exercise, secret: bytes, student: str, options: Options) -> dict[str, list[PlannedCase]]:
    """Draw every task's hidden cases and compute their expected values (their known-wrong
    values are worked out when first asked for, see :class:`PlannedCase`).

    The cases come from the student's seed (and the attempt, ``options.attempt``) and are put
    in an order drawn from it too: a case's position says nothing about its answer.
    """
    planned: dict[str, list[PlannedCase]] = {}
    for task in exercise.tasks:
        rng = rng_for(secret, student, exercise.name, task.name, options.attempt)
        k = options.cases.get(task.name, task.k)
        cases = task.hidden(rng, k)
        order = rng.permutation(len(cases))
        seeds = rng.integers(0, 2**62, size=len(cases))
        items = []
        for j, seed in zip(order, seeds):
            case = cases[int(j)]
            wire = {"args": encode(list(case.args)), "kwargs": encode(dict(case.kwargs))}
            items.append(PlannedCase(case, task.expected(case), None, wire, int(seed), None, task))
        planned[task.name] = items
    return planned


def argument_names(task: Task) -> list[str] | None:
    """The names of the task's arguments (its reference's parameters), for the words of a diagnosis."""
    try:
        return list(inspect.signature(task.reference).parameters)
    except (TypeError, ValueError):
        return None


def _generic(task: Task, case: Case, expected: Any) -> list[tuple[str, str, Any]]:
    """The generic wrong answers of a case that differ from ``expected``, none named like a known mistake."""
    declared = {m.name for m in task.mistakes}
    return [g for g in generic_hypotheses(task.compare, expected, case.args, argument_names(task),
                                          **task.compare_options)
            if g[0] not in declared]


def hypotheses(task: Task, planned: PlannedCase) -> list[tuple[str, str, Any]]:
    declared = {name for name, _, _ in planned.mistakes}
    return list(planned.mistakes) + [g for g in planned.generic if g[0] not in declared]
