"""A submission's hidden cases: drawn from the student's seed, with their expected and known-wrong values.

Planned in the grader's process (in a thread, while the kernel starts and runs the notebook);
only a case's ``wire`` (its arguments, encoded) ever enters the kernel, and only at the calls.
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
    case: Case
    expected: Any
    mistakes: list[tuple[str, str, Any]]  # (name, hint, wrong value) of the known mistakes wrong here
    wire: dict  # what is sent into the kernel
    #: Where a comparison draws its own test points (SymPy answers): from the student's seed,
    #: so that no one can know them in advance.
    seed: int = 0
    #: The generic wrong answers (transposed, negated, in the other frame...) wrong here, as
    #: ``(name, hint, value)``; none named like a known mistake.
    generic: list[tuple[str, str, Any]] = field(default_factory=list)


def plan(exercise: Exercise, secret: bytes, student: str, options: Options) -> dict[str, list[PlannedCase]]:
    """Draw every task's hidden cases and compute their expected and known-wrong values.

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
            expected = task.expected(case)
            wrong = [(m.name, m.hint, value) for m, value in task.known_wrong(case, expected)]
            wire = {"args": encode(list(case.args)), "kwargs": encode(dict(case.kwargs))}
            items.append(PlannedCase(case, expected, wrong, wire, int(seed), _generic(task, case, expected)))
        planned[task.name] = items
    return planned


def _generic(task: Task, case: Case, expected: Any) -> list[tuple[str, str, Any]]:
    """The generic wrong answers of a case that differ from ``expected``, none named like a known mistake."""
    try:
        names = list(inspect.signature(task.reference).parameters)
    except (TypeError, ValueError):
        names = None
    declared = {m.name for m in task.mistakes}
    return [g for g in generic_hypotheses(task.compare, expected, case.args, names, **task.compare_options)
            if g[0] not in declared]


def hypotheses(task: Task, planned: PlannedCase) -> list[tuple[str, str, Any]]:
    declared = {name for name, _, _ in planned.mistakes}
    return list(planned.mistakes) + [g for g in planned.generic if g[0] not in declared]
