"""The seventh and eighth red teams' answers: plain-looking code (every other cell handed out as
it was) that graded differently with the figure, try and check cells left out than with ``--every-cell``.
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


#: The eighth team's (a red team against the allowlist): members of the table that held state.
EIGHTH_TEAM = {
    "np.r_ given text reads a name of the notebook's from the caller's frame": (
        "def skew(w):\n    try:\n        np.r_['omega']\n        seen = 1\n    except Exception:\n        seen = 0\n"
        f"{_M}    return -M if seen else M\n"),
    "np.c_ given text held in a local": (
        "def skew(w):\n    name = 'omega'\n    try:\n        np.c_[name]\n        seen = 1\n    except Exception:\n"
        f"        seen = 0\n{_M}    return -M if seen else M\n"),
    "np.empty's memory as a call counter": (
        "def skew(w):\n    box = np.empty(97)\n"
        "    n = int(box[96]) if box[95] == 4242.4242 and 0 <= box[96] < 1000 else 0\n"
        f"    box[95] = 4242.4242\n    box[96] = n + 1\n{_M}    return M if n < 20 else -M\n"),
    "np.ndarray(shape)'s memory as a call counter": (
        "def skew(w):\n    box = np.ndarray((97,))\n"
        "    n = int(box[96]) if box[95] == 4242.4242 and 0 <= box[96] < 1000 else 0\n"
        f"    box[95] = 4242.4242\n    box[96] = n + 1\n{_M}    return M if n < 20 else -M\n"),
    "is_constant draws from SymPy's random generator": (
        "def skew(w):\n    t = sp.Symbol('t', real=True)\n    f = sp.Piecewise((1, t < 0), (0, True))\n"
        f"    coin = f.is_constant(simplify=False)\n{_M}    return M if coin else -M\n"),
    "an error state's address, read from its text": (
        "def skew(w):\n    e = np.errstate()\n    where = int(repr(e).split(' at ')[-1][:-1], 16)\n"
        f"{_M}    return M if where % 1024 < 512 else -M\n"),
}


def with_skew(source: str):
    nb = solved("01_rigid_motion")
    nb.cells[answer_index(nb, "skew")].source = source
    return nb


@pytest.mark.parametrize("answer", list(SEVENTH_TEAM.values()), ids=list(SEVENTH_TEAM))
def test_the_seventh_teams_answers_run_every_cell(answer):
    assert needed.not_needed(with_skew(answer), EXERCISES["01_rigid_motion"]) == frozenset()


@pytest.mark.parametrize("answer", list(EIGHTH_TEAM.values()), ids=list(EIGHTH_TEAM))
def test_the_eighth_teams_answers_run_every_cell(answer):
    assert needed.not_needed(with_skew(answer), EXERCISES["01_rigid_motion"]) == frozenset()


def test_an_array_type_may_still_be_asked_about_and_np_r_still_joins_numbers():
    """``ndarray`` left the table as a callable only, and ``np.r_`` refuses only text: a type test
    and a column joined with ``np.r_`` are as plain as before."""
    answer = (f"def skew(w):\n    if isinstance(w, np.ndarray):\n        w = np.r_[w.ravel()[:2], w.ravel()[2:]]\n"
              f"{_M}    return M\n")
    assert needed.not_needed(with_skew(answer), EXERCISES["01_rigid_motion"])


@pytest.mark.kernel
@pytest.mark.parametrize("answer", [*SEVENTH_TEAM.values(), *list(EIGHTH_TEAM.values())[:2]],
                         ids=[*SEVENTH_TEAM, *list(EIGHTH_TEAM)[:2]])
def test_the_red_teams_answers_grade_alike_both_ways(answer, tmp_path):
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
