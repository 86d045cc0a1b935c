"""The right answers in other styles (``samples/answer_styles/``) are right, and there are enough.

Every task has at least four, each a student's answer cell of its own. Each must pass its public
check ("✓") and keep every hidden point of a student, judged as in grading. They are the honest
students of the similarity tests (``tests/similarity/``), the demo and the benchmark: a style
that is wrong there would be a wrong answer taken for an honest one.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from exercises.catalog import EXERCISES
from grader.course.styles import answer_styles, disguised

from in_process import GIVEN, SYMBOLIC, loses_a_hidden_case, public_report

STYLES = answer_styles()
CASES = [(nb, task, style) for nb, tasks in STYLES.items() for task, styles in tasks.items() for style in styles]


def function_of(notebook: str, task: str, source: str):
    """The function ``source`` defines, run as a notebook cell: ``np``, ``sp``, the given helpers and
    the reference's functions for the notebook's other tasks (an answer may call them) in scope."""
    ns = {"np": np, "sp": sp, **{k: v for k, v in GIVEN.items() if not k.startswith("__")}}
    ns.update({t.name: t.reference for t in EXERCISES[notebook].tasks if t.name != task})
    exec(compile(source, f"<{task} answer>", "exec"), ns)  # noqa: S102 - the project's own sample answers
    return ns[task]


def test_every_task_has_four_styles():
    assert sorted(STYLES) == sorted(EXERCISES)
    for notebook, exercise in EXERCISES.items():
        assert sorted(STYLES[notebook]) == sorted(t.name for t in exercise.tasks), notebook
        for task in exercise.tasks:
            assert len(STYLES[notebook][task.name]) >= 4, task.name


@pytest.mark.parametrize("notebook,task,style", CASES, ids=[f"{t}-{s}" for _, t, s in CASES])
def test_a_style_passes_the_public_check_and_hidden_grading(notebook, task, style):
    func = function_of(notebook, task, STYLES[notebook][task][style])
    report = public_report(task, func)
    assert report.startswith("✓"), report
    assert not loses_a_hidden_case(task, 1, func), f"{style} loses hidden points on {task}"


@pytest.mark.parametrize("notebook,task,style", CASES, ids=[f"{t}-{s}" for _, t, s in CASES])
def test_a_disguised_copy_still_works(notebook, task, style):
    """The similarity tests' and the demo's copying student hands in working code: ``disguised``
    renames and reorders without changing what the function does."""
    if task in SYMBOLIC:
        pytest.skip("judged by the symbolic tests' styles themselves; too slow to judge twice")
    func = function_of(notebook, task, disguised(STYLES[notebook][task][style], seed=len(style)))
    report = public_report(task, func)
    assert report.startswith("✓"), report
