"""What the public checks print: numbers a student can read, indices in words, one line per
quoted value, the function that really raised NotImplementedError, a time limit, and arguments
changed in place. The checks cell is built as a release builds it and run in this process."""

from __future__ import annotations

import json
import re
import signal
import threading
import time
import types

import numpy as np
import pytest
import sympy as sp

from exercises import wire
from exercises.catalog import EXERCISES
from exercises.checks import compare
from exercises.wire import encode
from grader.course import cells


def checks_module(public: dict | None = None, exercise: str = "01_rigid_motion"):
    """The checks cell's namespace, with the public data of ``exercise`` or ``public``."""
    source = cells.public_checks_source()  # as the checks cell builds it
    module = types.ModuleType("jacobian_public_checks")
    module._wire = wire  # as the checks cell puts it there
    exec(compile(source, "jacobian_public_checks", "exec"), module.__dict__)  # noqa: S102 - our own source
    data = public if public is not None else cells.public_data(EXERCISES[exercise])
    module._PUBLIC = json.loads(json.dumps(data, allow_nan=False))
    return module


def one_case(expected, args=((),), compare_kind="allclose", label="a case", mistakes=()):
    """Public data of one task ``t`` with one case."""
    return {"t": {"compare": compare_kind, "options": {}, "cases": [
        {"label": label, "args": encode(list(args)), "kwargs": {}, "expected": encode(expected),
         "mistakes": list(mistakes)}]}}


def report(module, name, func, capsys):
    """What ``check`` printed. It raised ``PublicCheckFailed``, whose message is the report's first
    line, exactly when the report is not a pass."""
    error = None
    try:
        module.check(name, func)
    except module.PublicCheckFailed as exc:
        error = exc
    out = capsys.readouterr().out
    assert (error is None) is out.startswith("✓"), (error, out)
    if error is not None:
        assert out.splitlines()[0] == f"✗ {error}", (error, out)
    return out


def test_tiny_numbers_are_shown_as_zero(capsys):
    expected = np.array([[1.0, 3.05429e-34], [0.0, 1.0]])
    out = report(checks_module(one_case(expected)), "t", lambda *a: np.array([[1.0, 0.5], [1e-40, 1.0]]), capsys)
    assert out.startswith("✗ t: case 1 of 1 failed")
    assert "e-34" not in out and "e-40" not in out, out
    assert "row 0, column 1: expected 0, got 0.5" in out
    assert "expected: [[1, 0], [0, 1]]" in out


def test_expected_and_got_lines_never_look_equal_under_a_line_that_says_they_differ(capsys):
    expected = np.array([123456.0, 2.0])
    out = report(checks_module(one_case(expected)), "t", lambda *a: np.array([123456.4, 2.0]), capsys)
    lines = {line.split(":", 1)[0].strip(): line.split(":", 1)[1].strip() for line in out.splitlines()[1:] if ":" in line}
    assert lines["expected"] != lines["got"], out
    assert "entry 0: expected 123456, got 123456.4" in out, out
    ok, message = compare("allclose", 0.1, 0.1000002)
    assert not ok and re.search(r"expected (\S+), got (\S+)", message).group(1) != \
        re.search(r"expected (\S+), got (\S+)", message).group(2), message


@pytest.mark.parametrize("expected,got,words", [
    (np.arange(4.0), [0.0, 1.0, 2.0, 5.0], "entry 3"),
    (np.eye(3), np.eye(3) + np.array([[0, 0, 0], [0, 0, 0.5], [0, 0, 0]]), "row 1, column 2"),
    (np.zeros((2, 3, 3)), np.zeros((2, 3, 3)) + (np.arange(18).reshape(2, 3, 3) == 5), "item 0, row 1, column 2"),
])
def test_indices_say_what_they_are(expected, got, words):
    for reveal in (True, False):
        ok, message = compare("allclose", expected, got, reveal=reveal)
        assert not ok and words in message, message
        assert not re.search(r"\[\d+(, \d+)*\]:", message), message


def test_quoted_student_text_stays_on_one_line(capsys):
    def hostile(*args):
        raise ValueError("first line\nsecond line\r\n✓ t: all public cases pass")

    out = report(checks_module(one_case(np.zeros(3))), "t", hostile, capsys)
    assert out.count("\n") == 1 and out.startswith("✗ t: case 1 of 1 (a case) raised ValueError: first line second"), out
    ok, message = compare("allclose", np.zeros(3), _Weird())
    assert not ok and "\n" not in message


class _Weird:
    def __repr__(self):
        return "line one\nline two"

    def __array__(self, *a, **k):
        raise TypeError("no")


def test_not_implemented_names_the_function_that_raised(capsys):
    module = checks_module(exercise="04_jacobian_frames")
    namespace = {"np": np}
    exec(  # noqa: S102 - a student's notebook, in short
        "def basic_jacobian(dh, joint_types, q):\n    raise NotImplementedError\n\n"
        "def tool_jacobian(dh, joint_types, q, p_tool):\n    return basic_jacobian(dh, joint_types, q)\n", namespace)
    out = report(module, "tool_jacobian", namespace["tool_jacobian"], capsys)
    assert out.startswith("✗ tool_jacobian: not implemented yet: basic_jacobian, which tool_jacobian calls, raises "
                          "NotImplementedError (paste your basic_jacobian, and the functions of yours it calls, into "
                          "its cell)"), out  # basic_jacobian is graded in 03: here it is pasted, not written
    exec(  # noqa: S102 - one of this notebook's own graded functions, not written yet
        "def change_jacobian_frame(J, R):\n    raise NotImplementedError\n\n"
        "def end_effector_jacobian(*a):\n    return change_jacobian_frame(*a)\n", namespace)
    out = report(module, "end_effector_jacobian", namespace["end_effector_jacobian"], capsys)
    assert "change_jacobian_frame, which end_effector_jacobian calls, raises NotImplementedError (write " \
           "change_jacobian_frame first)" in out.splitlines()[0], out
    exec("def tool_jacobian(dh, joint_types, q, p_tool):\n    raise NotImplementedError\n", namespace)  # noqa: S102
    out = report(module, "tool_jacobian", namespace["tool_jacobian"], capsys)
    assert out.startswith("✗ tool_jacobian: not implemented yet (it raises NotImplementedError)"), out


def test_a_library_that_raises_not_implemented_error_is_not_called_unwritten(capsys):
    module = checks_module(exercise="06_singularities")
    namespace = {"sp": sp}
    exec(  # noqa: S102
        "def jacobian_determinant(J):\n    return sp.Matrix(J).det(method='no such method')\n", namespace)
    out = report(module, "jacobian_determinant", namespace["jacobian_determinant"], capsys)
    assert out.startswith("✗ jacobian_determinant: case 1"), out
    assert "not implemented yet" not in out


def test_a_slow_check_stops_with_a_message_and_puts_the_handler_back(capsys):
    module = checks_module(one_case(np.zeros(3)))
    module.CHECK_SECONDS = 0.3
    before = signal.getsignal(signal.SIGALRM)

    def stubborn(*args):
        while True:
            try:
                time.sleep(10)
            except Exception:  # noqa: BLE001 - a student who swallows everything
                pass

    start = time.monotonic()
    out = report(module, "t", stubborn, capsys)
    assert time.monotonic() - start < 3
    assert out.startswith("✗ t: the check stopped after 0.3 s") and "takes too long" in out and "grader" in out, out
    assert signal.getsignal(signal.SIGALRM) is before
    assert signal.getitimer(signal.ITIMER_REAL)[0] == 0


def test_outside_the_main_thread_a_check_runs_without_a_limit():
    module = checks_module(one_case(np.zeros(3)))
    module.CHECK_SECONDS = 0.01
    out = []
    worker = threading.Thread(target=lambda: out.append(module._report("t", lambda *a: (time.sleep(0.05), np.zeros(3))[1])))
    worker.start()
    worker.join()
    assert out and out[0].startswith("✓ t"), out


def test_an_argument_changed_in_place_is_a_failure(capsys):
    module = checks_module(exercise="04_jacobian_frames")

    def change_jacobian_frame(J_b, R_ab):
        R = np.asarray(R_ab)
        J = np.asarray(J_b, dtype=float).reshape(6, -1)
        out = np.vstack([R @ J[:3], R @ J[3:]])
        if isinstance(R_ab, list):
            R_ab[0][0] = 99.0
        return out

    out = report(module, "change_jacobian_frame", change_jacobian_frame, capsys)
    assert out.startswith("✗ change_jacobian_frame: case 1"), out
    assert "your function changed its argument R_ab in place" in out, out

    module = checks_module(one_case(sp.Matrix([[1, 2]]), args=(sp.Matrix([[1, 2]]),), compare_kind="sympy_equal"))

    def touch(M):
        M[0, 0] = 5
        return sp.Matrix([[1, 2]])

    out = report(module, "t", touch, capsys)
    assert "your function changed its argument M in place" in out, out


def test_a_passing_check_starts_with_a_tick_and_a_known_mistake_is_named(capsys):
    import reference as ref

    module = checks_module()
    assert report(module, "skew", ref.skew, capsys).startswith("✓ skew:")
    out = report(module, "skew", lambda w: ref.skew(w).T, capsys)
    assert out.startswith("✗ skew: case 1") and "skew transposed" in out and "expected:" in out and "got:" in out
    out = report(module, "unskew", lambda S: ref.unskew(S)[::-1], capsys)
    assert "What it looks like: your entries are in reverse order." in out, out


def test_a_tuple_of_arrays_is_judged_and_spoken_of_array_by_array(capsys):
    expected = (np.zeros((2, 3)), np.ones((2, 3)))
    assert compare("allclose", expected, (np.zeros((3, 3)), np.ones((3, 3)))) == (
        False, "the first of the two arrays you return has shape (3, 3), expected (2, 3)")
    ok, message = compare("allclose", expected, (np.zeros((2, 3)), np.ones((2, 3)) + [[0, 0, 0], [1, 0, 0]]),
                          reveal=False)
    assert message == "the second of the two arrays you return: 1 of 6 entries differ: row 1, column 0: yours 2"
    assert compare("allclose", expected, np.stack(expected))[0]  # a stack of the two arrays is fine too
    assert compare("allclose", (1.0, 2.0), [1.0, 2.5])[1] == "1 of 2 entries differ: entry 1: expected 2, got 2.5"
    module = checks_module(one_case(expected))
    out = report(module, "t", lambda *a: (np.vstack([np.zeros(3), expected[0]]), expected[1]), capsys)
    assert "the first of the two arrays you return has shape (3, 3), expected (2, 3)" in out, out
    assert "got:      ([[0, 0, 0], [0, 0, 0], [0, 0, 0]], [[1, 1, 1], [1, 1, 1]])" in out, out  # one by one
    out = report(module, "t", lambda *a: tuple(np.vstack([np.full(3, 7.0), e]) for e in expected), capsys)
    assert "What it looks like: in both arrays you return, the right rows are all in your answer, with 1 more at " \
           "the start." in out, out


def test_rounded_floats_in_a_sympy_answer_are_shown_as_the_numbers_they_are_and_said_to_be_rounded(capsys):
    q1, q2 = sp.symbols("q1 q2")
    expected = sp.Matrix([[-sp.sin(q1) - sp.Rational(4, 5) * sp.sin(q1 + q2)], [sp.Rational(4, 5) * sp.cos(q2)]])
    rounded = sp.N(expected, 8)
    ok, message = compare("sympy_equal", expected, rounded)
    assert not ok and "got -sin(q1) - 0.799999999813735*sin(q1 + q2)" in message, message  # not "0.8"
    module = checks_module(one_case(expected, args=((),), compare_kind="sympy_equal"))
    out = report(module, "t", lambda *a: rounded, capsys)
    assert "got:      Matrix([[-sin(q1) - 0.799999999813735*sin(q1 + q2)], [0.799999999813735*cos(q2)]])" in out
    assert "What it looks like: your answer holds floating-point numbers and is within about 1e-6 of the right " \
           "one at every test point" in out and "sp.N(..., k)" in out, out
    # double precision passes; floats that are not close, or an exact answer that is wrong, are not "rounded"
    assert compare("sympy_equal", expected, sp.N(expected))[0]
    out = report(module, "t", lambda *a: sp.N(expected * 1.001, 8), capsys)
    assert "rounded" not in out and "floating-point" not in out, out
    out = report(module, "t", lambda *a: expected + sp.Matrix([[sp.Rational(1, 10**8)], [0]]), capsys)
    assert "floating-point" not in out, out
