"""The similarity page and CSV files of one run (:class:`~grader.similarity.command.Findings`).

``similarity.html`` leads with the pairs of students across the course (:func:`course_pairs`:
a pair's figure is the mean of its notebooks' figures), most similar first, each row opening the
pair's notebooks side by side with the shared code marked, each notebook's functions with their
figures, and the short functions the two wrote identically; below it, per notebook and then per
function, the pairs whose larger share is at or above the threshold. ``similarity/pairs.csv``
holds every pair's course-wide and notebook figures, ``similarity/<notebook>.csv`` every pair's
figures for one notebook. Every string that comes from a
submission (student ids are folder names, file names, the code itself) is escaped: the page is
a Jinja2 template with autoescaping on (``templates/similarity.html.j2``), and the marked code
is built here from escaped pieces. The page has no script and loads nothing.
"""

from __future__ import annotations

import bisect
import csv
import io
import itertools
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from markupsafe import Markup, escape

from exercises.names import NOTEBOOKS, TITLES

from grader.outputs import templates
from grader.outputs.atomic import write_atomic
from grader.similarity.code import SOLVE, WHOLE, Owner, boilerplate, digest, reference_code
from grader.similarity.compare import Locator, Overlap
from grader.untrusted import csv_cell

#: Lines of unmarked code kept around the marked code on the page (the rest is folded away).
CONTEXT_LINES = 4
#: Pairs the class report's section lists.
REPORT_PAIRS = 30


#: Who the reference is in the course-wide pairs.
REFERENCE = "reference"


@dataclass
class CoursePair:
    """Two students (or a student and the reference, ``b == REFERENCE``) across the course.

    Attributes
    ----------
    notebooks : dict
        ``{notebook: figure}``: the larger share of the two's whole code in that notebook, for
        the notebooks both have code of their own in (against the reference: the larger over its
        documents; a student with two files for a notebook: the larger over them).
    course : float
        The mean of ``notebooks``' figures.
    """

    a: str
    b: str
    notebooks: dict[str, float] = field(default_factory=dict)
    docs: dict[str, tuple[str, str]] = field(default_factory=dict, repr=False)  # the two documents behind each figure

    @property
    def course(self) -> float:
        return sum(self.notebooks.values()) / len(self.notebooks) if self.notebooks else 0.0

    @property
    def with_reference(self) -> bool:
        return self.b == REFERENCE


def course_pairs(findings) -> list[CoursePair]:
    """Every pair of students with a notebook both have code in, and every student with the
    reference, most similar across the course first."""
    if "course_pairs" in findings._listed:
        return findings._listed["course_pairs"]
    found: dict[tuple[str, str], CoursePair] = {}
    for notebook in NOTEBOOKS:
        docs: dict[str, set[str]] = {}
        for c in findings.codes:
            if c.notebook == notebook and c.whole.strip():
                docs.setdefault(c.owner.name, set()).add(digest(c.whole))
        if not docs:
            continue
        refs = {digest(t) for t in reference_code(notebook).whole.values() if t.strip()}
        names = sorted(docs)
        for i, a in enumerate(names):
            for b in [*names[i + 1:], REFERENCE]:
                best, which = None, None
                for x in sorted(docs[a]):
                    for y in sorted(refs if b == REFERENCE else docs[b]):
                        o = findings.overlap(notebook, WHOLE, x, y)
                        if o is not None and (best is None or o.score > best):
                            best, which = o.score, (x, y)
                if best is not None:
                    pair = found.setdefault((a, b), CoursePair(a, b))
                    pair.notebooks[notebook] = best
                    pair.docs[notebook] = which
    pairs = sorted(found.values(), key=lambda p: (-p.course, p.with_reference, p.a, p.b))
    findings._listed["course_pairs"] = pairs
    return pairs


def pairs_csv(findings) -> str:
    """Every course-wide pair: ``a``, ``b``, ``course`` (the mean of its notebook figures), then
    one column per notebook (empty where one of the two has no code of their own in it)."""
    notebooks = [nb for nb in NOTEBOOKS if any(c.notebook == nb for c in findings.codes)]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["a", "b", "course", *notebooks])
    for p in course_pairs(findings):
        w.writerow([csv_cell(p.a), csv_cell(p.b), f"{p.course:.3f}",
                    *(f"{p.notebooks[nb]:.3f}" if nb in p.notebooks else "" for nb in notebooks)])
    return buf.getvalue()


def write(findings, out: Path, *, made_at: str, source: str) -> dict:
    """Write the page and the CSV files into ``out``; return ``{"page": path, "csv": [paths]}``."""
    out = Path(out)
    pairs_path = out / "similarity" / "pairs.csv"
    write_atomic(pairs_path, pairs_csv(findings))
    csvs = [pairs_path]
    for notebook in NOTEBOOKS:
        if any(c.notebook == notebook for c in findings.codes):
            path = out / "similarity" / f"{notebook}.csv"
            write_atomic(path, notebook_csv(findings, notebook))
            csvs.append(path)
    page = out / "similarity.html"
    write_atomic(page, render(findings, made_at=made_at, source=source,
                              csv_files=[p.relative_to(out).as_posix() for p in csvs]))
    return {"page": page, "csv": csvs}


def leading(findings, locator: Locator) -> list[dict]:
    """The page's first table: the pairs across the course at or above the threshold (at most
    ``listed``), each with its notebooks (the first ``shown`` pairs side by side), each
    notebook's functions and figures, and the short functions the two wrote identically."""
    o = findings.options
    rows = []
    for k, p in enumerate(q for q in course_pairs(findings) if q.course >= o.threshold):
        if k >= o.listed:
            break
        rows.append(_course_pair(findings, p, k + 1, k < o.shown, locator))
    return rows


def _course_pair(findings, p: CoursePair, rank: int, side_by_side: bool, locator: Locator) -> dict:
    o = findings.options
    notebooks = []
    short_identical = []
    for notebook in NOTEBOOKS:
        if notebook not in p.notebooks:
            continue
        x, y = p.docs[notebook]
        owner_a = next(w for w in findings.owners[(notebook, WHOLE)][x] if w.name == p.a and not w.is_reference)
        owner_b = next(w for w in findings.owners[(notebook, WHOLE)][y]
                       if (w.is_reference if p.with_reference else w.name == p.b and not w.is_reference))
        functions = []
        for task in NOTEBOOKS[notebook]:
            f = _function_figure(findings, notebook, task, owner_a, owner_b)
            if f is None:
                continue
            functions.append(f)
            if f["identical"] and f["short"]:
                short_identical.append(dict(f, notebook=notebook))
        view = None
        if side_by_side and p.notebooks[notebook] >= o.threshold:
            plain = released_lines(notebook)
            ra, rb = _ranges(findings, locator, notebook, WHOLE, x, y)
            view = {"code_a": marked(findings.texts[x], ra, plain=plain), "code_b": marked(findings.texts[y], rb, plain=plain)}
        ov = findings.overlap(notebook, WHOLE, x, y)
        notebooks.append({"notebook": notebook, "score": p.notebooks[notebook], "a": owner_a, "b": owner_b,
                          "a_in_b": ov.a_in_b, "b_in_a": ov.b_in_a, "same": x == y, "functions": functions,
                          "view": view})
    return {"rank": rank, "a": p.a, "b": p.b, "with_reference": p.with_reference, "course": p.course,
            "figures": p.notebooks, "notebooks": notebooks, "short_identical": short_identical,
            "anchor": f"pair-{rank}"}


def _ranges(findings, locator: Locator, notebook: str, function: str, a: str, b: str) -> tuple[list, list]:
    """Where documents ``a`` and ``b`` match: as the comparison located it from its fingerprints,
    or else (a pair it did not locate) by ``locator``, kept in the result for the gradebook."""
    found = findings.ranges(notebook, function, a, b)
    if found is None:
        result = findings.results[(notebook, function)]
        found = locator.matches(boilerplate(notebook), (a, findings.texts[a]), (b, findings.texts[b]), result.common)
        result.ranges[(a, b) if a <= b else (b, a)] = found if a <= b else (found[1], found[0])
        result.located_late.add((a, b) if a <= b else (b, a))
    return found


def _function_figure(findings, notebook: str, task: str, owner_a: Owner, owner_b: Owner) -> dict | None:
    """One function's figure for a pair (``None`` when one of the two has no such code): the
    larger share, whether the two are identical once names, strings, comments and layout are
    taken out, and whether it is shorter than ``min_chars`` (listed nowhere else)."""
    key = (notebook, task)
    result = findings.results.get(key)
    if result is None:
        return None
    mine = [d for d, ws in findings.owners[key].items() if owner_a in ws]
    theirs = [d for d, ws in findings.owners[key].items()
              if (any(w.is_reference for w in ws) if owner_b.is_reference else owner_b in ws)]
    best = None
    for x in mine:
        for y in theirs:
            o = findings.overlap(notebook, task, x, y)
            if o is not None and (best is None or o.score > best[0].score):
                best = (o, x, y)
    if best is None:
        return None
    o, x, y = best
    size = min(result.sizes.get(x, 0), result.sizes.get(y, 0))
    identical = size > 0 and (x == y or (o.a_in_b >= 1.0 and o.b_in_a >= 1.0))
    plain = released_lines(notebook)
    return {"function": task, "score": o.score, "identical": identical, "short": size < findings.options.min_chars,
            "size": size, "code_a": own_lines(findings.texts[x], plain), "code_b": own_lines(findings.texts[y], plain)}


def own_lines(text: str, plain: frozenset[str]) -> Markup:
    """``text`` escaped, its runs of the released notebook's lines (a stub's docstring) folded.

    Examples
    --------
    >>> print(own_lines("def f(x):\\n    'Doc.'\\n    return x\\n", frozenset(["'Doc.'"])))
    def f(x):
    <span class="fold">⋯ 1 line(s)</span>
        return x
    """
    text = text.rstrip("\n")
    html, folded = [], 0
    # escaping leaves every line break where it was: the text is escaped once, line by line alike
    for line, escaped in zip(text.split("\n"), str(escape(text)).split("\n")):
        if line.strip() in plain and not line.lstrip().startswith("def "):
            folded += 1
            continue
        if folded:
            html.append(f'<span class="fold">⋯ {folded} line(s)</span>')
            folded = 0
        html.append(escaped)
    if folded:
        html.append(f'<span class="fold">⋯ {folded} line(s)</span>')
    return Markup("\n".join(html))


def groups(findings, locator: Locator | None = None, linked: dict | None = None) -> list[dict]:
    """What the page shows, per notebook: its whole code's pairs and each function's; a pair of
    ``linked`` (``{frozenset of two names: anchor}``, the leading table's) links to its row
    there instead of being shown side by side again."""
    shown = []
    o = findings.options
    linked = linked or {}
    locator = locator or Locator(o.k, max_line_chars=o.max_line_chars, max_code_chars=o.max_code_chars,
                                 kept=findings.kept)
    for notebook, tasks in NOTEBOOKS.items():
        if not any(c.notebook == notebook for c in findings.codes):
            continue
        sections = []
        for function in [WHOLE, *tasks]:
            result = findings.results.get((notebook, function))
            pairs = findings.listed(notebook, function)
            sections.append({
                "function": function, "documents": len(result.sizes) if result else 0, "above": len(pairs),
                "pairs": [dict(_pair(findings, p, k < findings.options.shown, locator, linked), index=k + 1)
                          for k, p in enumerate(pairs[:findings.options.listed])],
                "anchor": f"{notebook}-{function or 'whole'}",
            })
        shown.append({"notebook": notebook, "title": TITLES[notebook], "sections": sections,
                      "students": len({c.owner.name for c in findings.codes if c.notebook == notebook})})
    return shown


def _pair(findings, pair, side_by_side: bool, locator: Locator, linked: dict) -> dict:
    plain = released_lines(pair.notebook)
    ranges = ([], [])
    link = linked.get(frozenset((pair.a.name, REFERENCE if pair.b.is_reference else pair.b.name)))
    side_by_side = side_by_side and link is None
    if side_by_side:
        ranges = _ranges(findings, locator, pair.notebook, pair.function, pair.doc_a, pair.doc_b)
    return {
        "a": pair.a, "b": pair.b, "score": pair.score, "a_in_b": pair.overlap.a_in_b, "b_in_a": pair.overlap.b_in_a,
        "same": pair.doc_a == pair.doc_b, "link": link,
        "code_a": marked(findings.texts[pair.doc_a], ranges[0], plain=plain) if side_by_side else None,
        "code_b": marked(findings.texts[pair.doc_b], ranges[1], plain=plain) if side_by_side else None,
    }


def marked(text: str, ranges: list[tuple[int, int]], context: int = CONTEXT_LINES,
           plain: frozenset[str] = frozenset()) -> Markup:
    """``text`` escaped, its ``ranges`` in ``<mark>``, and long unmarked stretches folded away.

    A line whose stripped text is in ``plain`` (the released notebook's own lines: a stub's
    signature and docstring) is never marked: a fingerprint piece can straddle it, but it is not
    what the two share. Each range is marked on each line it covers (ranges that overlap the one
    before are cut where it ends).

    Examples
    --------
    >>> print(marked("a = 1\\n<b> = 2\\n", [(6, 13)]))
    a = 1
    <mark>&lt;b&gt; = 2</mark>
    """
    segments, at = [], 0  # what is marked, in order, none overlapping
    for start, end in sorted(ranges):
        start, end = max(start, at), min(end, len(text))
        if end <= start:
            continue
        segments.append((start, end))
        at = end
    lines = text.split("\n")
    escaped = str(escape(text)).split("\n")  # escaping leaves every line break where it was
    starts = list(itertools.accumulate((len(line) + 1 for line in lines[:-1]), initial=0))
    pieces: dict[int, list[tuple[int, int]]] = {}  # each line's marked stretches, in it
    for start, end in segments:
        first, last = bisect.bisect_right(starts, start) - 1, bisect.bisect_right(starts, end - 1) - 1
        for n in range(first, last + 1):
            a, b = max(start, starts[n]), min(end, starts[n] + len(lines[n]))
            if a < b:
                pieces.setdefault(n, []).append((a, b))
    html_of: dict[int, str] = {}  # the lines with something marked
    for n, marks in pieces.items():
        if lines[n].strip() in plain:
            continue  # the released notebook's own line: never marked
        if len(marks) == 1 and marks[0] == (starts[n], starts[n] + len(lines[n])):
            html_of[n] = f"<mark>{escaped[n]}</mark>"  # the whole line marked, as it is escaped
            continue
        line, at, parts = starts[n], starts[n], []
        for a, b in marks:
            if a > at:
                parts.append(str(escape(text[at:a])))
            parts.append(f"<mark>{escape(text[a:b])}</mark>")
            at = b
        if at < line + len(lines[n]):
            parts.append(str(escape(text[at:line + len(lines[n])])))
        html_of[n] = "".join(parts)
    shown = []  # the stretches of lines shown: within `context` lines of a marked one (all, with none marked)
    for i in sorted(html_of):
        a, b = max(0, i - context), min(len(lines), i + context + 1)
        if shown and a <= shown[-1][1]:
            shown[-1][1] = max(shown[-1][1], b)
        else:
            shown.append([a, b])
    if not html_of:
        shown = [[0, len(lines)]]
    html, done = [], 0
    for a, b in shown:
        if a > done:
            html.append(f'<span class="fold">⋯ {a - done} line(s)</span>')
        html.extend([html_of.get(n, escaped[n]) for n in range(a, b)] if html_of else escaped[a:b])
        done = b
    if done < len(lines):
        html.append(f'<span class="fold">⋯ {len(lines) - done} line(s)</span>')
    while html and not html[-1]:
        html.pop()
    return Markup("\n".join(html))


@lru_cache(maxsize=None)
def released_lines(notebook: str) -> frozenset[str]:
    """The released notebook's code lines, stripped (not blank ones)."""
    return frozenset(line.strip() for line in boilerplate(notebook).splitlines() if line.strip())


def render(findings, *, made_at: str, source: str, csv_files: list[str]) -> str:
    o = findings.options
    locator = Locator(o.k, max_line_chars=o.max_line_chars, max_code_chars=o.max_code_chars, kept=findings.kept)
    lead = leading(findings, locator)
    linked = {frozenset((r["a"], r["b"])): r["anchor"] for r in lead}
    notebooks = [nb for nb in NOTEBOOKS if any(c.notebook == nb for c in findings.codes)]
    return templates.render(
        "similarity.html.j2", pairs=lead, course_notebooks=notebooks,
        above=sum(p.course >= o.threshold for p in course_pairs(findings)),
        groups=groups(findings, locator, linked), options=o, made_at=made_at, source=source,
        csv_files=csv_files, not_compared=findings.not_compared, computed=findings.computed, reused=findings.reused,
        notebooks=len(findings.codes), students=len({c.owner.name for c in findings.codes}),
        left_out=[c for c in findings.codes if c.left_out],
    )


def notebook_csv(findings, notebook: str) -> str:
    """Every pair's figures for ``notebook``: a row per pair of students, and per student and
    reference document (``reference/...`` and ``jgrade solve``); a column for the whole code and
    for each function holding the larger share (empty where one of the two has no such code);
    then both shares of the whole code."""
    functions = [WHOLE, *NOTEBOOKS[notebook]]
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

    results = [findings.results.get((notebook, f)) for f in functions]

    def score(result, x: str, y: str) -> str:
        """``findings.overlap(notebook, f, x, y).score``, written (empty for no such pair)."""
        if result is None or x not in result.sizes or y not in result.sizes:
            return ""
        if x == y:
            return "1.000" if result.sizes[x] else "0.000"
        return f"{result.overlaps.get((x, y) if x < y else (y, x), NOTHING).score:.3f}"

    def row(a, a_docs, b_name: str, b_file: str, b_docs) -> None:
        cells = [score(result, x, y) if x and y else "" for result, x, y in zip(results, a_docs, b_docs)]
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


#: Two documents with nothing in common.
NOTHING = Overlap(0.0, 0.0)


def _doc(text: str) -> str | None:
    return digest(text) if text.strip() else None


def _module_of(ref, function: str) -> str:
    """The reference file that defines ``function`` (the one of its documents not from jgrade solve)."""
    return next(o.file for o in ref.functions[function] if o.file != SOLVE)


def summary(findings, page: str, made_at: str) -> dict:
    """What the class report's section shows: the pairs of students across the course at or above
    the threshold, most similar first (at most :data:`REPORT_PAIRS`, each with its figure per
    notebook and its row on the page), and where the page is."""
    o = findings.options
    above = [p for p in course_pairs(findings) if p.course >= o.threshold]
    notebooks = [nb for nb in NOTEBOOKS if any(c.notebook == nb for c in findings.codes)]
    shown = sum(len(findings.listed(nb, function)) for (nb, function) in findings.results)
    return {
        "made_at": made_at, "page": page, "threshold": o.threshold,
        "notebooks": len(findings.codes), "students": len({c.owner.name for c in findings.codes}),
        "shown": shown, "pairs_compared": findings.computed + findings.reused, "computed": findings.computed,
        "course_notebooks": notebooks, "course_above": len(above),
        "course_pairs": [{"a": p.a, "b": "" if p.with_reference else p.b, "b_is_reference": p.with_reference,
                          "course": round(p.course, 4),
                          "notebooks": {nb: round(p.notebooks[nb], 4) for nb in notebooks if nb in p.notebooks},
                          "anchor": f"pair-{k + 1}" if k < o.listed else ""}
                         for k, p in enumerate(above[:REPORT_PAIRS])],
    }
