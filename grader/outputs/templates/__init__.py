"""The HTML pages' templates (Jinja2) and the one environment that renders them.

Autoescaping is on for every template: a value put into a page with ``{{ ... }}`` is escaped
(``&``, ``<``, ``>``, ``"``, ``'``), so a student id, an error message or a mistake's name shows as
text and can never become markup. Only a value marked safe on purpose (``markupsafe.Markup``, such
as the feedback's body, which mistune rendered with raw HTML escaped) is put in as it is.

Filters, for numbers:

* ``score``: :func:`grader.outputs.numbers.score_text` (``–`` for no value);
* ``percent``: a fraction as a whole percentage (``0.667`` is ``67%``).
"""

from __future__ import annotations

from pathlib import Path

import jinja2

from grader.outputs.numbers import score_text

FOLDER = Path(__file__).resolve().parent


def _score(x: float | None) -> str:
    return "–" if x is None else score_text(x)


def _percent(x: float) -> str:
    return f"{100 * x:.0f}%"


PAGES = jinja2.Environment(loader=jinja2.FileSystemLoader(FOLDER), autoescape=True, undefined=jinja2.StrictUndefined,
                           trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
PAGES.filters.update(score=_score, percent=_percent)


def render(name: str, **context) -> str:
    """The template ``name`` of this folder filled with ``context``, every value escaped.

    Examples
    --------
    >>> page = render("report.html.j2", data={"students": 0, "submissions": 0, "graded": 0, "ungraded": [],
    ...     "grader_versions": {}, "made_at": "<now>", "source": "", "isolation_missing": {}, "notebooks": [],
    ...     "tasks": [], "mistakes": [], "kernel_problems": [], "empty": [], "missing": [], "ranking": []},
    ...     figures={}, feedback_links={}, notebook_names=[])
    >>> "Made &lt;now&gt;." in page, "<now>" in page
    (True, False)
    """
    return PAGES.get_template(name).render(**context)
