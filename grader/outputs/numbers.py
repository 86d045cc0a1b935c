"""Scores as text: the one place that says how a number of points is written.

Two formats, because two kinds of reader:

* :func:`score_text` for people (``feedback.md``, the feedback and report pages, Gradescope's
  results and messages): a whole number as it is, anything else with two decimals, so a column of
  scores lines up (``2.50``).
* :func:`score_csv` for spreadsheets (``grades.csv``, ``jgrade export``): a whole number as it is,
  anything else to four decimals with the trailing zeros dropped (``2.5``, ``0.3333``), so an
  import keeps what two decimals would round away.
"""

from __future__ import annotations

#: Decimals shown to people, and kept in a spreadsheet.
TEXT_DECIMALS = 2
CSV_DECIMALS = 4


def score_text(x: float) -> str:
    """Points as people read them: a whole number bare, anything else with two decimals.

    Parameters
    ----------
    x : float
        A score (or any finite number of points or seconds).

    Examples
    --------
    >>> [score_text(x) for x in (4, 4.0, 2.5, 1 / 3, 2.999)]
    ['4', '4', '2.50', '0.33', '3.00']
    """
    return str(int(x)) if float(x) == int(x) else f"{x:.{TEXT_DECIMALS}f}"


def score_csv(x: float) -> str:
    """Points as a spreadsheet stores them: a whole number bare, anything else to four decimals
    without trailing zeros; a value that rounds to a whole number is written as that number.

    Parameters
    ----------
    x : float
        A score or a total of scores.

    Examples
    --------
    >>> [score_csv(x) for x in (4, 4.0, 2.5, 1 / 3, 0.1 + 0.2, 2.9999999999999996)]
    ['4', '4', '2.5', '0.3333', '0.3', '3']
    """
    if float(x) == int(x):
        return str(int(x))
    return f"{x:.{CSV_DECIMALS}f}".rstrip("0").rstrip(".")
