"""The held-out bank (``heldout_mistakes.BANK``: 90 wrong answers written from the released
notebooks alone, by someone who had not read the course's code or its list of mistakes) through
hidden grading, and the name the first failing case of each gets: what its feedback says.

Measured on 2026-12-25: before the generic diagnoses of shapes, numbers, SymPy matrices,
directions and exceptions, 53 of the 89 caught answers were named or correctly localised (by
hand, against what each answer gets wrong), none misnamed; after them 67 (75 %), none misnamed.
The names below were each read against the answer's mistake. A change that names one of these
otherwise, or no longer names it, fails here: read the new name against the answer before
changing the table.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from grader.course import cells
from grader.layout import NOTEBOOKS_DIR

from heldout_mistakes import BANK
from test_mistake_names import hidden_results

#: What the first failing case of each answer is named (``None``: no name); ``NOT_CAUGHT``: every case passes.
NOT_CAUGHT = "every case passes"
FIRST_NAME = {
    0: "skew transposed",
    1: None,
    2: None,
    3: None,
    4: None,
    5: "sign of w flipped",
    6: "entries reversed",
    7: NOT_CAUGHT,  # a (3, 1) column for a (3,) vector: shapes are compared without axes of length 1
    8: "cross product reversed",
    9: "v_a left out",
    10: "v_rel left out",
    11: None,
    12: "p_a not rotated into B",
    13: "R for R^T",
    14: "v_rel_a not rotated into B",
    15: None,
    16: "R for R^T",
    17: "z_{i-1} for z_i",
    18: "second result wrong",
    19: "missing prismatic term",
    20: "[w; v] order",
    21: "twist left in frame n",
    22: None,
    23: None,
    24: "transposed",
    25: "columns missing at the start",
    26: "columns reversed",
    27: "columns added up",
    28: "p_0i used for p_in",
    29: "p_in reversed",
    30: "p_in from frame i-1's origin",
    31: None,
    32: "z_{i-1} for z_i",
    33: "cross product reversed",
    34: "[w; v] order",
    35: "prismatic joints' columns wrong",
    36: "angular part wrong / prismatic joints' columns wrong",
    37: "R for R^T",
    38: "only the linear rows rotated",
    39: "linear part wrong",
    40: None,
    41: "R for R^T",
    42: None,
    43: "skew transposed",
    44: None,
    45: "+p^ for -p^",
    46: None,
    47: "linear part wrong",
    48: "linear part wrong",
    49: "p_tool not rotated into frame 0",
    50: "linear part wrong",
    51: "+p^ for -p^",
    52: "linear part wrong / revolute joints' columns wrong",
    53: "inverse",
    54: "transposed",
    55: None,
    56: None,
    57: "inverse",
    58: "body-frame quaternion rate",
    59: None,
    60: "direction cosines stacked by rows",
    61: None,
    62: None,
    63: "blocks that do not fit together",
    64: "rows missing at the end",
    65: None,
    66: None,
    67: "ZYZ and ZYX swapped",
    68: "always False",
    69: None,
    70: "squared",
    71: "product of the diagonal",
    72: "NumPy on SymPy objects",
    73: "sign lost",
    74: "missing a singular set",
    75: None,
    76: "identically zero determinant",
    77: None,
    78: "a square-only operation on a non-square matrix",
    79: "always False",
    80: None,
    81: "a square-only operation on a non-square matrix",
    82: "right singular vector",
    83: None,
    84: "the largest singular value's direction",
    85: "a square-only operation on a non-square matrix",
    86: "literal square root of det(J J^T)",
    87: "squared",
    88: None,
    89: "a square-only operation on a non-square matrix",
}


def _given(notebook: str) -> str:
    return next(c.source for c in cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb").cells if cells.role(c) == "given")


@pytest.mark.parametrize("k", range(len(BANK)), ids=lambda k: f"{k}-{BANK[k]['task']}")
def test_each_held_out_answer_gets_the_name_it_was_read_for(k):
    entry = BANK[k]
    namespace = {"np": np, "sp": sp}
    exec(_given(entry["notebook"]), namespace)  # noqa: S102 - the course's own helpers, then the bank's answer
    exec(entry["source"], namespace)  # noqa: S102
    # names, not speed: some answers simplify symbolically, 4 s a call here, more on a busy machine
    results = hidden_results(entry["task"], "student-1", namespace[entry["task"]], call_timeout=120)
    failed = [r for r in results if r.status != "passed"]
    got = failed[0].mistake if failed else NOT_CAUGHT
    assert got == FIRST_NAME[k], (entry["mistake"], failed[0].message if failed else "")

