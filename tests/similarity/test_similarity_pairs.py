"""``jgrade similarity`` across the course: one row per pair of students, first.

On the synthetic class of ``test_similarity`` (honest ``s1`` ... ``s4``, ``copycat`` a disguised copy
of s1, ``refcopy`` the reference disguised, ``blank``): ``similarity/pairs.csv`` holds a row per
pair of students and per student with the reference, its course-wide figure the mean of the
pair's notebook figures; the page leads with those pairs, each row a ``<details>`` opening the
pair's notebooks side by side, each function's figure, and the short functions the two wrote
identically (listed nowhere else). Code the whole class shares raises no pair. A rerun writes
the same page from what the gradebook keeps. Nothing here starts a kernel.
"""

from __future__ import annotations

import csv
import re

import pytest

from exercises.catalog import EXERCISES
from grader import cli
from grader.options import SimilarityOptions
from grader.similarity.code import WHOLE
from grader.similarity.compare import GroupJob, compare_group

from browser import CHROMIUM, alive_with, chromium
from test_similarity import OPTIONS

NOTEBOOKS = list(EXERCISES)


def rows(out) -> list[dict]:
    with open(out / "similarity" / "pairs.csv", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_pairs_csv_has_a_row_per_pair_across_the_course(run):
    subs, out, _ = run
    found = rows(out)
    assert list(found[0]) == ["a", "b", "course", *NOTEBOOKS]
    with_code = sorted(p.name for p in subs.iterdir() if p.name != "blank")  # blank has no code of its own
    pairs = {(r["a"], r["b"]) for r in found}
    assert pairs == {(a, b) for i, a in enumerate(with_code) for b in with_code[i + 1:]} | {
        (a, "reference") for a in with_code}
    courses = [float(r["course"]) for r in found]
    assert courses == sorted(courses, reverse=True)
    for r in found:
        figures = [float(r[nb]) for nb in NOTEBOOKS if r[nb]]
        assert float(r["course"]) == pytest.approx(sum(figures) / len(figures), abs=1e-3)
    by_pair = {(r["a"], r["b"]): float(r["course"]) for r in found}
    assert by_pair[("copycat", "s1")] >= OPTIONS.threshold and by_pair[("refcopy", "reference")] >= OPTIONS.threshold
    honest = [v for (a, b), v in by_pair.items() if {a, b} <= {"s1", "s2", "s3", "s4", "reference"}]
    assert max(honest) < OPTIONS.threshold


def lead(page: str) -> str:
    return page.split('<section id="pairs">', 1)[1].split("</section>", 1)[0]


def test_the_page_leads_with_the_pairs_each_opening_its_notebooks(run):
    _, out, _ = run
    page = (out / "similarity.html").read_text(encoding="utf-8")
    body = page.split("</header>", 1)[1]
    assert body.lstrip().startswith('<section id="pairs">')
    assert body.index('id="pairs"') < body.index('id="method"') < body.index(f'id="{NOTEBOOKS[0]}"')
    first = lead(page)
    rows_ = re.findall(r'<details class="course-pair" id="pair-\d+"( open)?><summary>(.*?)</summary>', first)
    names = [re.findall(r"<span>(.*?)</span>", summary)[:2] for _, summary in rows_]
    assert ["copycat", "s1"] in names and ["refcopy", "the reference"] in names
    assert not any(set(n) <= {"s1", "s2", "s3", "s4", "the reference"} for n in names)
    assert rows_[0][0] == " open"  # the most similar pair is open
    copy = first.split("<span>copycat</span><span>s1</span>", 1)[1].split("</details>", 1)[0]
    for nb in NOTEBOOKS:  # each notebook side by side, its functions' figures listed
        assert f"<h4>{nb}: " in copy
    assert copy.count('<pre class="code-a">') >= len(NOTEBOOKS) and "<mark>" in copy
    assert "<code>skew</code>" in copy
    # the per-notebook tables below link to the pair's row instead of showing it again
    assert re.search(r'<a href="#pair-\d+">\d+</a></td><td>(copycat|s1) \(01_rigid_motion.ipynb\)</td>', page)


def test_short_identical_functions_are_shown_in_the_pairs_row(run):
    _, out, findings = run
    short = []
    for nb in NOTEBOOKS:
        for task in (t.name for t in EXERCISES[nb].tasks):
            result = findings.results.get((nb, task))
            docs = {o.name: d for d, os in findings.owners.get((nb, task), {}).items() for o in os}
            if result is None or "copycat" not in docs or "s1" not in docs:
                continue
            a, b = docs["copycat"], docs["s1"]
            o = findings.overlap(nb, task, a, b)
            if 0 < min(result.sizes[a], result.sizes[b]) < OPTIONS.min_chars and o.a_in_b == o.b_in_a == 1.0:
                short.append(task)
    if not short:
        pytest.skip("no short function of s1's is copied identically")
    copy = lead((out / "similarity.html").read_text(encoding="utf-8"))
    copy = copy.split("<span>copycat</span><span>s1</span>", 1)[1].split("</details>", 1)[0]
    said = copy.split('<p class="short">', 1)[1].split("</p>", 1)[0]
    assert f"{len(short)} short function(s) identical" in said
    for task in short:
        assert f"<code>{task}</code>" in said
    assert '<div class="sides short-identical">' in copy


def test_a_rerun_writes_the_same_page_from_the_gradebook(run, tmp_path):
    subs, out, _ = run
    first = (out / "similarity.html").read_text(encoding="utf-8")
    assert cli.main(["similarity", str(subs), "--out", str(out), "--workers", "1"]) == 0
    again = (out / "similarity.html").read_text(encoding="utf-8")
    made = re.compile(r"Made [^.]*\.|\d+ pair\(s\) of documents compared in this run, \d+ reused")
    assert made.sub("", first) == made.sub("", again)
    assert "0 pair(s) of documents compared in this run" in again


SHARED = '''def helper_everyone_found(w, J, q):
    total = np.zeros((6, len(q)))
    for i in range(len(q)):
        total[:, i] = np.concatenate([np.cross(w, J[:3, i]), J[3:, i] * np.sin(q[i]) + np.cos(q[i])])
    return total / np.linalg.norm(total, axis=0, keepdims=True).clip(1e-9)
'''


def own_code(k: int) -> str:
    """A few lines only student ``k`` writes (its own numbers and operations)."""
    ops = ["+", "-", "*", "/"]
    return "\n".join(f"x{k}_{j} = np.arange({k + j + 2}) {ops[(k + j) % 4]} {k * 7 + j}.5 ** {j + 1}"
                     for j in range(k % 3 + 1)) + "\n"


@pytest.mark.parametrize("share,raised", [(SimilarityOptions().common_share, False), (1.0, True)])
def test_code_the_whole_class_shares_raises_no_pair(share, raised):
    """Twelve students, each with the same helper function and code of their own: the helper's
    pieces are in every document, so they are left out and no pair is raised (without the rule,
    every pair is); two who also share a function of their own are still raised."""
    copied = "def also_copied(v, n):\n    return [np.dot(v[:n], np.roll(v, k)[:n]) * (k + 1) ** 0.5 for k in range(n)]\n"
    students = {f"d{k:02d}": SHARED + "\n" + own_code(k) + (copied if k in (3, 7) else "") for k in range(12)}
    job = GroupJob("01_rigid_motion", WHOLE, students, {}, boilerplate="", k=OPTIONS.k, threshold=OPTIONS.threshold,
                   min_chars=OPTIONS.min_chars, weights=dict.fromkeys(students, 1), common_share=share,
                   common_min=OPTIONS.common_min)
    result = compare_group(job)
    pairs = {(a, b) for a, b in result.listed if a != b}
    assert ("d03", "d07") in pairs
    assert (len(pairs - {("d03", "d07")}) > 0) == raised
    assert (result.common.size > 0) != raised


def test_a_small_class_keeps_what_two_share():
    """Fewer students than ``common_min``: nothing is common, a copy between two is a copy."""
    students = {f"d{k}": SHARED + "\n" + own_code(k) for k in range(3)}
    job = GroupJob("01_rigid_motion", WHOLE, students, {}, boilerplate="", k=OPTIONS.k, threshold=OPTIONS.threshold,
                   min_chars=OPTIONS.min_chars, weights=dict.fromkeys(students, 1), common_share=OPTIONS.common_share,
                   common_min=OPTIONS.common_min)
    result = compare_group(job)
    assert result.common.size == 0 and {("d0", "d1"), ("d0", "d2"), ("d1", "d2")} <= result.listed


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (make test installs it: tools/install-report-browser.sh)")
def test_the_page_in_a_real_browser_leads_with_the_pairs(run, tmp_path):
    _, out, _ = run
    profile = tmp_path / "chromium-profile"
    dom = chromium(profile, "--dump-dom", (out / "similarity.html").as_uri())
    body = dom.split("</header>", 1)[1]
    assert body.lstrip().startswith('<section id="pairs">')
    first = body.split("</section>", 1)[0]
    assert first.count('<details class="course-pair"') >= 2 and "<summary>" in first
    assert "<span>copycat</span><span>s1</span>" in first
    assert alive_with(str(profile)) == []
