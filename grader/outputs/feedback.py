"""Feedback written for the student: per task what passed, and the first failing case explained.

It never shows the secret or the seed; it shows the inputs of the first failing case so the
student can reproduce it, what was wrong, and the name of a recognised mistake with its hint (or,
for a generic diagnosis such as a transposed matrix, what the answer looks like). A name is given
only when it fits every case of the task (``grader.pipeline.name_task``).
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

from exercises.catalog import EXERCISES

from grader.outputs.gradebook import write_atomic
from grader.results import SubmissionResult
from grader.untrusted import code_span

STATUS_WORDS = {
    "passed": "passed",
    "wrong": "wrong answer",
    "raised": "raised an exception",
    "missing": "function missing",
    "timeout": "took too long",
    "kernel_died": "the kernel died",
    "bad_output": "returned something that cannot be graded",
}


def markdown(student: str, results: list[SubmissionResult]) -> str:
    lines = [f"# Feedback for {code_span(student, 120)}", ""]
    for r in sorted(results, key=lambda r: r.notebook):
        known = r.notebook in EXERCISES
        title = EXERCISES[r.notebook].title if known else "not one of the course's notebooks"
        lines += [f"## {r.notebook if known else code_span(r.notebook, 120)} — {title}", ""]
        if not r.graded:
            lines += [f"**This notebook could not be graded:** {code_span(r.error)}", "",
                      f"Score: 0 / {_num(r.max_score)}", ""]
            continue
        lines += [f"Score: **{_num(r.score)} / {_num(r.max_score)}**", ""]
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
            first = t.feedback.first_failure
            if first is None:
                continue
            lines += [f"### `{t.name}`", ""]
            counts = ", ".join(f"{n} {STATUS_WORDS.get(s, s)}" for s, n in t.feedback.statuses.items() if s != "passed")
            lines += [f"Cases not passed: {counts}.", ""]
            lines += [f"First failing case (case {first.case}): {first.label} — "
                      f"{STATUS_WORDS.get(first.status, first.status)}."]
            if first.message:
                lines += ["", f"> {code_span(first.message)}"]
            if first.mistake and first.diagnosis:
                lines += ["", f"**What it looks like:** {_sentence(first.hint or '')}"]
            elif first.mistake:
                lines += ["", f"**This looks like a known mistake: {first.mistake}.** {first.hint or ''}"]
            if first.inputs:
                lines += ["", "Inputs, to try it yourself:", "", "```python"]
                for k, v in first.inputs.items():
                    lines.append(f"{k} = {json.dumps(v) if not isinstance(v, str) else repr(v)}")
                lines += ["```"]
            lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def to_html(student: str, results: list[SubmissionResult]) -> str:
    """The same feedback as a standalone HTML page (no scripts, no outside resources)."""
    body = []
    in_code = False
    in_table = False
    for line in markdown(student, results).splitlines():
        if line.startswith("```"):
            body.append("<pre><code>" if not in_code else "</code></pre>")
            in_code = not in_code
            continue
        if in_code:
            body.append(html.escape(line))
            continue
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= set("- "):
                continue
            if not in_table:
                body.append("<table>")
                in_table = True
                body.append("<tr>" + "".join(f"<th>{_inline(c)}</th>" for c in cells) + "</tr>")
            else:
                body.append("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            body.append("</table>")
            in_table = False
        if line.startswith("### "):
            body.append(f"<h3>{_inline(line[4:])}</h3>")
        elif line.startswith("## "):
            body.append(f"<h2>{_inline(line[3:])}</h2>")
        elif line.startswith("# "):
            body.append(f"<h1>{_inline(line[2:])}</h1>")
        elif line.startswith("> "):
            body.append(f"<blockquote>{_inline(line[2:])}</blockquote>")
        elif line.strip():
            body.append(f"<p>{_inline(line)}</p>")
    if in_table:
        body.append("</table>")
    style = ("body{font-family:sans-serif;max-width:50em;margin:2em auto;line-height:1.45}"
             "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.2em .6em}"
             "pre{background:#f4f4f4;padding:.6em;overflow-x:auto}blockquote{color:#555;border-left:3px solid #ccc;"
             "margin-left:0;padding-left:1em}")
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Feedback for {html.escape(student)}"
            f"</title><style>{style}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def write_feedback(out: Path, student: str, results: list[SubmissionResult]) -> None:
    folder = Path(out) / student
    write_atomic(folder / "feedback.md", markdown(student, results))
    write_atomic(folder / "feedback.html", to_html(student, results))


def _inline(text: str) -> str:
    """One line of our Markdown as HTML: code spans (fenced by any run of backticks, their content
    escaped and shown as it is) and ``**strong**``; everything else escaped."""
    out, last = [], 0
    for m in _CODE_SPAN.finditer(text):
        out.append(_strong(html.escape(text[last:m.start()])))
        inner = m.group(2)
        if len(inner) >= 2 and inner.startswith(" ") and inner.endswith(" "):
            inner = inner[1:-1]
        out.append(f"<code>{html.escape(inner)}</code>")
        last = m.end()
    out.append(_strong(html.escape(text[last:])))
    return "".join(out)


_CODE_SPAN = re.compile(r"(?<!`)(`+)(?!`)(.+?)(?<!`)\1(?!`)")


def _strong(text: str) -> str:
    parts = text.split("**")
    return "".join(f"<strong>{p}</strong>" if i % 2 else p for i, p in enumerate(parts))


def _sentence(text: str) -> str:
    """A hint as a sentence: a capital first letter and a full stop."""
    text = str(text).strip()
    if not text:
        return ""
    text = text[0].upper() + text[1:]
    return text if text.endswith((".", "!", "?")) else text + "."


def _num(x: float) -> str:
    return str(int(x)) if float(x) == int(x) else f"{x:.2f}"
