"""Judging a function in this process, as the public check and hidden grading judge it.

Shared by the tests of wrong answers and of right answers in other styles. Nothing here starts
a kernel: the checks cell runs in this process, and hidden cases go through the kernel's harness
(``call_in_process``) and the grader's judge.
"""

from __future__ import annotations

import contextlib
import functools
import io

import numpy as np

from exercises.catalog import EXERCISES
from exercises.wire import encode
from grader.course import cells
from grader.kernels.session import call_in_process
from grader.options import Options
from grader.judging.cases import PlannedCase
from grader.judging.verdicts import judge

TASKS = {t.name: t for ex in EXERCISES.values() for t in ex.tasks}
EXERCISE_OF = {t.name: ex for ex in EXERCISES.values() for t in ex.tasks}
#: The students (seeds) whose hidden cases every wrong answer must lose points on (fewer for the
#: symbolic tasks, whose comparisons cost the most).
SEEDS = range(3)
SYMBOLIC_SEEDS = range(3)
SYMBOLIC = ("jacobian_by_differentiation", "jacobian_determinant", "singular_conditions")

# The given cell of the notebooks (dh_transform, fk_all), as a student's code sees it.
GIVEN: dict = {}
exec(compile(cells.given_source(), "given", "exec"), GIVEN)  # noqa: S102 - the course's own given cell
dh_transform, fk_all = GIVEN["dh_transform"], GIVEN["fk_all"]


# --- how the public check and hidden grading judge a function ---------------------------------


@functools.lru_cache(maxsize=None)
def checks_module(exercise_name: str) -> dict:
    """The notebook's checks cell, executed in a fresh namespace (as in a student's kernel)."""
    ns: dict = {}
    exec(compile(cells.checks_source(EXERCISES[exercise_name]), "checks", "exec"), ns)  # noqa: S102
    return ns


def public_report(task_name: str, func) -> str:
    """What the check cell prints for ``func``; the cell fails (raises ``PublicCheckFailed``) exactly
    when the report is not a pass."""
    ns = checks_module(EXERCISE_OF[task_name].name)
    out = io.StringIO()
    failed = False
    with contextlib.redirect_stdout(out):
        try:
            ns["check"](task_name, func)
        except ns["_checks_"].PublicCheckFailed:
            failed = True
    assert failed is not out.getvalue().startswith("✓"), out.getvalue()
    return out.getvalue()


@functools.lru_cache(maxsize=None)
def planned(task_name: str, seed: int) -> tuple[PlannedCase, ...]:
    task = TASKS[task_name]
    out = []
    for case in task.hidden(np.random.default_rng(seed), task.k):
        wire = {"args": encode(list(case.args)), "kwargs": encode(dict(case.kwargs))}
        out.append(PlannedCase(case, task.expected(case), [], wire))
    return tuple(out)


def loses_a_hidden_case(task_name: str, seed: int, func) -> bool:
    """Whether grading takes a point off ``func`` on one student's hidden cases (one at a time,
    through the kernel's harness, stopping at the first case that is not passed)."""
    options = Options()
    for p in planned(task_name, seed):
        (raw,) = call_in_process({task_name: func}, task_name, [p.wire], max_value_bytes=options.max_value_bytes,
                                 call_timeout=options.call_timeout)
        if judge(TASKS[task_name], p, raw).status != "passed":
            return True
    return False
