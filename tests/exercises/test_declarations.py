"""The exercise declarations: every curriculum function is a task, and every known mistake is caught."""

from __future__ import annotations

import numpy as np
import pytest

import reference
from exercises.catalog import EXERCISES
from exercises.checks import compare

TASKS = [(ex, t) for ex in EXERCISES.values() for t in ex.tasks]


def test_tasks_are_the_curriculum_functions_in_order():
    assert list(EXERCISES) == list(reference.GRADED)
    for name, ex in EXERCISES.items():
        assert tuple(t.name for t in ex.tasks) == reference.GRADED[name]
        for t in ex.tasks:
            assert t.reference is getattr(reference, t.name)
            assert t.points > 0


@pytest.mark.parametrize("ex,task", TASKS, ids=[t.name for _, t in TASKS])
def test_every_known_mistake_loses_on_some_hidden_case(ex, task):
    rng = np.random.default_rng(99)
    k = min(task.k, 10)
    cases = task.hidden(rng, k)
    assert len(cases) == k
    assert task.mistakes, f"{task.name} declares no known-wrong answers"
    for mistake in task.mistakes:
        caught = 0
        for case in cases:
            expected = task.expected(case)
            try:
                wrong = mistake.wrong(*case.args, **dict(case.kwargs))
            except Exception:  # noqa: BLE001 - a wrong answer that raises is caught too
                caught += 1
                continue
            caught += not compare(task.compare, expected, wrong, **task.compare_options)[0]
        assert caught > 0, f"{task.name}: no hidden case tells '{mistake.name}' from the right answer"


@pytest.mark.parametrize("ex,task", TASKS, ids=[t.name for _, t in TASKS])
def test_public_cases_exist_and_are_fixed(ex, task):
    a, b = task.public(), task.public()
    assert a and [c.label for c in a] == [c.label for c in b]
