"""``jgrade similarity`` on a synthetic class: copies are shown, honest students are not.

The class, built from the released notebooks and the right answers in other styles
(``samples/answer_styles/``):

* ``s1`` ... ``s4``: honest students, each writing every function in a style of their own;
* ``copycat``: s1's answers, disguised as a student who copies would (``styles.disguised``:
  every local name renamed, comments and layout gone, independent statements swapped);
* ``refcopy``: the reference's own functions from ``reference/``, disguised the same way;
* ``blank``: the notebooks as released.

A copy must be shown against its source, function by function (every function with enough code
to say anything: ``min_chars``) and for the whole notebook; no pair of honest students, and no
honest student and the reference, may be shown at all. Nothing here starts a kernel.
"""

from __future__ import annotations

import csv
import inspect
import re
import textwrap
from dataclasses import astuple

import numpy as np
import pytest

from exercises.catalog import EXERCISES
from grader import cli, submissions
from grader.course import cells
from grader.course.styles import answer_styles, disguised, student_notebook
from grader.layout import NOTEBOOKS_DIR
from grader.options import SimilarityOptions
from grader.similarity import command
from grader.similarity.code import WHOLE
from grader.similarity.store import SimilarityStore

STYLES = answer_styles()
HONEST = ["s1", "s2", "s3", "s4"]
OPTIONS = SimilarityOptions()


def honest_answers(notebook: str, k: int) -> dict[str, str]:
    return {t: styles[sorted(styles)[k]] for t, styles in STYLES[notebook].items()}


def write_class(folder):
    for notebook, exercise in EXERCISES.items():
        released = cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb")
        for k, student in enumerate(HONEST):
            cells.write(student_notebook(released, honest_answers(notebook, k)), folder / student / f"{notebook}.ipynb")
        copied = {t: disguised(src, seed=n) for n, (t, src) in enumerate(honest_answers(notebook, 0).items())}
        cells.write(student_notebook(released, copied), folder / "copycat" / f"{notebook}.ipynb")
        pasted = {t.name: disguised(textwrap.dedent(inspect.getsource(t.reference)), seed=n)
                  for n, t in enumerate(exercise.tasks)}
        cells.write(student_notebook(released, pasted), folder / "refcopy" / f"{notebook}.ipynb")
        cells.write(released, folder / "blank" / f"{notebook}.ipynb")
    return folder


# ``run``, the class compared once by the command and read back from the gradebook: conftest.py


def shown(findings, notebook: str, function: str) -> set[frozenset]:
    """The pairs shown for one group, as sets of two names ("reference" for the reference)."""
    return {frozenset((p.a.name, p.b.name)) for p in findings.listed(notebook, function)}


def sizable(findings, notebook: str, function: str, *students: str) -> bool:
    """Whether every named student's document of the group has ``min_chars`` to compare."""
    result = findings.results[(notebook, function)]
    owners = findings.owners[(notebook, function)]
    docs = {o.name: d for d, os in owners.items() for o in os}
    return all(result.sizes[docs[s]] >= OPTIONS.min_chars for s in students)


TASKS = [(nb, t.name) for nb, ex in EXERCISES.items() for t in ex.tasks]


def test_the_rerun_reuses_every_figure_from_the_gradebook(run):
    _, _, findings = run
    assert findings.computed == 0 and findings.reused > 0


@pytest.mark.parametrize("notebook", list(EXERCISES))
def test_a_disguised_copy_of_a_classmate_is_shown_for_the_whole_notebook(run, notebook):
    assert frozenset(("copycat", "s1")) in shown(run[2], notebook, WHOLE)


@pytest.mark.parametrize("notebook,task", TASKS, ids=[t for _, t in TASKS])
def test_a_disguised_copy_of_a_classmate_is_shown_for_each_function(run, notebook, task):
    findings = run[2]
    if not sizable(findings, notebook, task, "copycat", "s1"):
        pytest.skip(f"{task}: s1's answer is shorter than min_chars")
    assert frozenset(("copycat", "s1")) in shown(findings, notebook, task)


@pytest.mark.parametrize("notebook", list(EXERCISES))
def test_a_disguised_copy_of_the_reference_is_shown_against_the_reference(run, notebook):
    findings = run[2]
    assert frozenset(("refcopy", "reference")) in shown(findings, notebook, WHOLE)
    tasks = [t.name for t in EXERCISES[notebook].tasks]
    long_enough = [t for t in tasks if sizable(findings, notebook, t, "refcopy")]
    assert len(long_enough) >= len(tasks) // 2, "most reference functions are long enough to be compared"
    for task in long_enough:
        assert frozenset(("refcopy", "reference")) in shown(findings, notebook, task), task


@pytest.mark.parametrize("notebook", list(EXERCISES))
def test_honest_students_are_not_shown(run, notebook):
    findings = run[2]
    for function in [WHOLE, *(t.name for t in EXERCISES[notebook].tasks)]:
        honest = {p for p in shown(findings, notebook, function) if p <= {*HONEST, "reference"}}
        honest -= {frozenset(("s1", "copycat"))}
        assert not honest, f"{notebook} {function or 'whole'}: {[sorted(p) for p in honest]}"


def test_a_blank_notebook_has_no_code_of_its_own(run):
    findings = run[2]
    blank = [c for c in findings.codes if c.owner.name == "blank"]
    assert len(blank) == len(EXERCISES)
    assert all(not c.whole and not c.functions for c in blank)


def test_the_csv_holds_every_pair(run):
    subs, out, findings = run
    students = sorted(p.name for p in subs.iterdir())
    with open(out / "similarity" / "01_rigid_motion.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    pairs = {(r["a"], r["b"]) for r in rows if r["b"] != "reference"}
    assert pairs == {(a, b) for i, a in enumerate(students) for b in students[i + 1:]}
    ref_rows = [r for r in rows if r["b"] == "reference"]
    assert len(ref_rows) == 2 * len(students)  # reference/rigid_motion.py, and jgrade solve
    row = next(r for r in rows if (r["a"], r["b"]) == ("copycat", "s1"))
    assert float(row["whole"]) >= OPTIONS.threshold and float(row["skew"]) >= OPTIONS.threshold
    blank = next(r for r in rows if (r["a"], r["b"]) == ("blank", "copycat"))
    assert blank["whole"] == "" and blank["skew"] == ""  # nothing of blank's own to compare


def test_the_class_report_has_a_section_when_asked_for(run, tmp_path, capsys):
    subs, out, _ = run
    assert cli.main(["report", str(out), "--similarity"]) == 0
    page = (out / "report" / "report.html").read_text(encoding="utf-8")
    section = page.split('<section id="similarity">', 1)[1].split("</section>", 1)[0]
    assert '<a href="../similarity.html">' in section and (out / "similarity.html").exists()
    assert "not a finding that anyone copied" in section
    # the pairs of students across the course, as the page's first table has them, each linking to its row
    rows = re.findall(r"<tr><td>(.*?)</td><td>(.*?)</td><td class=\"n\">(.*?)</td>", section)
    similarity_page = (out / "similarity.html").read_text(encoding="utf-8")
    page_rows = re.findall(r'<details class="course-pair" id="(pair-\d+)"[^>]*><summary><span class="n">\d+</span>'
                           r'<span>(.*?)</span><span>(.*?)</span>', similarity_page)
    assert rows and len(rows) == len(page_rows)
    for (a, b, figure), (anchor, pa, pb) in zip(rows, page_rows):
        assert (a, b) == (pa, pb) and f'href="../similarity.html#{anchor}"' in figure
    assert ("copycat", "s1") in {(a, b) for a, b, _ in rows} and "the reference" in {b for _, b, _ in rows}
    assert cli.main(["report", str(out)]) == 0  # not asked for: no section
    assert 'id="similarity"' not in (out / "report" / "report.html").read_text(encoding="utf-8")
    capsys.readouterr()
    elsewhere = tmp_path / "graded"
    from grader.outputs.gradebook import Gradebook
    Gradebook(elsewhere / "gradebook.sqlite").close()
    assert cli.main(["report", str(elsewhere), "--similarity"]) == 2
    assert "jgrade similarity has kept nothing here" in capsys.readouterr().err


@pytest.mark.parametrize("notebook", list(EXERCISES))
def test_the_fast_overlap_is_copydetects_to_the_last_digit(notebook):
    """``fingerprint``, ``fast_overlap`` and ``all_overlaps`` compute copydetect's figures their own way (their own
    hash of a piece, the same in every process; the union of pieces on sorted positions): on every
    pair of a notebook's sample answers, disguised copies and reference functions they must equal
    copydetect's ``compare_files`` on its own ``CodeFingerprint`` of the same normalised code,
    with the released code taken out as copydetect takes boilerplate out."""
    import io

    from copydetect import CodeFingerprint, compare_files

    from grader.similarity.code import boilerplate, reference_code
    from grader.similarity.compare import all_overlaps, fast_overlap, fingerprint, normalise

    released = normalise(boilerplate(notebook)).code
    theirs_bp = np.unique(np.fromiter(CodeFingerprint("b.py", OPTIONS.k, 1, filter=False,
                                                      fp=io.StringIO(released)).hashes, dtype=np.int64))
    ours_bp = np.unique(fingerprint(boilerplate(notebook), OPTIONS.k).hashes)
    docs = []
    for task, styles in STYLES[notebook].items():
        docs += [*styles.values(), *(disguised(s, seed=1) for s in styles.values())]
        docs += list(reference_code(notebook).functions[task].values())
    docs += ["", "x = 1\n", "y = 2\n" * 40, *reference_code(notebook).whole.values()]
    ours = [fingerprint(d, OPTIONS.k, ours_bp) for d in docs]
    theirs = [CodeFingerprint("d.py", OPTIONS.k, 1, boilerplate=theirs_bp, filter=False,
                              fp=io.StringIO(normalise(d).code)) for d in docs]
    pairs = [(f"{i:03d}", f"{j:03d}") for i in range(len(docs)) for j in range(i, len(docs))]
    together = all_overlaps({f"{i:03d}": p for i, p in enumerate(ours)}, pairs)  # what a group computes
    compared = 0
    for i in range(len(docs)):
        assert ours[i].coverage == (int(theirs[i].token_coverage) if theirs[i].filtered_code else 0)
        for j in range(i, len(docs)):
            _, shares, _ = compare_files(theirs[i], theirs[j])
            expected = tuple(round(min(float(x), 1.0), 4) for x in shares)
            assert astuple(fast_overlap(ours[i], ours[j])) == expected, (docs[i][:80], docs[j][:80])
            assert astuple(together[(f"{i:03d}", f"{j:03d}")]) == expected, (docs[i][:80], docs[j][:80])
            compared += 1
    assert compared >= 300
