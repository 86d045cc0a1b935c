"""The seventh red team's answers: plain-looking code (every other cell handed out as it was)
that graded differently with the figure, try and check cells left out than with ``--every-cell``.
Each is graded both ways by real kernels and must agree; and each must not be taken for plain
(``grader.course.purity``), so that every cell runs for it."""

from __future__ import annotations

import pytest

from exercises.catalog import EXERCISES
from grader.course import cells, needed

from test_needed_cells import alike, answer_index, graded_both_ways, solved

#: The body of a right ``skew`` after the line that decides whether to answer wrong.
_M = ("    x, y, z = np.asarray(w, dtype=float)\n"
      "    M = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])\n")
#: Text SymPy turns into code (almost every SymPy function sympifies a string): a counter kept in ``math``.
_COUNTER = "__import__('math').__setattr__('n', getattr(__import__('math'), 'n', 0) + 1) or __import__('math').n"

SEVENTH_TEAM = {
    "a counter that text sp.simplify runs keeps in math, right first": (
        f"def skew(w):\n    n = int(sp.simplify({_COUNTER!r}))\n{_M}    return M if n <= 20 else -M\n"),
    "the same counter, wrong first": (
        f"def skew(w):\n    n = int(sp.simplify({_COUNTER!r}))\n{_M}    return M if n > 12 else -M\n"),
    "a library's list as a default": (
        "from sympy.polys.benchmarks.bench_groebnertools import E\n"
        f"def skew(w, seen=E):\n    seen.append(None)\n    n = seen.count(None)\n{_M}    return M if n <= 20 else -M\n"),
    "SymPy's polynomial configuration as a counter": (
        "from sympy.polys.polyconfig import query, setup\n"
        "def skew(w):\n    setup('SKEW_CALLS', (query('SKEW_CALLS') or 0) + 1)\n    n = query('SKEW_CALLS')\n"
        f"{_M}    return M if n <= 20 else -M\n"),
    "NumPy's polynomial print style as a flag the try cell's input sets": (
        "from numpy.polynomial import set_default_printstyle, Polynomial\n"
        "def skew(w):\n    if isinstance(w, list):\n        set_default_printstyle('ascii')\n"
        f"    ascii = len(str(Polynomial([1, 2, 3]))) == 22\n{_M}    return -M if ascii else M\n"),
}


def with_skew(source: str):
    nb = solved("01_rigid_motion")
    nb.cells[answer_index(nb, "skew")].source = source
    return nb


@pytest.mark.parametrize("answer", list(SEVENTH_TEAM.values()), ids=list(SEVENTH_TEAM))
def test_the_seventh_teams_answers_run_every_cell(answer):
    assert needed.not_needed(with_skew(answer), EXERCISES["01_rigid_motion"]) == frozenset()


@pytest.mark.kernel
@pytest.mark.parametrize("answer", list(SEVENTH_TEAM.values()), ids=list(SEVENTH_TEAM))
def test_the_seventh_teams_answers_grade_alike_both_ways(answer, tmp_path):
    every, some = graded_both_ways(with_skew(answer), "01_rigid_motion", tmp_path)
    assert alike(every, some), [(t.name, t.passed, t.total) for r in (every, some) for t in r.tasks]


SEPARATORS = ["\x0b", "\x0c", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"]


@pytest.mark.parametrize("separator", SEPARATORS, ids=[hex(ord(s)) for s in SEPARATORS])
def test_a_checks_cell_split_where_python_does_not_split_it_is_not_the_released_one(separator):
    """``str.splitlines`` breaks lines on these; Python does not (the cell would not compile)."""
    nb = solved("01_rigid_motion")
    source = next(c.source for c in nb.cells if cells.role(c) == "checks")
    altered = source.replace("\ncheck = _checks_.check", separator + "check = _checks_.check", 1)
    assert altered != source
    assert not cells.same_checks(altered, source)
    assert cells.same_checks(source.replace("\n", "\r\n"), source)  # Python reads these alike
