"""What makes a first run cheaper, and what it must not change.

* A function's code is read from its notebook's reading (:class:`~grader.similarity.compare.Reader`)
  instead of on its own: the very same :class:`~grader.similarity.compare.Normalised`, or, where
  that cannot be shown, the function is read on its own;
* the pieces' hashes come from prefix sums, a group's overlaps a few documents at a time, a
  stripped text's pieces from arrays: the same numbers as before;
* the page marks and folds code line by line as it did;
* the collector of reference cycles is paused during a run, which makes none;
* the reference's documents are kept in the gradebook, under a digest of what they are read
  from, and used only while that is unchanged and the text kept is whole and well formed.
"""

from __future__ import annotations

import ast
import gc
import random
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from markupsafe import escape

from exercises.names import NOTEBOOKS
from grader import cli
from grader.layout import ROOT
from grader.similarity import compare, reference
from grader.similarity.code import boilerplate
from grader.similarity.compare import Reader, Stripped, normalise, part_at, strip_ignored
from grader.similarity.page import marked, own_lines
from grader.similarity.store import SimilarityStore

HONEST = ROOT / "bench" / "similarity" / "honest"


def same_reading(a, b) -> bool:
    """Whether two readings of a document are the same, to every array."""
    return (a.code == b.code and a.long_lines == b.long_lines and a.cut == b.cut and a.text == b.text
            and a.stripped.text == b.stripped.text
            and all(np.array_equal(getattr(a.stripped, f), getattr(b.stripped, f)) for f in ("at", "raw_start", "raw_end", "kept"))
            and a._at.dtype == b._at.dtype == np.int64 and np.array_equal(a._at, b._at)
            and a._spans.shape == b._spans.shape and np.array_equal(a._spans, b._spans))


def top_level_functions(text: str) -> list[str]:
    """Each top-level ``def`` of ``text`` with its decorators, as ``student_code`` cuts a function out."""
    lines = text.split("\n")
    found = []
    for node in ast.parse(text).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            first = min([node.lineno, *(d.lineno for d in node.decorator_list)]) - 1
            found.append("\n".join(lines[first:node.end_lineno]))
    return found


def wholes_and_parts() -> dict[str, tuple[str, int]]:
    """``{function: (its file's code, where it starts)}`` for the honest students' files, the
    sample answers' and the reference's documents."""
    parts: dict[str, tuple[str, int]] = {}
    files = sorted(HONEST.glob("*/*.py")) + sorted((ROOT / "samples").rglob("*.py"))
    texts = [f.read_text(encoding="utf-8") for f in files]
    for notebook in NOTEBOOKS:
        ref = reference.reference_code(notebook)
        for docs in ref.functions.values():
            for owner, text in docs.items():
                if owner in ref.whole and (at := part_at(ref.whole[owner], text)) is not None:
                    parts.setdefault(text, (ref.whole[owner], at))
    for whole in texts:
        try:
            functions = top_level_functions(whole)
        except SyntaxError:
            continue
        for text in functions:
            if (at := part_at(whole, text)) is not None:
                parts.setdefault(text, (whole, at))
    return parts


def test_a_function_read_from_its_notebook_is_the_function_read_alone():
    parts = wholes_and_parts()
    reader = Reader(parts)
    texts = [*parts, *sorted({whole for whole, _ in parts.values()})]
    for text in texts:
        assert same_reading(reader.read(text), normalise(text, where=True)), text[:200]
    assert len(parts) > 500
    assert reader.derived > 0.9 * len(parts), "the functions were read on their own, not from their notebooks"


#: Code before a function that changes how what follows it would be read: the function must
#: still be read as it is alone (from the notebook's reading when that is the same, else alone).
BEFORE = [
    "x = (1,\n",  # a bracket left open
    "y = np.\n",  # a dot at a line's end
    "s = '''open\n",  # a string the regex reads on into the function
    's = """never closed\n',
    "case\n",  # a soft keyword, then the function on the next line
    "match x:\n    case\n",
    "import a\n",
    "import a \\\n",  # a line continued into the function
    "from a import\n",
    "class\n",
    "def\n",
    "lazy\n",
    "@\n",
    "x = 1; \\\n",
    "# a comment\n",
    "",
    "\n\n   \n",
    "v = [" + "1, " * 400 + "]\n",  # a line too long: a limit reached
]
FUNCTIONS = [
    "def f(_):\n    return _",
    "def f(x):\n    y = 0\n    return x.abs()",
    "@decorated\ndef f(x):\n    '''Doc.'''\n    return x + 1\n",
    "def f(x):\n    pass\n    return [x,\n            x]",
    "async def f():\n    await g()",
    "def f(x): return x  # trailing",
]
AFTER = ["", "\n", "\nx = 1\n", "\n    as y\n", "\n, b\n", "\n'''\n", "\n\n\ndef g():\n    return 2\n", ".attr\n"]


@pytest.mark.parametrize("before", BEFORE)
def test_code_around_a_function_never_changes_how_it_is_read(before):
    checked = 0
    for function in FUNCTIONS:
        for after in AFTER:
            whole = before + function + after
            at = part_at(whole, function)
            if at is None:
                continue
            reader = Reader({function: (whole, at)}, max_line_chars=200, max_code_chars=5000)
            limits = {"max_line_chars": 200, "max_code_chars": 5000}
            assert same_reading(reader.read(function), normalise(function, where=True, **limits)), (before, function, after)
            assert same_reading(reader.read(whole), normalise(whole, where=True, **limits)), (before, function, after)
            checked += 1
    assert checked


def test_functions_in_random_code_are_read_as_alone():
    rng = random.Random(29)
    lines = ["x = 1", "y = (2,", "3)", "z = np.", "abs(x)", "'''", '"""', "# c", "import a", "from b import (c,",
             "d)", "case _:", "match y:", "pass", "k = 0", "s = 'a;b'; t = 1", "w = \\", "  2", "@dec", "",
             "def g(a):", "    return a", "class C:", "    v = 1", "lambda q: q", "u = [" + "1, " * 60 + "]"]
    derived = total = 0
    for _ in range(400):
        function = "def f(x):\n" + "\n".join("    " + rng.choice(lines) for _ in range(rng.randint(1, 6)))
        whole = "\n".join(rng.choice(lines) for _ in range(rng.randint(0, 6))) + "\n" + function \
            + "\n" + "\n".join(rng.choice(lines) for _ in range(rng.randint(0, 4)))
        at = part_at(whole, function)
        limits = {"max_line_chars": rng.choice([80, 1000]), "max_code_chars": rng.choice([300, 20000])}
        reader = Reader({function: (whole, at)}, **limits)
        assert same_reading(reader.read(whole), normalise(whole, where=True, **limits))
        assert same_reading(reader.read(function), normalise(function, where=True, **limits)), whole
        derived += reader.derived
        total += 1
    assert 0 < derived < total  # both ways were taken


def test_the_in_process_run_writes_what_the_workers_write(run, tmp_path):
    """The class compared in this process (each function read from its notebook, the page
    reusing the documents as read) and by two workers (each document read alone): every CSV
    file and the page byte for byte the same, but for the time the page was made."""
    subs, out, _ = run
    here = tmp_path / "here"
    assert cli.main(["similarity", str(subs), "--out", str(here), "--workers", "1"]) == 0
    names = sorted(p.name for p in (out / "similarity").iterdir())
    assert names == sorted(p.name for p in (here / "similarity").iterdir()) and "pairs.csv" in names
    for name in names:
        assert (here / "similarity" / name).read_bytes() == (out / "similarity" / name).read_bytes(), name

    def page(folder: Path) -> str:
        text = (folder / "similarity.html").read_text(encoding="utf-8")
        return "\n".join(line for line in text.split("\n") if " Made " not in line)

    assert page(here) == page(out)


def test_the_pieces_hashes_are_the_sums_of_their_terms():
    rng = random.Random(3)
    for n in [0, 1, 14, 15, 16, 200, 5000, 70000]:
        code = "".join(rng.choice("V=()[]:,.+-*/defreturn\"S'" + chr(rng.randint(0x80, 0x10FFFF))) for _ in range(n))
        for k in (1, 2, 15, 20):
            fast, slow = compare.piece_hashes(code, k), compare._piece_hashes_by_terms(code, k)
            assert fast.dtype == slow.dtype == np.int64 and np.array_equal(fast, slow), (n, k)


def test_a_group_compared_a_few_documents_at_a_time_has_the_same_figures(monkeypatch):
    texts = {f"d{i}": normalise(t).code for i, t in enumerate(wholes_and_parts()) if i < 60}
    prints = {d: compare._pieces(t, 15, None) for d, t in texts.items()}
    pairs = [(a, b) for a in sorted(prints) for b in sorted(prints) if a < b]
    together = compare.all_overlaps(prints, pairs)
    monkeypatch.setattr(compare, "_ENTRIES", 50)
    assert compare.all_overlaps(prints, pairs) == together
    assert together == {(a, b): compare.fast_overlap(prints[a], prints[b]) for a, b in pairs}


def test_a_group_of_more_than_256_documents_has_the_same_figures():
    """Past 256 documents a pair of them is no longer sorted as 16 bits."""
    rng = random.Random(11)
    base = [normalise(t).code for t in list(wholes_and_parts())[:40]]
    prints = {f"d{i:03d}": compare._pieces(rng.choice(base)[: rng.randint(0, 400)] + rng.choice(base)[:200], 15, None)
              for i in range(300)}
    ids = sorted(prints)
    pairs = [(a, b) for a in ids[:40] for b in ids if a < b]
    assert compare.all_overlaps(prints, pairs) == {(a, b): compare.fast_overlap(prints[a], prints[b]) for a, b in pairs}


def _stripped_as_before(text: str):
    """:meth:`Stripped.of` as it was written first, a match at a time."""
    pieces, places, length, done = [], [], 0, 0
    for m in compare._IGNORED.finditer(text):
        for put, start, end, kept in ((text[done:m.start()], done, m.start(), True),
                                      (compare._PUT[m.lastgroup], m.start(), m.end(), False)):
            if put:
                pieces.append(put)
                places.append((length, start, end, kept))
                length += len(put)
        done = m.end()
    if done < len(text):
        pieces.append(text[done:])
        places.append((length, done, len(text), True))
    table = np.array(places, dtype=np.int64).reshape(-1, 4)
    return "".join(pieces), table[:, 0], table[:, 1], table[:, 2], table[:, 3].astype(bool)


def test_a_stripped_text_has_the_pieces_it_had():
    rng = random.Random(5)
    alphabet = ["'", '"', "#", "\n", "\\", ";", " ", "x", "'''", '"""', "\n  ", "a = 1", "\t", "# c\n"]
    texts = [boilerplate(nb) for nb in NOTEBOOKS] + ["", "x", "\n"]
    texts += ["".join(rng.choice(alphabet) for _ in range(rng.randint(0, 40))) for _ in range(3000)]
    for text in texts:
        s = Stripped.of(text)
        text_, at, raw_start, raw_end, kept = _stripped_as_before(text)
        assert s.text == text_ == strip_ignored(text)
        for new, old in ((s.at, at), (s.raw_start, raw_start), (s.raw_end, raw_end), (s.kept, kept)):
            assert new.dtype == old.dtype and np.array_equal(new, old), repr(text)


def _marked_as_before(text, ranges, context, plain) -> str:
    """:func:`marked` as it was written first, piece by piece and line by line."""
    pieces, at = [], 0
    for start, end in sorted(ranges):
        start, end = max(start, at), min(end, len(text))
        if end <= start:
            continue
        pieces.append((text[at:start], False))
        pieces.append((text[start:end], True))
        at = end
    pieces.append((text[at:], False))
    lines = [[]]
    for piece, mark in pieces:
        for k, part in enumerate(piece.split("\n")):
            if k:
                lines.append([])
            if part:
                lines[-1].append((part, mark))
    has_mark = []
    for n, line in enumerate(lines):
        if any(m for _, m in line) and "".join(p for p, _ in line).strip() in plain:
            lines[n] = [(part, False) for part, _ in line]
        has_mark.append(any(m for _, m in lines[n]))
    marked_at = [i for i, m in enumerate(has_mark) if m]
    near = [False] * len(lines)
    for i in marked_at:
        for j in range(max(0, i - context), min(len(lines), i + context + 1)):
            near[j] = True
    if not marked_at:
        near = [True] * len(lines)
    html, folded = [], 0
    for line, keep in zip(lines, near):
        if not keep:
            folded += 1
            continue
        if folded:
            html.append(f'<span class="fold">⋯ {folded} line(s)</span>')
            folded = 0
        html.append("".join(f"<mark>{escape(p)}</mark>" if m else str(escape(p)) for p, m in line))
    if folded:
        html.append(f'<span class="fold">⋯ {folded} line(s)</span>')
    while html and not html[-1]:
        html.pop()
    return "\n".join(html)


def test_the_page_marks_and_folds_code_as_it_did():
    rng = random.Random(7)
    alphabet = ["a", "b", " ", "\n", "<", "&", "'", '"', "def f():", "x = 1", "\n\n", "    "]
    for _ in range(5000):
        text = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 60)))
        ranges = [(a, a + rng.randint(-2, 20)) for a in (rng.randint(-2, len(text) + 2) for _ in range(rng.randint(0, 5)))]
        lines = [line.strip() for line in text.split("\n")]
        plain = frozenset(rng.sample(lines, min(len(lines), rng.randint(0, 2))))
        context = rng.choice([0, 1, 4])
        assert str(marked(text, ranges, context, plain)) == _marked_as_before(text, ranges, context, plain)
    assert str(own_lines("def f(x):\n    '<Doc>'\n    return x\n", frozenset(["'<Doc>'"]))) == \
        'def f(x):\n<span class="fold">⋯ 1 line(s)</span>\n    return x'


def test_a_run_makes_no_reference_cycles(run, tmp_path):
    """The collector is paused during a run (``collector_paused``): a run must leave nothing
    only it would find."""
    from grader.options import SimilarityOptions
    from grader.similarity import command

    subs, _, _ = run
    options = SimilarityOptions(workers=1)
    command.main(paths=[subs], out=tmp_path / "first", options=options, stream=None)  # imports, caches
    gc.collect()
    was = gc.isenabled()
    gc.disable()
    try:
        command.main(paths=[subs], out=tmp_path / "second", options=options, stream=None)
        assert gc.collect() == 0
    finally:
        if was:
            gc.enable()
    assert gc.isenabled() == was


# --- the reference's documents, kept in the gradebook -----------------------------------------

NOTEBOOK = "03_explicit_jacobian"


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setattr(reference, "_KNOWN", {})
    found = SimilarityStore(tmp_path / "gradebook.sqlite")
    yield found
    found.close()


def documents(ref) -> tuple:
    return (ref.notebook, [(t, list(d.items())) for t, d in ref.functions.items()], list(ref.whole.items()))


def read_again(monkeypatch) -> list[str]:
    """The notebooks whose reference is read from its files from now on."""
    calls = []
    read = reference.read_reference

    def spy(notebook, *args, **kwargs):
        calls.append(notebook)
        return read(notebook, *args, **kwargs)

    monkeypatch.setattr(reference, "read_reference", spy)
    return calls


def test_a_rerun_reads_the_reference_from_the_gradebook(store, monkeypatch):
    expected = documents(reference.read_reference(NOTEBOOK))
    calls = read_again(monkeypatch)
    assert documents(reference.kept_reference(NOTEBOOK, store.kept, store.keep)) == expected
    assert calls == [NOTEBOOK]
    monkeypatch.setattr(reference, "_KNOWN", {})
    assert documents(reference.kept_reference(NOTEBOOK, store.kept, store.keep)) == expected
    assert calls == [NOTEBOOK], "the rerun read the reference's files again"


def test_the_kept_documents_are_not_used_once_a_file_of_the_reference_changes(tmp_path):
    package = tmp_path / "reference"
    package.mkdir()
    for f in reference.PACKAGE.glob("*.py"):
        (package / f.name).write_bytes(f.read_bytes())
    key = reference.sources_key.__wrapped__
    before = key(package)
    assert key(package) == before
    (package / "rigid_motion.py").write_text((package / "rigid_motion.py").read_text() + "\n# changed\n")
    assert key(package) != before
    (package / "new_module.py").write_text("x = 1\n")
    assert len({before, key(package)}) == 2


def test_the_kept_documents_are_not_used_once_a_library_they_looked_at_changes(store, monkeypatch):
    reference.kept_reference("06_singularities", store.kept, store.keep)  # it looks at sympy.simplify.fu
    key = next(iter(store.db.execute("SELECT key FROM similarity_kept")))[0]
    assert "sympy.simplify.fu" in store.kept(key)
    calls = read_again(monkeypatch)
    monkeypatch.setattr(reference, "_KNOWN", {})
    monkeypatch.setattr(reference, "_library_digest", lambda module: "another file")
    reference.kept_reference("06_singularities", store.kept, store.keep)
    assert calls == ["06_singularities"]


def _forgeries(good: str) -> list[str]:
    import json

    kept = json.loads(good)
    tasks = [row[0] for row in kept["functions"]]
    wrong_order = dict(kept, functions=kept["functions"][::-1])
    wrong_type = dict(kept, whole=[[1, "x"]])
    no_file = dict(kept, whole=[["", "x"]])
    twice = dict(kept, whole=kept["whole"] + kept["whole"][:1])
    missing = dict(kept, functions=kept["functions"][:-1])
    other_task = dict(kept, functions=[["not_a_task", kept["functions"][0][1]], *kept["functions"][1:]])
    extra_key = dict(kept, run="os.system('x')")
    deep = "[" * 100_000 + "]" * 100_000
    assert len(tasks) > 1
    return [good[: len(good) // 2], "", "null", "[]", "{}", deep, json.dumps(wrong_order), json.dumps(wrong_type),
            json.dumps(no_file), json.dumps(twice), json.dumps(missing), json.dumps(other_task), json.dumps(extra_key)]


def test_a_kept_text_cut_short_or_not_as_written_is_not_used(store, monkeypatch):
    right = documents(reference.kept_reference(NOTEBOOK, store.kept, store.keep))
    key, good = next(iter(store.db.execute("SELECT key, text FROM similarity_kept")))
    for forged in _forgeries(good):
        store.keep(key, forged)  # with its own digest: well kept, but not what kept_reference writes
        monkeypatch.setattr(reference, "_KNOWN", {})
        calls = read_again(monkeypatch)
        assert documents(reference.kept_reference(NOTEBOOK, store.kept, store.keep)) == right
        assert calls == [NOTEBOOK], forged[:80]
        assert store.kept(key) == good  # read again, and kept in its place
    store.db.execute("UPDATE similarity_kept SET text = ? WHERE key = ?", (good.replace("def ", "def  ", 1), key))
    assert store.kept(key) is None  # the text is not the one its digest was made of


def test_a_gradebook_whose_table_is_not_as_made_keeps_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(reference, "_KNOWN", {})
    path = tmp_path / "gradebook.sqlite"
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE similarity_kept (key TEXT, other BLOB)")
    db.execute("INSERT INTO similarity_kept VALUES ('k', x'00')")
    db.commit()
    db.close()
    store = SimilarityStore(path)
    try:
        assert store.kept("k") is None
        store.keep("k", "text")  # nothing kept, nothing raised
        ref = reference.kept_reference(NOTEBOOK, store.kept, store.keep)
        assert documents(ref) == documents(reference.read_reference(NOTEBOOK))
    finally:
        store.close()
