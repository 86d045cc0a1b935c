"""The similarity page and CSV files of one run (:class:`~grader.similarity.command.Findings`).

``similarity.html`` lists, per notebook and then per function, the pairs whose larger share is at
or above the threshold, most similar first, and shows each side by side with the shared code
marked; ``similarity/<notebook>.csv`` holds every pair's figures. Every string that comes from a
submission (student ids are folder names, file names, the code itself) is escaped: the page is
a Jinja2 template with autoescaping on (``templates/similarity.html.j2``), and the marked code
is built here from escaped pieces. The page has no script and loads nothing.
"""

from __future__ import annotations

import csv
import io
from functools import lru_cache
from pathlib import Path

from markupsafe import Markup, escape

from exercises.catalog import EXERCISES

from grader.outputs import templates
from grader.outputs.gradebook import write_atomic
from grader.similarity.code import SOLVE, WHOLE, Owner, boilerplate, digest, reference_code
from grader.similarity.compare import Locator
from grader.untrusted import csv_cell

#: Lines of unmarked code kept around the marked code on the page (the rest is folded away).
CONTEXT_LINES = 4
#: Pairs the class report's section lists.
REPORT_PAIRS = 30


def write(findings, out: Path, *, made_at: str, source: str) -> dict:
    """Write the page and the CSV files into ``out``; return ``{"page": path, "csv": [paths]}``."""
    out = Path(out)
    csvs = []
    for notebook in EXERCISES:
        if any(c.notebook == notebook for c in findings.codes):
            path = out / "similarity" / f"{notebook}.csv"
            write_atomic(path, notebook_csv(findings, notebook))
            csvs.append(path)
    page = out / "similarity.html"
    write_atomic(page, render(findings, made_at=made_at, source=source,
                              csv_files=[p.relative_to(out).as_posix() for p in csvs]))
    return {"page": page, "csv": csvs}


def groups(findings) -> list[dict]:
    """What the page shows, per notebook: its whole code's pairs and each function's."""
    shown = []
    o = findings.options
    locator = Locator(o.k, max_line_chars=o.max_line_chars, max_code_chars=o.max_code_chars)
    for notebook, exercise in EXERCISES.items():
        if not any(c.notebook == notebook for c in findings.codes):
            continue
        sections = []
        for function in [WHOLE, *(t.name for t in exercise.tasks)]:
            result = findings.results.get((notebook, function))
            pairs = findings.listed(notebook, function)
            sections.append({
                "function": function, "documents": len(result.sizes) if result else 0, "above": len(pairs),
                "pairs": [_pair(findings, p, k < findings.options.shown, locator)
                          for k, p in enumerate(pairs[:findings.options.listed])],
                "anchor": f"{notebook}-{function or 'whole'}",
            })
        shown.append({"notebook": notebook, "title": exercise.title, "sections": sections,
                      "students": len({c.owner.name for c in findings.codes if c.notebook == notebook})})
    return shown


def _pair(findings, pair, side_by_side: bool, locator: Locator) -> dict:
    plain = released_lines(pair.notebook)
    ranges = ([], [])
    if side_by_side:
        ranges = locator.matches(boilerplate(pair.notebook), (pair.doc_a, findings.texts[pair.doc_a]),
                                 (pair.doc_b, findings.texts[pair.doc_b]))
    return {
        "a": pair.a, "b": pair.b, "score": pair.score, "a_in_b": pair.overlap.a_in_b, "b_in_a": pair.overlap.b_in_a,
        "same": pair.doc_a == pair.doc_b,
        "code_a": marked(findings.texts[pair.doc_a], ranges[0], plain=plain) if side_by_side else None,
        "code_b": marked(findings.texts[pair.doc_b], ranges[1], plain=plain) if side_by_side else None,
    }


def marked(text: str, ranges: list[tuple[int, int]], context: int = CONTEXT_LINES,
           plain: frozenset[str] = frozenset()) -> Markup:
    """``text`` escaped, its ``ranges`` in ``<mark>``, and long unmarked stretches folded away.

    A line whose stripped text is in ``plain`` (the released notebook's own lines: a stub's
    signature and docstring) is never marked: a fingerprint piece can straddle it, but it is not
    what the two share.

    Examples
    --------
    >>> print(marked("a = 1\\n<b> = 2\\n", [(6, 13)]))
    a = 1
    <mark>&lt;b&gt; = 2</mark>
    """
    pieces, at = [], 0
    for start, end in sorted(ranges):
        start, end = max(start, at), min(end, len(text))
        if end <= start:
            continue
        pieces.append((text[at:start], False))
        pieces.append((text[start:end], True))
        at = end
    pieces.append((text[at:], False))
    lines: list[list[tuple[str, bool]]] = [[]]  # the pieces, line by line, so that folding keeps marks whole
    for piece, mark in pieces:
        for k, part in enumerate(piece.split("\n")):
            if k:
                lines.append([])
            if part:
                lines[-1].append((part, mark))
    lines = [[(part, False) for part, _ in line] if "".join(p for p, _ in line).strip() in plain else line
             for line in lines]
    has_mark = [any(m for _, m in line) for line in lines]
    near = [any(has_mark[max(0, i - context):i + context + 1]) for i in range(len(lines))]
    if not any(has_mark):
        near = [True] * len(lines)
    html, folded = [], 0
    for line, keep in zip(lines, near):
        if not keep:
            folded += 1
            continue
        if folded:
            html.append(Markup('<span class="fold">⋯ {} line(s)</span>').format(folded))
            folded = 0
        html.append(Markup("").join(Markup("<mark>{}</mark>").format(p) if m else escape(p) for p, m in line))
    if folded:
        html.append(Markup('<span class="fold">⋯ {} line(s)</span>').format(folded))
    while html and not html[-1]:
        html.pop()
    return Markup("\n").join(html)


@lru_cache(maxsize=None)
def released_lines(notebook: str) -> frozenset[str]:
    """The released notebook's code lines, stripped (not blank ones)."""
    return frozenset(line.strip() for line in boilerplate(notebook).splitlines() if line.strip())


def render(findings, *, made_at: str, source: str, csv_files: list[str]) -> str:
    o = findings.options
    return templates.render(
        "similarity.html.j2", groups=groups(findings), options=o, made_at=made_at, source=source,
        csv_files=csv_files, not_compared=findings.not_compared, computed=findings.computed, reused=findings.reused,
        notebooks=len(findings.codes), students=len({c.owner.name for c in findings.codes}),
        left_out=[c for c in findings.codes if c.left_out],
    )


def notebook_csv(findings, notebook: str) -> str:
    """Every pair's figures for ``notebook``: a row per pair of students, and per student and
    reference document (``reference/...`` and ``jgrade solve``); a column for the whole code and
    for each function holding the larger share (empty where one of the two has no such code);
    then both shares of the whole code."""
    functions = [WHOLE, *(t.name for t in EXERCISES[notebook].tasks)]
    mine = sorted((c for c in findings.codes if c.notebook == notebook), key=lambda c: (c.owner.name, c.owner.file))
    docs = [[_doc(c.whole if f == WHOLE else c.functions.get(f, "")) for f in functions] for c in mine]
    ref = reference_code(notebook)
    references = sorted(o.file for o in ref.whole if o.file != SOLVE) + [SOLVE]
    ref_docs = {}
    for file in references:
        owner = Owner("reference", file, is_reference=True)
        ref_docs[file] = [_doc(ref.whole.get(owner, "")) if f == WHOLE else
                          _doc(ref.functions[f].get(owner) or ref.functions[f].get(
                              Owner("reference", _module_of(ref, f), is_reference=True), "")) for f in functions]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["a", "a_file", "b", "b_file", "whole", *functions[1:], "whole_a_in_b", "whole_b_in_a"])

    def row(a, a_docs, b_name: str, b_file: str, b_docs) -> None:
        cells = []
        for f, x, y in zip(functions, a_docs, b_docs):
            o = findings.overlap(notebook, f, x, y) if x and y else None
            cells.append(f"{o.score:.3f}" if o is not None else "")
        whole = findings.overlap(notebook, WHOLE, a_docs[0], b_docs[0]) if a_docs[0] and b_docs[0] else None
        shares = [f"{whole.a_in_b:.3f}", f"{whole.b_in_a:.3f}"] if whole is not None else ["", ""]
        w.writerow([csv_cell(a.owner.name), csv_cell(a.owner.file), csv_cell(b_name), csv_cell(b_file), *cells, *shares])

    for i, a in enumerate(mine):
        for j in range(i + 1, len(mine)):
            if mine[j].owner.name != a.owner.name:
                row(a, docs[i], mine[j].owner.name, mine[j].owner.file, docs[j])
        for file in references:
            row(a, docs[i], "reference", file, ref_docs[file])
    return buf.getvalue()


def _doc(text: str) -> str | None:
    return digest(text) if text.strip() else None


def _module_of(ref, function: str) -> str:
    """The reference file that defines ``function`` (the one of its documents not from jgrade solve)."""
    return next(o.file for o in ref.functions[function] if o.file != SOLVE)


def summary(findings, page: str, made_at: str) -> dict:
    """What the class report's section shows: the most similar shown pairs, and where the page is."""
    pairs = [p for (nb, function) in findings.results for p in findings.listed(nb, function)]
    pairs.sort(key=lambda p: (-p.score, p.notebook, p.function, p.a.label, p.b.label))
    return {
        "made_at": made_at, "page": page, "threshold": findings.options.threshold,
        "notebooks": len(findings.codes), "shown": len(pairs),
        "pairs_compared": findings.computed + findings.reused, "computed": findings.computed,
        "pairs": [{"notebook": p.notebook, "function": p.function or "whole notebook", "a": p.a.label, "b": p.b.label,
                   "b_is_reference": p.b.is_reference, "score": p.score} for p in pairs[:REPORT_PAIRS]],
    }
