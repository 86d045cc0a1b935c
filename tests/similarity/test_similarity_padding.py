"""``jgrade similarity`` on copies padded with what the comparison ignores anyway.

A copy can be padded with comments, blank lines, trailing whitespace, long docstrings and string
literals, long names, tabs, CRLF line ends, line continuations, a statement spread over lines or
statements joined with ``;``, and a huge string constant nobody uses. The comparison takes all of
that out (names, strings, comments, layout), so a padded copy must score as high as the
unpadded, verbatim copy against the original, and be listed where that copy is: no size limit
may be measured on the padding, and no padding may push the copied code out of what is
compared. Nothing here starts a kernel.
"""

from __future__ import annotations

import ast
import builtins
import csv
import io
import random
import tokenize

import nbformat
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exercises.catalog import EXERCISES
from grader import cli
from grader.course import cells
from grader.course.styles import answer_styles, student_notebook
from grader.layout import NOTEBOOKS_DIR
from grader.options import SimilarityOptions
from grader.similarity.code import WHOLE, Owner, boilerplate, student_code
from grader.similarity.compare import GroupJob, Stripped, compare_group, normalise, strip_ignored

STYLES = answer_styles()
OPTIONS = SimilarityOptions()
#: Characters a comment may hold besides letters: non-ASCII, and controls Python does not end a
#: line at (``str.splitlines`` does, at most of them).
ODD = "é漢\u2028\u2029\x1c\x1d\x1e\x0b\x0c\x85\u00a0\t\x7f"


def answers(notebook: str, k: int = 0) -> dict[str, str]:
    return {t: styles[sorted(styles)[k]] for t, styles in STYLES[notebook].items()}


# --- paddings: each takes a cell's valid Python source and returns it padded, still valid ---

def _tokens(source: str) -> list[tokenize.TokenInfo]:
    return list(tokenize.generate_tokens(io.StringIO(source).readline))


def _offset(source: str):
    """A function from a tokenize ``(row, col)`` to an index into ``source`` (rows end at ``\\n``
    only, as Python's do: never at the other breaks ``str.splitlines`` knows)."""
    starts = [0]
    for line in source.split("\n"):
        starts.append(starts[-1] + len(line) + 1)
    return lambda rc: starts[rc[0] - 1] + rc[1]


def _replace(source: str, edits: list[tuple[int, int, str]]) -> str:
    """``source`` with each ``(start, end, text)`` (none overlapping) put in for ``source[start:end]``."""
    out, done = [], 0
    for start, end, text in sorted(edits, key=lambda e: (e[0], e[1])):
        out += [source[done:start], text]
        done = end
    return "".join(out) + source[done:]


def _insert(source: str, edits: list[tuple[int, str]]) -> str:
    """``source`` with each ``(index, text)`` inserted."""
    return _replace(source, [(at, at, text) for at, text in edits])


def _filler(rng: random.Random, size: int, alphabet: str) -> str:
    """``size`` characters of ``alphabet``, in an order ``rng`` draws (a slice of a random pool)."""
    pool = "".join(rng.choices(alphabet, k=997))
    start = rng.randrange(len(pool))
    return ((pool[start:] + pool) * (size // len(pool) + 1))[:size]


def _line_ends(source: str) -> list[int]:
    """Where each line's code ends, outside strings and continuations (before its newline)."""
    at = _offset(source)
    return [at(t.start) for t in _tokens(source) if t.type in (tokenize.NEWLINE, tokenize.NL)]


def _line_starts(source: str) -> list[int]:
    """Where a line may be put in: the start of every line not inside a string or a continuation."""
    at = _offset(source)
    return [0, *(at(t.end) for t in _tokens(source) if t.type in (tokenize.NEWLINE, tokenize.NL)
                 if at(t.end) < len(source))]


def long_comments(source, rng, size):
    """A comment of ``size`` characters (with non-ASCII and control characters) at every line's end."""
    return _insert(source, [(e, "  # " + _filler(rng, size, "abc xyz" + ODD)) for e in _line_ends(source)])


def type_comments(source, rng, size):
    return _insert(source, [(e, "  # type: " + "ignore" * max(1, size // 6)) for e in _line_ends(source)])


def comment_lines(source, rng, size):
    """A line of nothing but a long comment before every line."""
    return _insert(source, [(s, " " * rng.randrange(9) + "# " + _filler(rng, size, "abc " + ODD) + "\n")
                            for s in _line_starts(source)])


def blank_lines(source, rng, size):
    return _insert(source, [(s, (" " * rng.randrange(5) + "\n") * (1 + size % 5)) for s in _line_starts(source)])


def trailing_whitespace(source, rng, size):
    return _insert(source, [(e, _filler(rng, 1 + size % 17, " \t\x0c")) for e in _line_ends(source)])


def long_strings(source, rng, size):
    """Every string literal, docstrings and f-strings included, lengthened inside its quotes."""
    at = _offset(source)
    edits = []
    for t in _tokens(source):
        if t.type == tokenize.STRING:
            body = t.string.lstrip("rRbBuUfF")
            quote = body[:3] if body[:3] in ('"""', "'''") else body[0]
            edits.append((at(t.start) + len(t.string) - len(body) + len(quote), _filler(rng, size, "abc xyz")))
    return _insert(source, edits)


def long_names(source, rng, size):
    """Every name a function binds (its parameters and locals) renamed to a long one."""
    tree = ast.parse(source)
    bound = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    bound |= {a.arg for a in ast.walk(tree) if isinstance(a, ast.arg)}
    bound -= set(dir(builtins)) | {"self", "cls"}
    renamed = {name: f"{name}_{'ñ' * size}" for name in bound}
    at, edits, previous = _offset(source), [], None
    for t in _tokens(source):
        if t.type == tokenize.NAME and t.string in renamed and not (previous and previous.string == "."):
            edits.append((at(t.start), t.end, renamed[t.string]))
        if t.type not in (tokenize.NL, tokenize.COMMENT):
            previous = t
    return _replace(source, [(start, at(end), name) for start, end, name in edits])


def continuations(source, rng, size):
    """Lines broken with a backslash between tokens, the next line indented anyhow."""
    at, edits, previous = _offset(source), [], None
    for t in _tokens(source):
        if (previous is not None and previous.type not in (tokenize.NEWLINE, tokenize.NL, tokenize.INDENT,
                                                           tokenize.DEDENT, tokenize.COMMENT, tokenize.ENCODING)
                and t.type in (tokenize.NAME, tokenize.OP, tokenize.NUMBER, tokenize.STRING) and rng.random() < 0.3):
            edits.append((at(t.start), " \\\n" + " " * rng.randrange(1 + size % 13)))
        previous = t
    return _insert(source, edits)


def spread(source, rng, size):
    """Every bracketed expression spread over lines, a token or so a line."""
    at, edits, depth = _offset(source), [], 0
    for t in _tokens(source):
        if t.type == tokenize.OP and t.string in ")]}":
            depth -= 1
        if depth > 0 and t.type not in (tokenize.NL, tokenize.COMMENT) and rng.random() < 0.5:
            edits.append((at(t.start), "\n" * (1 + size % 3) + " " * rng.randrange(20)))
        if t.type == tokenize.OP and t.string in "([{":
            depth += 1
    return _insert(source, edits)


def semicolons(source, rng, size):
    """Neighbouring simple statements joined on one line with ``;``, and a ``;`` after others."""
    tree = ast.parse(source)
    at = _offset(source)
    cuts = []
    compound = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.If, ast.For, ast.AsyncFor, ast.While,
                ast.With, ast.AsyncWith, ast.Try, ast.Match) + ((ast.TryStar,) if hasattr(ast, "TryStar") else ())
    for node in ast.walk(tree):
        for body in (getattr(node, f, None) for f in ("body", "orelse", "finalbody")):
            if not isinstance(body, list):
                continue
            for a, b in zip(body, body[1:]):
                if not isinstance(a, compound) and not isinstance(b, compound):
                    cuts.append((at((a.end_lineno, a.end_col_offset)), at((b.lineno, b.col_offset)),
                                 ";" + " " * rng.randrange(3)))
                elif not isinstance(a, compound):
                    cuts.append((at((a.end_lineno, a.end_col_offset)), at((a.end_lineno, a.end_col_offset)), ";"))
    return _replace(source, cuts)


def tabs(source, rng, size):
    """Indentation in tabs, four spaces to a tab."""
    out = []
    for line in source.split("\n"):
        body = line.lstrip(" ")
        depth = len(line) - len(body)
        out.append("\t" * (depth // 4) + " " * (depth % 4) + body)
    return "\n".join(out)


def crlf(source, rng, size):
    return source.replace("\n", "\r\n")


#: The paddings, in the order they are put on (those that move code first, line ends last).
PADDINGS = {f.__name__: f for f in (semicolons, spread, continuations, long_names, long_strings, long_comments,
                                     type_comments, comment_lines, blank_lines, trailing_whitespace, tabs, crlf)}


def padded(source: str, kinds, seed: int, size: int) -> str:
    """``source`` (a cell that parses) with the paddings ``kinds`` put on, in :data:`PADDINGS` order."""
    rng = random.Random(seed)
    for name, pad in PADDINGS.items():
        if name in kinds:
            source = pad(source, rng, size)
            ast.parse(source)  # the generator's own check: still a program Python reads
    return source


def unused_constant(size: int) -> str:
    """A cell holding a string constant of ``size`` characters in short lines, used by nothing."""
    line = "padding, " * 8 + "\n"
    return "UNUSED = '''\n" + line * (size // len(line) + 1) + "'''\n"


def padded_notebook(notebook: str, kinds, seed: int, size: int, constant: int = 0):
    """The original's notebook with every code cell the student wrote padded; ``constant``: a cell
    of an unused string constant that long before the first answer."""
    released = cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb")
    nb = student_notebook(released, answers(notebook))
    plain = {c.source for c in released.cells}
    first = None
    for k, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and cell.source not in plain:
            first = k if first is None else first
            cell.source = padded(cell.source, kinds, seed + k, size)
    if constant:
        nb.cells.insert(first, nbformat.v4.new_code_cell(unused_constant(constant)))
    return nb


# --- the figures, without the command: each group compared as jgrade similarity compares it ---

def figures(notebook: str, original, copy) -> dict[str, tuple]:
    """``{group: (original's size, copy's size, overlap, pairs listed)}`` for the whole code and
    each function of the original."""
    exercise = EXERCISES[notebook]
    a = student_code(original, exercise, Owner("original", "a.ipynb"), OPTIONS)
    b = student_code(copy, exercise, Owner("copy", "b.ipynb"), OPTIONS)
    found = {}
    for group in [WHOLE, *a.functions]:
        x = a.whole if group == WHOLE else a.functions[group]
        y = b.whole if group == WHOLE else b.functions.get(group, "")
        job = GroupJob(notebook, group, {"a": x, "b": y}, {}, boilerplate(notebook), OPTIONS.k, OPTIONS.threshold,
                       OPTIONS.min_chars)
        result = compare_group(job)
        found[group] = (result.sizes["a"], result.sizes["b"], result.overlaps.get(("a", "b")), result.listed)
    return found


def assert_as_high_as_verbatim(notebook: str, copy) -> None:
    """The copy scores against the original what a verbatim copy scores (1: all of it), and is
    listed wherever the original has enough code to be."""
    original = student_notebook(cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb"), answers(notebook))
    for group, (size_a, size_b, overlap, listed) in figures(notebook, original, copy).items():
        name = group or "whole"
        if not size_a:
            continue
        assert overlap is not None and overlap.score == 1.0, f"{name}: {overlap} (sizes {size_a}, {size_b})"
        if size_a >= OPTIONS.min_chars:
            assert ("a", "b") in listed, f"{name}: not listed (sizes {size_a}, {size_b})"


# --- the tests ---

def test_a_copy_with_a_1001_character_comment_on_every_line_is_compared(tmp_path):
    """The case as reported: every line of the copy carries a comment just over the old line limit."""
    notebook = "01_rigid_motion"
    released = cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb")
    original = student_notebook(released, answers(notebook))
    copy = student_notebook(released, answers(notebook))
    plain = {c.source for c in released.cells}
    for cell in copy.cells:
        if cell.cell_type == "code" and cell.source not in plain:
            cell.source = "\n".join(line + "  # " + "x" * 1001 for line in cell.source.split("\n"))
    subs = tmp_path / "submissions"
    cells.write(original, subs / "original" / f"{notebook}.ipynb")
    cells.write(copy, subs / "padded" / f"{notebook}.ipynb")
    out = tmp_path / "out"
    assert cli.main(["similarity", str(subs), "--out", str(out), "--workers", "1"]) == 0
    with open(out / "similarity" / f"{notebook}.csv", newline="") as f:
        row = next(r for r in csv.DictReader(f) if (r["a"], r["b"]) == ("original", "padded"))
    for column in ["whole", *(t.name for t in EXERCISES[notebook].tasks)]:
        assert row[column] == "1.000", (column, row)
    page = (out / "similarity.html").read_text(encoding="utf-8")
    whole = page.split(f'<section id="{notebook}-whole"', 1)[1].split("</section>", 1)[0]
    assert f"padded ({notebook}.ipynb)" in whole and f"original ({notebook}.ipynb)" in whole
    assert 'id="left-out"' not in page  # nothing of the copy was left out


@pytest.mark.parametrize("kind", list(PADDINGS))
@pytest.mark.parametrize("size", [3, 1001])
def test_each_padding_alone_changes_nothing(kind, size):
    assert_as_high_as_verbatim("03_explicit_jacobian", padded_notebook("03_explicit_jacobian", {kind}, 7, size))


@pytest.mark.parametrize("notebook", list(EXERCISES))
def test_every_padding_at_once_changes_nothing(notebook):
    assert_as_high_as_verbatim(notebook, padded_notebook(notebook, set(PADDINGS), 11, 1500, constant=20_000))


def test_a_huge_unused_constant_hides_nothing_after_it():
    """A string constant longer than a whole document may be, before every answer."""
    notebook = "02_velocity_propagation"
    assert_as_high_as_verbatim(notebook, padded_notebook(notebook, set(), 0, 0,
                                                         constant=3 * OPTIONS.max_code_chars))


@settings(max_examples=30, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(kinds=st.sets(st.sampled_from(sorted(PADDINGS))), seed=st.integers(0, 2**16),
       size=st.sampled_from([1, 40, 999, 1001, 2500]), constant=st.sampled_from([0, 500, 120_000]),
       notebook=st.sampled_from(sorted(EXERCISES)))
def test_any_mix_of_paddings_changes_nothing(kinds, seed, size, constant, notebook):
    assert_as_high_as_verbatim(notebook, padded_notebook(notebook, kinds, seed, size, constant))


def assert_marks_land_on_code(text: str) -> None:
    """Each character of ``text``'s compared code comes from a token of ``text`` it stands for: a
    name from a name, a string's from a string literal, anything else from itself (where the
    page marks what two documents share)."""
    assert Stripped.of(text).text == strip_ignored(text)
    doc = normalise(text, where=True)
    for j, char in enumerate(doc.code):
        start, end = doc.original(j, j + 1)
        raw = text[start:end]
        if char in "VFO" and raw.isidentifier() or char in '"S' and raw[-1:] in "'\"" or char == "@" == raw[:1]:
            continue
        assert char in raw and raw == raw.strip(), (j, char, raw[:80])


@given(kinds=st.sets(st.sampled_from(sorted(PADDINGS))), seed=st.integers(0, 2**16),
       size=st.sampled_from([1, 40, 1001]), notebook=st.sampled_from(sorted(EXERCISES)))
@settings(max_examples=15, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
def test_the_page_marks_the_code_itself_in_a_padded_copy(kinds, seed, size, notebook):
    copy = padded_notebook(notebook, kinds, seed, size)
    assert_marks_land_on_code(student_code(copy, EXERCISES[notebook], Owner("copy", "b.ipynb"), OPTIONS).whole)


@pytest.fixture(scope="module")
def padded_class(tmp_path_factory):
    """The original, a verbatim copy and a copy with every padding, for every notebook, compared
    by the command."""
    root = tmp_path_factory.mktemp("padded")
    subs = root / "submissions"
    for notebook in EXERCISES:
        released = cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb")
        for student in ("original", "verbatim"):
            cells.write(student_notebook(released, answers(notebook)), subs / student / f"{notebook}.ipynb")
        cells.write(padded_notebook(notebook, set(PADDINGS), 5, 1200, constant=150_000),
                    subs / "padded" / f"{notebook}.ipynb")
    out = root / "out"
    assert cli.main(["similarity", str(subs), "--out", str(out), "--workers", "2"]) == 0
    return out


@pytest.mark.parametrize("notebook", list(EXERCISES))
def test_the_padded_copy_is_in_the_csv_as_the_verbatim_copy_is(padded_class, notebook):
    with open(padded_class / "similarity" / f"{notebook}.csv", newline="") as f:
        rows = {(r["a"], r["b"]): r for r in csv.DictReader(f)}
    verbatim, padded_row = rows[("original", "verbatim")], rows[("original", "padded")]
    for column in ["whole", *(t.name for t in EXERCISES[notebook].tasks)]:
        assert verbatim[column] != "" and padded_row[column] != "", column
        assert float(padded_row[column]) >= float(verbatim[column]), (column, padded_row[column], verbatim[column])


def test_the_padded_copy_is_on_the_page_wherever_the_verbatim_copy_is(padded_class):
    page = (padded_class / "similarity.html").read_text(encoding="utf-8")
    for notebook in EXERCISES:
        for function in [WHOLE, *(t.name for t in EXERCISES[notebook].tasks)]:
            anchor = f'<section id="{notebook}-{function or "whole"}"'
            section = page.split(anchor, 1)[1].split("</section>", 1)[0]
            if f"verbatim ({notebook}.ipynb)" in section:
                assert f"padded ({notebook}.ipynb)" in section, (notebook, function or "whole")
