"""The harness and the judge without a kernel: every task's right answer passes, and every known
mistake is judged wrong on its own task and named.

The harness is the very source sent into kernels, run here in-process with a stand-in for
IPython's display publisher, so the values cross the same JSON boundary as in grading.
"""

from __future__ import annotations

import numpy as np
import pytest

from exercises.catalog import EXERCISES
from grader.judging import codec
from grader.kernels.session import call_in_process
from grader.options import Options
from grader.judging.cases import plan
from grader.judging.verdicts import judge, name_task

TASKS = [(ex, t) for ex in EXERCISES.values() for t in ex.tasks]


def run_harness(user_ns: dict, name: str, wire: list[dict], call_timeout: float = 5.0) -> list[dict]:
    return call_in_process(user_ns, name, wire, max_value_bytes=Options().max_value_bytes, call_timeout=call_timeout)


@pytest.fixture(scope="module")
def plans():
    options = Options(cases={"jacobian_by_differentiation": 4, "jacobian_determinant": 5, "singular_conditions": 5})
    return {ex.name: plan(ex, b"s" * 32, "student-1", options) for ex in EXERCISES.values()}


@pytest.mark.parametrize("ex,task", TASKS, ids=[t.name for _, t in TASKS])
def test_the_reference_passes_and_each_mistake_is_named(plans, ex, task):
    planned = plans[ex.name][task.name]
    wire = [p.wire for p in planned]
    sent = run_harness({task.name: task.reference}, task.name, wire)
    assert [s["index"] for s in sent] == list(range(len(planned)))
    verdicts = [judge(task, planned[s["index"]], s) for s in sent]
    assert {v.status for v in verdicts} == {"passed"}, [v.message for v in verdicts if v.status != "passed"][:2]
    for mistake in task.mistakes:
        sent = run_harness({task.name: mistake.answer}, task.name, wire)
        verdicts = name_task(task, planned, [judge(task, planned[s["index"]], s) for s in sent])
        wrong = [v for v in verdicts if v.status != "passed"]
        assert wrong, f"{task.name}: '{mistake.name}' passes every hidden case"
        assert any(v.mistake == mistake.name for v in wrong), (mistake.name, [(v.status, v.mistake, v.message) for v in wrong][:3])


def test_statuses_for_broken_answers():
    ex = EXERCISES["01_rigid_motion"]
    task = ex.task("skew")
    planned = plan(ex, b"s" * 32, "s", Options(cases={"skew": 3}))["skew"]
    wire = [p.wire for p in planned]

    def status_of(func, ns_name="skew"):
        sent = run_harness({ns_name: func} if func is not None else {}, "skew", wire, call_timeout=0.5)
        return [judge(task, planned[s["index"]], s) for s in sent]

    assert {v.status for v in status_of(None)} == {"missing"}
    assert {v.status for v in status_of(42)} == {"missing"}
    assert {v.status for v in status_of(lambda w: 1 / 0)} == {"raised"}
    assert "ZeroDivisionError" in status_of(lambda w: 1 / 0)[0].message

    def hang(w):
        while True:
            pass

    hung = status_of(hang)
    assert [v.status for v in hung] == ["timeout"] * 3
    assert "not run" in hung[2].message  # after two timeouts the rest are not tried
    assert {v.status for v in status_of(lambda w: (x for x in w))} == {"bad_output"}
    assert {v.status for v in status_of(lambda w: object())} == {"bad_output"}
    assert {v.status for v in status_of(lambda w: np.full((3, 3), np.nan))} == {"wrong"}
    assert {v.status for v in status_of(lambda w: "skew")} == {"wrong"}
    huge = status_of(lambda w: np.zeros(10_000_000))
    assert {v.status for v in huge} == {"bad_output"} and "too large" in huge[0].message
    class Sneaky:  # claims to equal anything, and to be an array
        def __eq__(self, other):
            return True

        def __array__(self, dtype=None, copy=None):
            return np.eye(3)

    assert {v.status for v in status_of(lambda w: Sneaky())} == {"bad_output"}
    assert {v.status for v in status_of(lambda w: float("inf"))} == {"wrong"}
    assert {v.status for v in status_of(lambda w: [[1, 2], [3]])} == {"wrong"}  # ragged
    # an ndarray subclass and a list of lists are graded by value
    class Sub(np.ndarray):
        pass

    from reference import skew
    assert {v.status for v in status_of(lambda w: skew(w).view(Sub))} == {"passed"}
    assert {v.status for v in status_of(lambda w: skew(w).tolist())} == {"passed"}


def test_decoder_refuses_what_is_not_whitelisted():
    for bad in (
        {"_type": "sympy", "tree": ["__import__", ["Symbol", "os"]]},
        {"_type": "sympy", "tree": ["Symbol", "q1; import os"]},
        {"_type": "sympy", "tree": ["Pow", ["Integer", "10"], ["Integer", "100000"]]},
        {"_type": "sympy", "tree": ["Integer", "9" * 200]},
        {"_type": "pickle", "data": "gASV"},
        {"_type": "ndarray", "shape": [2], "data": [1.0]},
        {"_type": "ndarray", "shape": [1], "data": ["__import__('os')"]},
    ):
        with pytest.raises(codec.DecodeError):
            codec.decode(bad)
    deep = ["Symbol", "q1"]
    for _ in range(500):
        deep = ["sin", deep]
    with pytest.raises(codec.DecodeError):
        codec.decode({"_type": "sympy", "tree": deep})
    import sympy as sp

    q1 = sp.Symbol("q1")
    assert codec.decode({"_type": "sympy", "tree": ["Mul", ["Integer", "2"], ["sin", ["Symbol", "q1"]]]}) == 2 * sp.sin(q1)


def test_known_wrong_values_are_worked_out_only_for_a_task_with_a_wrong_answer():
    """Planning leaves a case's known-wrong values for later (they were half of its time): a task
    whose answers all pass never works them out; a wrong answer gets them, and its mistake named."""
    import dataclasses

    from exercises.spec import Exercise, Mistake

    ex = EXERCISES["03_explicit_jacobian"]
    task = ex.task("basic_jacobian")
    worked: list[str] = []

    def counted(m: Mistake) -> Mistake:
        def wrong(*args, **kwargs):
            worked.append(m.name)
            return m.wrong(*args, **kwargs)
        return Mistake(m.name, m.hint, wrong)

    watched = dataclasses.replace(task, mistakes=tuple(counted(m) for m in task.mistakes))
    planned = plan(Exercise(ex.name, ex.title, (watched,)), b"s" * 32, "student-1", Options())[task.name]
    assert not worked  # planning itself works out none of them
    wire = [p.wire for p in planned]

    right = [judge(watched, planned[s["index"]], s) for s in run_harness({task.name: task.reference}, task.name, wire)]
    assert {r.status for r in name_task(watched, planned, right)} == {"passed"}
    assert not worked

    mistake = task.mistakes[0]
    sent = run_harness({task.name: mistake.wrong}, task.name, wire)
    named = name_task(watched, planned, [judge(watched, planned[s["index"]], s) for s in sent])
    assert worked and {r.mistake for r in named if r.status == "wrong"} == {mistake.name}


def test_working_out_the_known_wrong_values_leaves_every_case_as_it_was():
    """The known-wrong values are worked out after the calls now, from the same case objects the
    wire was encoded from and that judging reads (``findings``, ``ruled_out``): no known mistake or
    generic wrong answer may change a case's arguments in place, or expected values, in any task."""
    from exercises.wire import encode

    options = Options(cases={"jacobian_by_differentiation": 4, "jacobian_determinant": 5, "singular_conditions": 5})
    for ex in EXERCISES.values():
        planned = plan(ex, b"w" * 32, "student-2", options)  # its own: none worked out yet
        for task in ex.tasks:
            for p in planned[task.name]:
                before = (encode(list(p.case.args)), encode(dict(p.case.kwargs)), encode(p.expected))
                p.work_out()
                assert (encode(list(p.case.args)), encode(dict(p.case.kwargs)), encode(p.expected)) == before, \
                    f"{task.name}: {p.case.label}"
                assert before[:2] == (p.wire["args"], p.wire["kwargs"])
