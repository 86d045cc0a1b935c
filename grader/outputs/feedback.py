"""Feedback written for the student: per task what passed, and the first failing case explained.

It never shows the secret or the seed; it shows the inputs of the first failing case so the
student can reproduce it, what was wrong, and the name of a recognised mistake with its hint (or,
for a generic diagnosis such as a transposed matrix, what the answer looks like). A name is given
only when it fits every case of the task (``grader.pipeline.name_task``).
"""

from __future__ import annotations

import json
from pathlib import Path

import mistune
from markupsafe import Markup

from exercises.catalog import EXERCISES

from grader.outputs import templates
from grader.outputs.gradebook import write_atomic
from grader.outputs.numbers import score_text as _num
from grader.results import SubmissionResult, TaskResult
from grader.untrusted import code_span

#: Markdown to HTML: CommonMark with tables; raw HTML in the text is escaped, never passed through.
_MARKDOWN = mistune.create_markdown(escape=True, plugins=["table"])

STATUS_WORDS = {
    "passed": "passed",
    "wrong": "wrong answer",
    "raised": "raised an exception",
    "missing": "function missing",
    "timeout": "took too long",
    "kernel_died": "the kernel died",
    "bad_output": "returned something that cannot be graded",
}


def markdown(student: str, results: list[SubmissionResult], set_aside: list = (), *,
             whole_course: bool = False) -> str:
    """The student's feedback: each notebook's score and tasks, then the files graded nowhere.

    ``set_aside`` holds ``submissions.SetAside`` values: files handed in that were not graded
    (a second file of the same notebook, a notebook in another assignment's folder), each with why.
    With ``whole_course`` (``results`` are all of the student's), it opens with the total over
    the course's notebooks and names each notebook the student has not handed in.

    Examples
    --------
    >>> r = SubmissionResult("ada", "01_rigid_motion", 3.5, 4.0, [])
    >>> text = markdown("ada", [r], whole_course=True)
    >>> print(text.splitlines()[2]); "- `05_representations` —" in text
    Total: **3.50 / 27** over the course's 6 notebooks (5 not handed in count 0)
    True
    """
    lines = [f"# Feedback for {code_span(student, 120)}", ""]
    if whole_course:
        lines += _course_total(results)
    if set_aside:
        lines += ["## Files not graded", ""]
        lines += [f"- {x.sentence(lambda name: code_span(name, 120))}." for x in set_aside]
        lines.append("")
    for r in sorted(results, key=lambda r: r.notebook):
        known = r.notebook in EXERCISES
        title = EXERCISES[r.notebook].title if known else "not one of the course's notebooks"
        lines += [f"## {r.notebook if known else code_span(r.notebook, 120)} — {title}", ""]
        if not r.graded:
            lines += [f"**This notebook could not be graded:** {code_span(r.error)}", "",
                      f"Score: 0 / {_num(r.max_score)}", ""]
            continue
        lines += [f"Score: **{_num(r.score)} / {_num(r.max_score)}**" +
                  (f" (attempt {code_span(r.attempt, 40)})" if r.attempt else ""), ""]
        if r.late is not None:
            lines += [f"**Handed in {late_text(r.late.seconds)} after the deadline**, in the late window: "
                      f"{_num(100 * r.late.penalty)} % of the score is taken off "
                      f"({_num(r.late.score_before)} before, {_num(r.score)} now).", ""]
        skipped = r.run.cells_skipped_over_budget if r.run is not None else None
        if skipped:
            seconds = (r.run.limits or {}).get("notebook_s")
            budget = f" ({_num(seconds)} s)" if isinstance(seconds, (int, float)) else ""
            lines += [f"**Your notebook ran out of its time budget{budget}:** {len(skipped)} cell(s) at the end "
                      "were not run, and your functions were graded as the cells before them had defined them. "
                      "Make slow cells faster, or move experiments out of the notebook.", ""]
        lines += ["| task | passed | score |", "| --- | --- | --- |"]
        for t in r.tasks:
            lines.append(f"| `{t.name}` | {t.passed} of {t.total} | {_num(t.score)} / {_num(t.max_score)} |")
        lines.append("")
        for t in r.tasks:
            if t.feedback.first_failure is not None:
                lines += [f"### `{t.name}`", "", *task_markdown(t), ""]
    return "\n".join(lines).rstrip() + "\n"


def _course_total(results: list[SubmissionResult]) -> list[str]:
    """The total over the course's notebooks, and those not handed in (each counts 0)."""
    mine = {r.notebook: r for r in results if r.notebook in EXERCISES}
    missing = [name for name in EXERCISES if name not in mine]
    total = sum(r.score for r in mine.values())
    most = sum(ex.max_score for ex in EXERCISES.values())
    unsaid = f" ({len(missing)} not handed in count 0)" if missing else ""
    lines = [f"Total: **{_num(total)} / {_num(most)}** over the course's {len(EXERCISES)} notebooks{unsaid}", ""]
    if missing:
        lines += ["## Not handed in", ""]
        lines += [f"- `{name}` — {EXERCISES[name].title}: no file of yours was found for it (0 / "
                  f"{_num(EXERCISES[name].max_score)})." for name in missing]
        lines.append("")
    return lines


def task_markdown(t: TaskResult) -> list[str]:
    """The lines that explain a task's first failing case (empty when every case passed): Markdown
    in which whatever the student's code produced is in a code span, never markup."""
    first = t.feedback.first_failure
    if first is None:
        return []
    counts = ", ".join(f"{n} {STATUS_WORDS.get(s, s)}" for s, n in t.feedback.statuses.items() if s != "passed")
    lines = [f"Cases not passed: {counts}.", ""]
    lines += [f"First failing case (case {first.case}): {first.label} — {STATUS_WORDS.get(first.status, first.status)}."]
    if first.message:
        lines += ["", f"> {code_span(first.message)}"]
    if first.mistake and first.diagnosis:
        lead = "Why it raised" if first.status == "raised" else "What it looks like"
        lines += ["", f"**{lead}:** {_sentence(first.hint or '')}"]
    elif first.mistake:
        lines += ["", f"**This looks like a known mistake: {first.mistake}.** {first.hint or ''}"]
    if first.inputs:
        lines += ["", "Inputs, to try it yourself:", "", "```python"]
        for k, v in first.inputs.items():
            lines.append(f"{k} = {json.dumps(v) if not isinstance(v, str) else repr(v)}")
        lines += ["```"]
    return lines


def late_text(seconds: float) -> str:
    """How late, in words.

    >>> late_text(90), late_text(5400), late_text(7200), late_text(3.5 * 86400)
    ('2 min', '1.5 h', '2 h', '3.5 days')
    """
    if seconds < 3600:
        return f"{max(1, round(seconds / 60))} min"
    if seconds < 2 * 86400:
        return f"{round(seconds / 3600, 1):g} h"
    return f"{round(seconds / 86400, 1):g} days"


def to_html(student: str, results: list[SubmissionResult], set_aside: list = (), *, whole_course: bool = False,
            links: list[tuple[str, str]] = ()) -> str:
    """The same feedback as a standalone HTML page (no scripts, no outside resources).

    :func:`markdown`'s text rendered by mistune (CommonMark, with tables) with raw HTML escaped,
    in the page of ``templates/feedback.html.j2``: what a student wrote (an exception message, a
    file name) shows as text, never as markup. ``links`` (address, text) are put above and below
    the feedback: where the page is served (``jgrade serve``), the way back.

    Examples
    --------
    >>> r = SubmissionResult("<b>ada</b>", "01_rigid_motion", 0.0, 4.0, [], error="<img src=x>")
    >>> page = to_html("<b>ada</b>", [r])
    >>> "<code>&lt;img src=x&gt;</code>" in page, "<img" in page, "<title>Feedback for &lt;b&gt;ada" in page
    (True, False, True)
    """
    body = Markup(_MARKDOWN(markdown(student, results, set_aside, whole_course=whole_course)))  # safe: mistune escaped every raw HTML and text
    return templates.render("feedback.html.j2", student=student, body=body, links=list(links))


def write_feedback(out: Path, student: str, results: list[SubmissionResult], set_aside: list = ()) -> None:
    """``OUT/<student>/feedback.md`` and ``.html``, from every result of the student's (the
    gradebook's latest) and the files of theirs that were graded nowhere, with the course total."""
    folder = Path(out) / student
    write_atomic(folder / "feedback.md", markdown(student, results, set_aside, whole_course=True))
    write_atomic(folder / "feedback.html", to_html(student, results, set_aside, whole_course=True))


def _sentence(text: str) -> str:
    """A hint as a sentence: a capital first letter and a full stop."""
    text = str(text).strip()
    if not text:
        return ""
    text = text[0].upper() + text[1:]
    return text if text.endswith((".", "!", "?")) else text + "."

