"""How ``jgrade similarity`` reads code, and what its command line and benchmark take.

* the tokeniser (``grader.similarity.tokens``) reads every file the repository holds as Pygments'
  Python lexer does, token for token, and so does it code mangled at random;
* a statement that does nothing (``pass``, a constant stored in a name nothing reads) is not
  compared, so a copy padded with them is its original, and nothing a student's code reads is lost;
* a piece's hash is the same in every process (the gradebook keeps the common pieces by hash), so a
  student added in a new process costs only that student's pairs;
* ``--common-share`` and ``--common-min`` reach the comparison, and bad values are plain errors;
* ``tools/similarity_vs_dolos.py --honest-from`` takes a student once every file is complete;
* the class report still reads what an older run kept (per-notebook pairs, no pairs across the course).

Nothing here starts a kernel; the test with a student added runs ``jgrade similarity`` twice.
"""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import pytest
from pygments.lexers.python import PythonLexer
from pygments.token import Comment, Name, String, Text

from grader import cli
from grader.course import cells
from grader.layout import NOTEBOOKS_DIR, ROOT
from grader.options import SimilarityOptions
from grader.similarity.compare import fingerprint, normalise, piece_hashes, strip_ignored
from grader.similarity.tokens import tokens

_FIXED = (Name.Builtin, Name.Exception, Name.Variable.Magic)


def _kind(ttype) -> str:
    """What the comparison made of a Pygments token before it had a tokeniser of its own."""
    return ("" if ttype in Text or ttype in Comment else "string" if ttype in String
            else "F" if ttype in Name.Function else "O" if ttype in Name.Class
            else "@V" if ttype in Name.Decorator else "fixed" if any(ttype in f for f in _FIXED)
            else "V" if ttype in Name else "text")


def _stream(pairs) -> list[tuple[int, str, str]]:
    """``(position, kind, text)`` of every token that is not layout, a string's pieces taken together."""
    out: list[tuple[int, str, str]] = []
    for i, kind, value in pairs:
        if kind == "string" and out and out[-1][1] == "string" and out[-1][0] + len(out[-1][2]) == i:
            out[-1] = (out[-1][0], "string", out[-1][2] + value)
        elif kind:
            out.append((i, kind, value))
    return out


def pygments(source: str):
    return _stream((i, _kind(t), v) for i, t, v in PythonLexer().get_tokens_unprocessed(source))


def ours(source: str):
    return _stream(tokens(source))


def corpus() -> list[str]:
    """Every Python text the repository holds that a student's could look like: the sample
    answers, the honest students, the reference, the course notebooks' code cells."""
    files = [*sorted((ROOT / "samples" / "answer_styles").glob("*.py")), *sorted((ROOT / "reference").glob("*.py")),
             *sorted((ROOT / "bench" / "similarity" / "honest").glob("*/*.py"))]
    texts = [f.read_text(encoding="utf-8") for f in files]
    for nb in sorted(NOTEBOOKS_DIR.glob("*.ipynb")):
        texts.append("\n\n".join(c.source for c in cells.read(nb).cells if c.cell_type == "code"))
    return texts


def test_the_tokens_are_pygments_on_every_file_of_the_repository():
    texts = corpus()
    assert len(texts) >= 15
    for text in texts:
        source = strip_ignored(text)
        assert ours(source) == pygments(source)


def test_the_tokens_are_pygments_on_code_mangled_at_random():
    """Pieces that change Pygments' state (``def``, ``class``, ``import``, ``from``, ``match``,
    a decorator, a prefixed or unclosed string, odd numbers and characters) put anywhere."""
    rng = random.Random(29)
    texts = [strip_ignored(t) for t in corpus()[:12]]
    pieces = ["@", "$", "?", "!", "\\", "\\\n", "match ", "case _:", "class ", "class (", "def ", "def\n", "from ",
              "import ", " as ", ",", ".", "..", "1j", "0x1F", "1e5", ".5", "1_000", "f'S'", "rb'S'", "bu'S'", "'",
              "'S'", "yield from ", "yield  from", "None", "self", ".abs", " abs", "__init__", "__name__", "é", "·",
              "\u2028", "\xa0", "\t", "\n", "lazy import x", "match(", "case =", "raise E from None", "from . import abs"]
    for _ in range(400):
        text = rng.choice(texts)
        start = rng.randrange(len(text))
        mangled = list(text[start:start + rng.randrange(50, 500)])
        for _ in range(rng.randrange(1, 10)):
            mangled.insert(rng.randrange(len(mangled) + 1), rng.choice(pieces))
        source = strip_ignored("".join(mangled))
        assert ours(source) == pygments(source), source


PLAIN = """def velocity(q, dq):
    total = 0
    J = np.zeros((6, len(q)))
    for i in range(len(q)):
        J[:, i] = column(q, i)
        total += 1
    return J @ dq
"""
PADDED = """def velocity(q, dq):
    total = 0
    _unused = 0
    J = np.zeros((6, len(q)))
    pass
    for i in range(len(q)):
        J[:, i] = column(q, i)
        _check = None
        total += 1
        _flag = False
    _note = []
    return J @ dq
"""


def test_a_statement_that_does_nothing_is_not_compared():
    assert normalise(PADDED).code == normalise(PLAIN).code
    assert "V=0" in normalise(PLAIN).code  # total is read (total += 1): kept
    # a keyword argument on a line of its own is inside brackets: not a statement
    assert normalise("f(a,\n  b = 1)\n").code == "V(V,V=1)"
    # a constant read later, or stored in an attribute or an item, does something
    assert normalise("tol = 1e-9\nok = abs(x) < tol\n").code == "V=1e-9V=abs(V)<V"
    assert normalise("self.x = 0\nd[k] = None\n").code == "self.V=0V[V]=None"


def test_where_the_code_is_survives_the_statements_left_out():
    doc = normalise(PADDED, where=True)
    found = [PADDED[a:b] for a, b in doc.tokens(0, len(doc.code))]
    assert "".join("".join(found).split()) == "".join(PLAIN.split())  # what is left maps back to the plain lines
    assert not any("_unused" in piece or "pass" in piece for piece in found)


def test_a_pieces_hash_is_the_same_in_every_process():
    code = normalise(PLAIN).code
    script = ("import sys; sys.path.insert(0, sys.argv[1]); from grader.similarity.compare import piece_hashes; "
              f"print(piece_hashes({code!r}, 15).tolist())")
    seen = {subprocess.run([sys.executable, "-c", script, str(ROOT)], capture_output=True, text=True, check=True,
                           env={"PYTHONHASHSEED": seed, "PATH": "/usr/bin:/bin"}).stdout for seed in ("1", "2")}
    assert seen == {f"{piece_hashes(code, 15).tolist()}\n"}
    assert fingerprint(PLAIN, 15).unique.size == len(set(code[i:i + 15] for i in range(len(code) - 14)))


def _record(monkeypatch) -> dict:
    from grader.similarity import command

    seen: dict = {}
    monkeypatch.setattr(command, "main", lambda **kwargs: seen.update(kwargs) or 0)
    return seen


def test_common_share_and_common_min_reach_the_comparison(monkeypatch, capsys):
    seen = _record(monkeypatch)
    assert cli.main(["similarity", "subs", "--out", "o", "--common-share", "0.5", "--common-min", "3"]) == 0
    assert (seen["options"].common_share, seen["options"].common_min) == (0.5, 3)
    assert cli.main(["similarity", "subs", "--out", "o"]) == 0
    default = SimilarityOptions()
    assert (seen["options"].common_share, seen["options"].common_min) == (default.common_share, default.common_min)
    for bad, said in ((["--common-share", "0"], "--common-share must be a share"),
                      (["--common-share", "1.5"], "--common-share must be a share"),
                      (["--common-share", "nan"], "--common-share must be a share"),
                      (["--common-min", "0"], "--common-min must be a number of students"),
                      (["--common-min", "two"], "invalid int value")):
        with pytest.raises(SystemExit) as stop:
            cli.main(["similarity", "subs", "--out", "o", *bad])
        assert stop.value.code == 2 and said in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["similarity", "--help"])
    helped = " ".join(capsys.readouterr().out.split())
    assert "--common-share SHARE" in helped and "1 keeps every piece" in helped and "--common-min STUDENTS" in helped


def test_the_benchmark_takes_an_honest_student_once_complete(tmp_path):
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import similarity_vs_dolos as bench
    finally:
        sys.path.remove(str(ROOT / "tools"))
    from exercises.catalog import EXERCISES
    from grader.course.styles import answer_styles

    styles = answer_styles()
    for student, pick in (("s01", 0), ("s02", 1)):
        for notebook, tasks in styles.items():
            text = "import numpy as np\n\n\n" + "\n\n".join(
                versions[sorted(versions)[pick % len(versions)]] for versions in tasks.values())
            (tmp_path / student / f"{notebook}.py").parent.mkdir(exist_ok=True)
            (tmp_path / student / f"{notebook}.py").write_text(text, encoding="utf-8")
    (tmp_path / "s03").mkdir()
    (tmp_path / "s03" / "01_rigid_motion.py").write_text((tmp_path / "s01" / "01_rigid_motion.py").read_text())
    said = []
    found = bench.honest_from(tmp_path, stream=type("S", (), {"write": lambda self, t: said.append(t)})())
    assert sorted(found) == ["s01", "s02"] and "s03: left out, not complete yet" in "".join(said)
    first = next(iter(EXERCISES.values()))
    assert set(found["s01"][first.name]) == {t.name for t in first.tasks}
    task = first.tasks[0].name
    assert found["s01"][first.name][task].startswith(f"def {task}(")
    # a def that renames the stub's parameter goes in as it is; one that keeps them, into the stub
    released = cells.read(NOTEBOOKS_DIR / f"{first.name}.ipynb")
    own = found["s01"][first.name][task]
    renamed = own.replace(f"def {task}(", f"def {task}(renamed_", 1)
    stub = next(c.source for c in released.cells if cells.role(c) == "answer" and cells.function_of(c) == task)
    for answer, into_stub in ((own, True), (renamed, False)):
        nb = bench._answered(released, {task: answer})
        cell = next(c for c in nb.cells if cells.role(c) == "answer" and cells.function_of(c) == task)
        if into_stub:
            assert cell.source.startswith(stub.split("raise NotImplementedError")[0].rstrip())
        else:
            assert cell.source == renamed.rstrip() + "\n"


def test_a_student_added_in_a_new_process_reuses_the_others_figures(tmp_path):
    """The gradebook keeps the pieces most of the class shares by hash: in a new process (another
    ``PYTHONHASHSEED``), with a student more, every pair of the others whose common pieces did not
    change is read back, not compared again (with Python's own string hash, as copydetect's, a
    new process found the kept pieces changed in every group that had any, and compared 75 % of
    the pairs again here)."""
    from test_similarity import write_class

    subs = write_class(tmp_path / "subs")
    for path in subs.glob("*/*.ipynb"):  # two notebooks are enough, and twice as fast
        if not path.name.startswith(("01_", "03_")):
            path.unlink()
    aside = tmp_path / "aside"
    (subs / "s4").rename(aside)
    out = tmp_path / "out"
    said = []
    for seed in ("1", "2"):
        if seed == "2":
            aside.rename(subs / "s4")
        done = subprocess.run([str(ROOT / ".venv" / "bin" / "jgrade"), "similarity", str(subs), "--out", str(out),
                               "--workers", "1", "--common-min", "3"], capture_output=True, text=True, check=True, cwd=ROOT,
                              env={"PYTHONHASHSEED": seed, "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
        said.append(done.stdout)
    import re

    compared, reused = map(int, re.search(r"(\d+) pair\(s\) compared, (\d+) reused", said[1]).groups())
    assert reused > (compared + reused) / 2, said  # 160 of 243 (with Python's string hash: 60)


def test_the_class_report_still_reads_what_an_older_run_kept(run, tmp_path):
    """A gradebook whose last ``jgrade similarity`` ran before the pairs across the course were
    kept for the report: its per-notebook pairs are listed, and the section says to run it again."""
    import shutil

    from grader.similarity.store import SimilarityStore

    _, out, _ = run
    copy = tmp_path / "results"
    shutil.copytree(out, copy)
    store = SimilarityStore(copy / "gradebook.sqlite")
    try:
        latest = store.latest()
        older = {k: v for k, v in latest.items() if not k.startswith("course_") and k != "students"}
        older["pairs"] = [{"notebook": "01_rigid_motion", "function": "skew", "a": "copycat (01_rigid_motion.ipynb)",
                           "b": "s1 (01_rigid_motion.ipynb)", "b_is_reference": False, "score": 1.0}]
        store.set_latest(older)
    finally:
        store.close()
    assert cli.main(["report", str(copy), "--similarity"]) == 0
    page = (copy / "report" / "report.html").read_text(encoding="utf-8")
    section = page.split('<section id="similarity">', 1)[1].split("</section>", 1)[0]
    assert "Run <code>jgrade similarity</code> again" in section
    assert "<td>copycat (01_rigid_motion.ipynb)</td><td>s1 (01_rigid_motion.ipynb)</td>" in section
