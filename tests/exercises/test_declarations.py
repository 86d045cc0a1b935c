"""The exercise declarations: every curriculum function is a task, and every known mistake is caught."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import reference
from exercises.catalog import EXERCISES
from exercises.checks import mistake_can_fail
from exercises.wire import encode

TASKS = [(ex, t) for ex in EXERCISES.values() for t in ex.tasks]


def test_tasks_are_the_reference_notebook_modules_graded_functions_in_order():
    """Notebook k's tasks are the functions in ``__all__`` of ``reference.NOTEBOOK_MODULES[k]``
    (the module named as the notebook, ``01_rigid_motion`` and ``reference.rigid_motion``), in order."""
    modules = []
    for name, ex in EXERCISES.items():
        owners = {t.reference.__module__ for t in ex.tasks}
        assert len(owners) == 1, f"{name}: its tasks' references come from {sorted(owners)}, not one module"
        module = sys.modules[owners.pop()]
        assert module.__name__ == f"reference.{name.split('_', 1)[1]}", name
        assert [t.name for t in ex.tasks] == list(module.__all__), name
        modules.append(module)
        for t in ex.tasks:
            assert getattr(reference, t.name) is t.reference, f"reference does not export {t.name}"
            assert t.name in reference.__all__
            assert t.points > 0
    assert modules == list(reference.NOTEBOOK_MODULES)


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
            caught += mistake_can_fail(task.compare, expected, wrong, **task.compare_options)
        assert caught > 0, f"{task.name}: no hidden case tells '{mistake.name}' from the right answer"


@pytest.mark.parametrize("ex,task", TASKS, ids=[t.name for _, t in TASKS])
def test_public_cases_exist_and_are_fixed(ex, task):
    """Two calls of ``public()`` give the same cases: labels, arguments and expected values
    (they are written into the notebook, so they must not change from one release to the next)."""
    def fixed(case):
        return case.label, encode(list(case.args)), encode(dict(case.kwargs)), encode(task.expected(case))

    a, b = task.public(), task.public()
    assert a and [fixed(c) for c in a] == [fixed(c) for c in b]
