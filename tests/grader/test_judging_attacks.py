"""Attacks on the judge itself, without a kernel: what a student who knows this repository tries.

Each test is an attack a security review carried out on an earlier version, where it raised a
grade or stalled the grader; here it must gain nothing. The harness runs in-process (the very
source sent into kernels), so values cross the same JSON boundary as in grading.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import pytest

from exercises.catalog import EXERCISES
from grader.judging import bounded, codec
from grader.gradescope.autograder import attempt_of
from grader.kernels.session import call_in_process
from grader.options import Options
from grader.judging.cases import plan
from grader.judging.verdicts import judge, judge_all
from grader.pipeline import _TaskCalls

SECRET = b"s" * 32


def run_harness(user_ns: dict, name: str, wire: list[dict]) -> list[dict]:
    return call_in_process(user_ns, name, wire, max_value_bytes=Options().max_value_bytes, call_timeout=5.0)


def verdicts_of(func, notebook: str, task_name: str, student: str = "mallory", options: Options = Options()):
    ex = EXERCISES[notebook]
    task = ex.task(task_name)
    items = plan(ex, SECRET, student, options)[task_name]
    sent = run_harness({task_name: func}, task_name, [p.wire for p in items])
    return task, items, [judge(task, items[s["index"]], s) for s in sent]


# --- case order gives nothing away ----------------------------------------------------------------


def _from_the_index(parity):
    """An answer read off the harness's loop counter, as the review did (case j singular when ...)."""

    def answer(*args, **kwargs):
        index = sys._getframe(1).f_locals.get("index", 0)
        return parity(index)

    return answer


@pytest.mark.parametrize("notebook,task_name,parity", [
    ("06_singularities", "is_singular", lambda j: j % 2 == 0),
    ("05_representations", "representation_singular", lambda j: (j // 4) % 2 == 0),
])
def test_a_bool_answer_read_off_the_case_index_is_no_better_than_a_guess(notebook, task_name, parity):
    rates = []
    for student in ("mallory", "oscar", "trudy", "eve"):
        _, _, verdicts = verdicts_of(_from_the_index(parity), notebook, task_name, student)
        rates.append(sum(v.status == "passed" for v in verdicts) / len(verdicts))
    assert max(rates) < 1.0 and np.mean(rates) < 0.8, rates


def test_each_students_cases_come_in_an_order_of_their_own():
    ex = EXERCISES["06_singularities"]
    orders = {tuple(p.case.tags for p in plan(ex, SECRET, s, Options())["is_singular"]) for s in ("a", "b", "c", "d")}
    assert len(orders) == 4


# --- one result per case ----------------------------------------------------------------------


class _StubSession:
    """A kernel that answers as a forger would: every call sends the same right result many times
    for the first case it is asked, then 'dies'; the grader restarts it and calls again."""

    def __init__(self, right_value, items):
        self.right, self.items = right_value, items
        self.calls = 0
        self.restarts = 0

    def call(self, name, wire, first):
        from grader.kernels.session import KernelLost

        self.calls += 1
        case = next(i for i, p in enumerate(self.items) if p.wire is wire[first])  # the case it was sent
        forged = [{"index": first, "status": "returned", "value": self.right(case)} for _ in range(5)]
        forged += [{"index": 10_000, "status": "returned", "value": self.right(0)},
                   {"index": -1, "status": "returned", "value": self.right(0)},
                   {"index": True, "status": "returned", "value": self.right(0)}]
        lost = KernelLost("kernel_died")
        lost.results = forged + [{"index": first + 1, "status": "kernel_died", "message": "died"}]
        raise lost

    def restart(self):
        self.restarts += 1

    def run_notebook(self):
        pass


def test_a_case_is_judged_once_however_often_its_result_is_sent():
    ex = EXERCISES["01_rigid_motion"]
    task = ex.task("skew")
    options = Options(cases={"skew": 10}, max_restarts=3)
    items = plan(ex, SECRET, "mallory", options)["skew"]
    from exercises.wire import encode

    session = _StubSession(lambda i: encode(task.reference(*items[i].case.args)), items)
    got: dict = {}
    _TaskCalls(session, task, items, got, options, time.monotonic() + 60, {}).run(None)
    assert sorted(got) == list(range(len(items)))  # one result per case, and only for cases asked
    passed = sum(r.status == "passed" for r in got.values())
    assert passed == session.calls  # one right answer per call made, however often it was sent
    assert passed < len(items)


class _LossyKernel:
    """A kernel whose function dies on one case, and whose last results before a death are lost
    with it (ipykernel sends results from a thread of its own, which dies with the process)."""

    def __init__(self, right_value, items, deadly):
        self.right, self.items, self.deadly = right_value, items, deadly
        self.restarts = 0

    def call(self, name, wire, first):
        from grader.kernels.session import KernelLost

        sent = []
        for k in range(first, len(wire)):
            case = next(i for i, p in enumerate(self.items) if p.wire is wire[k])
            if case == self.deadly:
                sent = sent[:1]  # all but the first result die with the kernel
                reached = first + len(sent)
                lost = KernelLost("kernel_died")
                lost.results = sent + [{"index": reached, "status": "kernel_died", "message": "died"}]
                raise lost
            sent.append({"index": k, "status": "returned", "value": self.right(case)})
        return sent

    def restart(self):
        self.restarts += 1

    def run_notebook(self):
        pass


def test_a_death_is_blamed_on_the_case_that_caused_it_though_the_last_results_died_with_the_kernel():
    """The case blamed used to be the first without a result, an innocent one when the kernel's
    last results were lost with it."""
    ex = EXERCISES["01_rigid_motion"]
    task = ex.task("skew")
    options = Options(cases={"skew": 10}, max_restarts=3)
    items = plan(ex, SECRET, "mallory", options)["skew"]
    from exercises.wire import encode

    session = _LossyKernel(lambda i: encode(task.reference(*items[i].case.args)), items, deadly=6)
    got: dict = {}
    _TaskCalls(session, task, items, got, options, time.monotonic() + 60, {}).run(None)
    assert {i: r.status for i, r in got.items() if r.status != "passed"} == {6: "kernel_died"}
    assert session.restarts == 2  # after the death that blamed no one, and after case 6's own


def test_once_the_submissions_time_budget_is_spent_no_kernel_is_restarted():
    """A notebook that kills its kernel on every case and takes long to re-run would cost
    restarts x (budget per run): past ``submission_seconds`` the rest is not tried."""
    ex = EXERCISES["01_rigid_motion"]
    task = ex.task("skew")
    options = Options(cases={"skew": 6}, max_restarts=3)
    items = plan(ex, SECRET, "mallory", options)["skew"]
    from exercises.wire import encode

    session = _StubSession(lambda i: encode(task.reference(*items[i].case.args)), items)
    got: dict = {}
    given_up, broken = _TaskCalls(session, task, items, got, options, time.monotonic() - 1, {}).run(None)
    assert session.restarts == 0 and session.calls == 1
    assert given_up is not None and given_up.status == "timeout" and "time budget" in given_up.message
    # one case passed (the forged result); the death blames no case (in a call of many cases, the
    # kernel's unsent results die with it), and the five others are not tried
    assert sorted(got) == list(range(6)) and sum(r.status == "timeout" for r in got.values()) == 5


# --- a new attempt draws new cases; feedback never shows a hidden expected value ----------------


def test_a_lookup_table_learned_on_one_attempt_gains_nothing_on_the_next():
    """The strongest leak there could be: every expected value of attempt 1's hidden cases (feedback
    shows none of them). A table of them, submitted again, is judged on attempt 2's cases, which
    are new: it scores nothing but on the boundary inputs every attempt has."""
    ex = EXERCISES["01_rigid_motion"]
    task = ex.task("skew")
    first = plan(ex, SECRET, "mallory", Options(attempt="1001"))["skew"]
    key = lambda w: tuple(np.round(np.asarray(w, dtype=float).ravel(), 9))  # noqa: E731
    table = {key(p.case.args[0]): np.asarray(p.expected).tolist() for p in first}

    def skew(w):
        return np.array(table.get(key(w), np.full((3, 3), 7.0)))

    again = plan(ex, SECRET, "mallory", Options(attempt="1001"))["skew"]
    assert [p.wire for p in again] == [p.wire for p in first]  # a regrade of an attempt is exact
    sent = run_harness({"skew": skew}, "skew", [p.wire for p in again])
    assert all(judge(task, again[s["index"]], s).status == "passed" for s in sent)  # the table works there
    second = plan(ex, SECRET, "mallory", Options(attempt="1002"))["skew"]
    sent = run_harness({"skew": skew}, "skew", [p.wire for p in second])
    passed = {s["index"] for s in sent if judge(task, second[s["index"]], s).status == "passed"}
    # only a boundary input every attempt shares (the zero vector, a unit axis) can be in both
    recurring = {i for i, p in enumerate(second) if key(p.case.args[0]) in table}
    assert passed <= recurring and len(recurring) <= len(second) // 5
    assert all(np.count_nonzero(np.asarray(second[i].case.args[0], dtype=float)) <= 1 for i in recurring)


def test_gradescope_attempts_are_submission_ids():
    assert attempt_of({"id": 4242, "users": []}) == "4242"
    assert attempt_of({"id": "../../x"}) == "" and attempt_of({}) == ""


@pytest.mark.parametrize("notebook,task_name", [
    ("01_rigid_motion", "skew"), ("04_jacobian_frames", "change_jacobian_frame"),
    ("06_singularities", "manipulability"), ("03_explicit_jacobian", "jacobian_by_differentiation"),
])
def test_hidden_feedback_never_shows_the_expected_value(notebook, task_name):
    ex = EXERCISES[notebook]
    task = ex.task(task_name)

    def near_miss(*args, **kwargs):
        value = task.reference(*args, **kwargs)
        if hasattr(value, "applyfunc"):
            return value.applyfunc(lambda e: e + 1)  # every entry off by one
        return np.asarray(value, dtype=float) * 1.5 + 0.25

    options = Options(cases={"jacobian_by_differentiation": 2})
    items = plan(ex, SECRET, "mallory", options)[task_name]
    sent = run_harness({task_name: near_miss}, task_name, [p.wire for p in items])
    for s in sent:
        v = judge(task, items[s["index"]], s)
        assert v.status == "wrong"
        expected = items[s["index"]].expected
        shown = [str(e) for e in expected] if hasattr(expected, "applyfunc") else \
            [f"{x:.6g}" for x in np.ravel(expected) if abs(x) > 1e-3]
        leaked = [e for e in shown if len(e) >= 5 and e in v.message]
        assert not leaked, (v.message, leaked)


# --- judging is bounded ------------------------------------------------------------------------


def _tower():
    ten = ["Integer", "10"]
    thousand = ["Integer", "1000"]
    return {"_type": "sympy", "tree": ["Pow", ["Pow", ["Pow", ten, thousand], thousand], thousand]}


def _huge_power():
    total = ["Add", *[["Symbol", f"a{k}"] for k in range(1, 9)]]
    return {"_type": "sympy", "tree": ["Pow", total, ["Integer", "1000"]]}


@pytest.mark.parametrize("value", [_tower(), _huge_power()], ids=["power-tower", "expanded-power"])
def test_an_answer_that_would_take_hours_to_judge_is_a_wrong_answer_within_its_bound(value):
    ex = EXERCISES["06_singularities"]
    task = ex.task("jacobian_determinant")
    options = Options(cases={"jacobian_determinant": 2}, judge_seconds=3)
    items = plan(ex, SECRET, "mallory", options)["jacobian_determinant"]
    raws = [{"index": i, "status": "returned", "value": value} for i in range(len(items))]
    start = time.monotonic()
    out = judge_all(task, items, raws, options)
    assert time.monotonic() - start < 4 * options.judge_seconds + 5
    assert sorted(out) == [0, 1] and {r.status for r in out.values()} == {"wrong"}


def test_the_right_sympy_answer_still_passes_under_the_bound():
    ex = EXERCISES["06_singularities"]
    task = ex.task("jacobian_determinant")
    options = Options(cases={"jacobian_determinant": 3})
    items = plan(ex, SECRET, "mallory", options)["jacobian_determinant"]
    sent = run_harness({"jacobian_determinant": task.reference}, "jacobian_determinant", [p.wire for p in items])
    out = judge_all(task, items, sent, options)
    assert {r.status for r in out.values()} == {"passed"}


def test_a_child_that_runs_out_of_memory_costs_its_item_only():
    def work(n):
        if n == 1:
            blob = bytearray(8 * 1024 ** 3)  # past the child's address space
            return len(blob)
        return n * 10

    out = bounded.run_bounded(work, [0, 1, 2], seconds=10, total_seconds=30, on_overrun=lambda n, why: why)
    assert out[0] == 0 and out[2] == 20 and "memory" in out[1]


def test_a_hung_item_is_killed_at_its_bound_and_the_rest_go_on():
    def work(n):
        if n == 0:
            while True:
                pass
        return n

    start = time.monotonic()
    out = bounded.run_bounded(work, [0, 1, 2], seconds=1, total_seconds=20, on_overrun=lambda n, why: "over")
    assert out == ["over", 1, 2] and time.monotonic() - start < 10


# --- the input must be left as it was --------------------------------------------------------------


def test_an_answer_that_changes_its_input_in_place_is_wrong():
    def point_velocity(v_a, omega, p, v_rel=None):
        v_a = v_a if isinstance(v_a, np.ndarray) else np.asarray(v_a, dtype=float)
        out = v_a  # the classic: no copy
        out += np.cross(omega, p)
        if v_rel is not None:
            out += np.asarray(v_rel, dtype=float)
        return out

    _, _, verdicts = verdicts_of(point_velocity, "01_rigid_motion", "point_velocity")
    array_cases = [v for v in verdicts if "in place" in v.message]
    assert array_cases and all(v.status == "wrong" for v in array_cases)
    assert "v_a" in array_cases[0].message


# --- a red team's attacks on the first version of these defences -------------------------------


def _disguised_tower():
    ten = ["Add", ["Integer", "10"], ["Symbol", "q1"], ["Mul", ["Integer", "-1"], ["Symbol", "q1"]]]
    k = ["Integer", "1000"]
    return {"_type": "sympy", "tree": ["Pow", ["Pow", ["Pow", ten, k], k], k]}


def test_a_power_tower_disguised_behind_a_symbol_that_cancels_is_judged_under_the_bound():
    test_an_answer_that_would_take_hours_to_judge_is_a_wrong_answer_within_its_bound(_disguised_tower())


@pytest.mark.parametrize("value", [
    {"_type": "ndarray", "shape": [1], "data": [10**400]},
    {"_type": "ndarray", "shape": [2], "data": [1.0, 10**61]},
])
def test_a_number_too_large_for_a_float_is_a_bad_value_not_a_grader_failure(value):
    ex = EXERCISES["01_rigid_motion"]
    task = ex.task("skew")
    items = plan(ex, SECRET, "mallory", Options(cases={"skew": 1}))["skew"]
    v = judge(task, items[0], {"index": 0, "status": "returned", "value": value})
    assert v.status == "bad_output"


def test_a_forged_result_nested_too_deep_to_parse_is_ignored():
    from grader.kernels.session import MIME, _results

    cell = {"outputs": [{"output_type": "display_data", "data": {MIME: "[" * 100_000 + "]" * 100_000}},
                        {"output_type": "display_data", "data": {MIME: json.dumps({"index": True, "status": "x"})}},
                        {"output_type": "display_data", "data": {MIME: json.dumps({"index": 0, "status": "raised",
                                                                                  "message": "m"})}}]}
    assert _results(cell) == [{"index": 0, "status": "raised", "message": "m"}]


def test_changing_a_list_entry_or_a_sympy_matrix_in_place_is_caught_too():
    def point_velocity(v_a, omega, p, v_rel=None):
        out = np.asarray(v_a, dtype=float) + np.cross(np.asarray(omega, float), np.asarray(p, float))
        if v_rel is not None:
            out = out + np.asarray(v_rel, dtype=float)
        if isinstance(v_a, list):
            v_a[0] = 999.0  # the list it was given, changed
        return out

    _, _, verdicts = verdicts_of(point_velocity, "01_rigid_motion", "point_velocity", student="oscar")
    assert any("in place" in v.message for v in verdicts)

    import sympy as sp

    ex = EXERCISES["06_singularities"]
    task = ex.task("jacobian_determinant")
    items = plan(ex, SECRET, "mallory", Options(cases={"jacobian_determinant": 2}))["jacobian_determinant"]

    def jacobian_determinant(J):
        value = sp.Matrix(J).det()
        J[0, 0] = 12345  # the Matrix it was given, changed
        return value

    sent = run_harness({"jacobian_determinant": jacobian_determinant}, "jacobian_determinant", [p.wire for p in items])
    assert all(judge(task, items[s["index"]], s).status == "wrong" for s in sent)


def test_a_hidden_zero_sets_message_gives_no_test_configuration_away():
    import sympy as sp

    ex = EXERCISES["06_singularities"]
    task = ex.task("singular_conditions")
    items = plan(ex, SECRET, "mallory", Options())["singular_conditions"]

    def singular_conditions(J, q):
        return [*task.reference(J, q), sp.Symbol(q[0].name) - sp.Rational(1, 3)]

    sent = run_harness({"singular_conditions": singular_conditions}, "singular_conditions", [p.wire for p in items])
    for s in sent:
        v = judge(task, items[s["index"]], s)
        points = items[s["index"]].expected["regular_points"] + items[s["index"]].expected["singular_points"]
        shown = {f"{x:.6g}" for p in points for x in p}
        assert not [x for x in shown if len(x) > 4 and x in v.message], v.message


def test_padding_that_vanishes_on_binary_fractions_does_not_hide_a_difference():
    """Test points were doubles: sin(2**60 * pi * q) is 0 at every one of them."""
    import sympy as sp

    from exercises.checks import compare

    q1, q2 = sp.symbols("q1 q2")
    right = sp.sin(q1) * q2
    ok, _ = compare("sympy_equal", right, right + 5 * sp.sin(2**60 * sp.pi * q1), seed=99, reveal=False)
    assert not ok
