"""`jgrade report`: the class report's numbers, its files, and the page as a real browser shows it."""

from __future__ import annotations

import os
import re
import struct
from pathlib import Path
from urllib.parse import unquote

import pytest

from exercises.catalog import EXERCISES
from grader import cli
from grader.outputs import report
from grader.judging.verdicts import NOT_IMPLEMENTED
from grader.outputs.feedback import write_feedback
from grader.outputs.gradebook import Gradebook
from grader.results import SubmissionResult

from browser import CHROMIUM, alive_with, chromium

HOSTILE = "<script>alert(1)</script>"
CLEAN_RUN = {"cells_run": 10, "cells_raised": [], "cells_timed_out": [], "cells_that_killed_the_kernel": [],
             "restarts": 0, "output_dropped": False,
             "isolation": {"filesystem": True, "network": True, "processes": True, "unprivileged_user": True,
                           "rlimits": True, "clean_environment": True}}


def _task(name, points, passed, total, mistakes=None, statuses=None):
    statuses = statuses or {k: v for k, v in (("passed", passed), ("wrong", total - passed)) if v}
    feedback = {"statuses": statuses, **({"mistakes": mistakes} if mistakes else {})}
    return {"name": name, "score": points * passed / total, "max_score": points, "passed": passed, "total": total,
            "feedback": feedback}


def _result(student, notebook, tasks, *, error=None, run=None, version="0.1.0"):
    max_score = EXERCISES[notebook].max_score if notebook in EXERCISES else 0.0
    r = {"student": student, "notebook": notebook, "score": sum(t["score"] for t in tasks), "max_score": max_score,
         "tasks": tasks, "error": error, "seed": None if error else f"seed-{student}", "grader_version": version}
    if not error:
        r["run"] = run or CLEAN_RUN
    return SubmissionResult.from_json(r)


def _rigid(skew, unskew, pv, pvib, mistakes=None):
    mistakes = mistakes or {}
    return [_task("skew", 1, skew, 20, mistakes.get("skew")), _task("unskew", 1, unskew, 20),
            _task("point_velocity", 1, pv, 20), _task("point_velocity_in_base", 1, pvib, 20, mistakes.get("pvib"))]


def _explicit(jbd, piv, bj, mistakes=None, bj_statuses=None):
    mistakes = mistakes or {}
    return [_task("jacobian_by_differentiation", 1, jbd, 8), _task("p_in_vectors", 1, piv, 20, mistakes.get("piv")),
            _task("basic_jacobian", 2, bj, 20, mistakes.get("bj"), bj_statuses)]


@pytest.fixture
def results_dir(tmp_path):
    """Four students, one with a hostile id; a resubmission, a broken file, a stray notebook, a troubled kernel."""
    root = tmp_path / "results"
    book = Gradebook(root / "gradebook.sqlite")
    book.store(_result("ada", "01_rigid_motion", _rigid(20, 20, 20, 20)), "a1")
    book.store(_result("ada", "03_explicit_jacobian", _explicit(8, 20, 0, {"bj": {"[w; v] order": 20}})), "a3")
    book.store(_result("ben", "01_rigid_motion", _rigid(0, 0, 0, 0)), "b1-old")  # superseded by the next one
    book.store(_result("ben", "01_rigid_motion",
                       _rigid(2, 20, 20, 4, {"skew": {"skew transposed": 18}, "pvib": {"result left in the wrong frame": 16}})),
               "b1")
    troubled = {**CLEAN_RUN, "cells_timed_out": [5], "restarts": 1}
    book.store(_result("ben", "03_explicit_jacobian",
                       _explicit(8, 20, 0, {"bj": {"[w; v] order": 17}}, bj_statuses={"wrong": 17, "timeout": 3}),
                       run=troubled), "b3")
    book.store(_result("cy", "01_rigid_motion", _rigid(0, 10, 20, 20, {"skew": {"skew transposed": 20}})), "c1")
    book.store(_result("cy", "my_notes", [], error="my_notes.ipynb: not one of the course's notebooks"), "c9")
    book.store(_result(HOSTILE, "01_rigid_motion", [], error="not a readable notebook (<b>bad</b>)"), "h1")
    no_network = {**CLEAN_RUN, "isolation": {**CLEAN_RUN["isolation"], "network": False}}
    book.store(_result(HOSTILE, "03_explicit_jacobian", _explicit(4, 0, 20, {"piv": {"<i>p</i> wrong": 20}}),
                       run=no_network, version="0.0.9"), "h3")
    book.close()
    return root


def _latest(root):
    book = Gradebook(root / "gradebook.sqlite")
    try:
        return book.latest()
    finally:
        book.close()


def test_class_report_numbers_by_hand(results_dir):
    data = report.class_report(_latest(results_dir), made_at="then", source="results")
    assert (data["students"], data["submissions"], data["graded"]) == (4, 8, 6)
    assert data["grader_versions"] == {"0.0.9": 1, "0.1.0": 7}

    rigid, explicit = data["notebooks"]  # catalog order; the stray notebook has no distribution
    assert rigid["name"] == "01_rigid_motion" and rigid["title"] == EXERCISES["01_rigid_motion"].title
    assert rigid["scores"] == pytest.approx([2.3, 2.5, 4.0]) and rigid["ungraded"] == 1
    assert rigid["mean"] == pytest.approx(8.8 / 3) and rigid["median"] == pytest.approx(2.5)
    assert rigid["bins"][0] == 0 and rigid["bins"][-1] == 4 and len(rigid["counts"]) == report.HIST_BINS
    assert rigid["counts"] == [0, 0, 0, 0, 0, 1, 1, 0, 0, 1]  # bins 0.4 wide: 2.3, 2.5, 4.0
    assert explicit["scores"] == pytest.approx([2.0, 2.0, 2.5]) and explicit["ungraded"] == 0
    assert explicit["counts"][5] == 2 and explicit["counts"][6] == 1 and sum(explicit["counts"]) == 3

    rates = {(t["notebook"][:2], t["task"]): (t["submissions"], t["full_marks"], t["pass_rate"], t["mean_cases_passed"])
             for t in data["tasks"]}
    assert rates == {
        ("01", "skew"): (3, 1, pytest.approx(1 / 3), pytest.approx((1 + 0.1 + 0) / 3)),
        ("01", "unskew"): (3, 2, pytest.approx(2 / 3), pytest.approx((1 + 1 + 0.5) / 3)),
        ("01", "point_velocity"): (3, 3, 1.0, 1.0),
        ("01", "point_velocity_in_base"): (3, 2, pytest.approx(2 / 3), pytest.approx((1 + 0.2 + 1) / 3)),
        ("03", "jacobian_by_differentiation"): (3, 2, pytest.approx(2 / 3), pytest.approx((1 + 1 + 0.5) / 3)),
        ("03", "p_in_vectors"): (3, 2, pytest.approx(2 / 3), pytest.approx(2 / 3)),
        ("03", "basic_jacobian"): (3, 1, pytest.approx(1 / 3), pytest.approx(1 / 3)),
    }
    assert [t["task"] for t in data["tasks"]] == [t.name for t in EXERCISES["01_rigid_motion"].tasks] + [
        t.name for t in EXERCISES["03_explicit_jacobian"].tasks]

    assert [(m["mistake"], m["task"], m["students"], m["cases"]) for m in data["mistakes"]] == [
        ("skew transposed", "skew", 2, 38),          # ben 18 + cy 20
        ("[w; v] order", "basic_jacobian", 2, 37),   # ada 20 + ben 17
        ("<i>p</i> wrong", "p_in_vectors", 1, 20),
        ("result left in the wrong frame", "point_velocity_in_base", 1, 16),
    ]
    assert [(u["student"], u["notebook"]) for u in data["ungraded"]] == [(HOSTILE, "01_rigid_motion"), ("cy", "my_notes")]
    assert data["ungraded"][0]["error"] == "not a readable notebook (<b>bad</b>)"  # escaped only when rendered
    assert data["kernel_problems"] == [{"student": "ben", "notebook": "03_explicit_jacobian", "problems": [
        "cells that timed out: 5", "kernel restarted 1 time(s)", "3 case(s) took too long"]}]
    assert data["isolation_missing"] == {"network": 1}


def _stub(name, points, cases):
    """A task left as released: every case raises NotImplementedError."""
    first = {"case": 1, "label": "", "inputs": [], "status": "raised", "message": NOT_IMPLEMENTED}
    return {"name": name, "score": 0.0, "max_score": points, "passed": 0, "total": cases,
            "feedback": {"statuses": {"raised": cases}, "first_failure": first}}


def test_students_by_total_blank_and_missing_notebooks_apart_and_who_made_each_mistake(results_dir):
    book = Gradebook(results_dir / "gradebook.sqlite")
    blank = [_stub(t.name, 1.0, 20) for t in EXERCISES["01_rigid_motion"].tasks]
    book.store(_result("dee", "01_rigid_motion", blank), "d1")  # handed in as released
    book.note_students(["eve"])  # in the class, nothing handed in
    book.close()
    data = report.class_report(_latest(results_dir), roster=["eve"])
    ranking = [(row["student"], row["total"]) for row in data["ranking"]]
    assert ranking == [("dee", 0.0), ("eve", 0.0), (HOSTILE, pytest.approx(2.5)), ("cy", pytest.approx(2.5)),
                       ("ben", pytest.approx(2.3 + 2.0)), ("ada", pytest.approx(4.0 + 2.0))]
    cells = {row["student"]: row["notebooks"] for row in data["ranking"]}
    assert cells["dee"]["01_rigid_motion"] == "blank" and cells["eve"]["01_rigid_motion"] == "not handed in"
    assert cells[HOSTILE]["01_rigid_motion"] == "not graded" and cells["ada"]["01_rigid_motion"] == "4"
    rigid = data["notebooks"][0]
    assert rigid["scores"] == pytest.approx([2.3, 2.5, 4.0])  # the blank one is not a score of 0
    assert (rigid["blank"], rigid["not_handed_in"], rigid["ungraded"]) == (1, 1, 1)
    assert {m["mistake"]: m["who"] for m in data["mistakes"]}["skew transposed"] == ["ben", "cy"]


def test_the_page_lists_every_mistake_and_links_each_student_to_their_feedback(results_dir):
    book = Gradebook(results_dir / "gradebook.sqlite")
    for k in range(30):  # more mistakes than a page used to list
        book.store(_result(f"s{k:02}", "01_rigid_motion", _rigid(0, 20, 20, 20, {"skew": {f"mistake {k:02}": 20}})), f"m{k}")
    book.close()
    assert report.main(results_dir=results_dir) == 0
    page = (results_dir / "report" / "report.html").read_text()
    assert all(f"mistake {k:02}" in page for k in range(30)) and "more.</p>" not in page
    assert 'href="../ada/feedback.html"' in page
    assert 'href="../%3Cscript%3Ealert%281%29%3C%2Fscript%3E/feedback.html"' in page  # the id quoted whole
    assert page.index('id="students"') < page.index('id="scores"')


def _png_size(path: Path) -> tuple[int, int]:
    """``(width, height)`` of a PNG file, after decoding it whole (a truncated file raises)."""
    from matplotlib.image import imread

    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", f"{path} is not a PNG"
    width, height = struct.unpack(">II", head[16:24])
    assert imread(path).shape[:2] == (height, width)
    return width, height


def _img_sources(page: str) -> list[str]:
    return re.findall(r'<img src="([^"]+)"', page)


def test_page_and_figures_are_written_and_every_student_string_is_escaped(results_dir, capsys):
    assert report.main(results_dir=results_dir) == 0
    page_path = results_dir / "report" / "report.html"
    assert str(page_path) in capsys.readouterr().out
    page = page_path.read_text()
    sources = _img_sources(page)
    assert sorted(sources) == sorted(report.FIGURES.values())
    for src in sources:
        assert not os.path.isabs(src)
        width, height = _png_size(page_path.parent / src)
        assert width >= 400 and height >= 200
    assert not list(page_path.parent.rglob("*.tmp"))
    assert HOSTILE not in page and "<script" not in page.lower()
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert "<b>bad</b>" not in page and "&lt;b&gt;bad&lt;/b&gt;" in page
    assert "<i>p</i>" not in page and "&lt;i&gt;p&lt;/i&gt; wrong" in page
    assert "0.0.9 (1), 0.1.0 (7)" in page and "more than one grader version" in page


def test_out_elsewhere_and_nothing_graded(tmp_path):
    book = Gradebook(tmp_path / "gradebook.sqlite")
    book.store(_result("ada", "01_rigid_motion", [], error="not a readable notebook"), "h")
    book.close()
    assert report.main(results_dir=tmp_path, out=tmp_path / "elsewhere") == 0
    page = (tmp_path / "elsewhere" / "report.html").read_text()
    assert _img_sources(page) == [] and "No graded submissions." in page and "not a readable notebook" in page


def test_no_gradebook_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(FileNotFoundError, match="no gradebook"):
        report.main(results_dir=tmp_path)
    assert cli.main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("jgrade report: ") and "no gradebook" in err
    assert not (tmp_path / "report").exists()


# --- the page in a real browser ----------------------------------------------------------------

@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (make test installs it: tools/install-report-browser.sh)")
def test_the_page_in_a_real_browser(results_dir, tmp_path):
    from matplotlib.image import imread

    latest = _latest(results_dir)
    for who in {r.student for r in latest}:  # as a batch writes them, beside the gradebook
        write_feedback(results_dir, who, [r for r in latest if r.student == who])
    report.main(results_dir=results_dir)
    page = results_dir / "report" / "report.html"
    profile = tmp_path / "chromium-profile"

    dom = chromium(profile, "--dump-dom", page.as_uri())
    for section in ("summary", "students", "scores", "tasks", "mistakes", "ungraded", "kernels"):
        assert f'id="{section}"' in dom
    links = re.findall(r'<a href="([^"]+/feedback\.html)">', dom)
    assert len(links) == 4  # every student's name opens their feedback, the hostile id's too
    for link in links:
        opened = chromium(profile, "--dump-dom", (page.parent / unquote(link)).resolve().as_uri())
        assert "<h1>Feedback for <code>" in opened and "Total: <strong>" in opened
    assert "4 student(s), 8 submission(s): 6 graded, 2 could not be graded." in dom
    assert "2 (67%)" in dom and "skew transposed" in dom and "3 case(s) took too long" in dom
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in dom and "<script" not in dom.lower()  # text, never an element

    # Whether each image decoded: a wrapper page (only here, never in the report) frames the report
    # and writes each image's natural size into its own DOM; file pages may read each other only
    # with --allow-file-access-from-files.
    wrapper = tmp_path / "wrapper.html"
    wrapper.write_text(
        f'<!DOCTYPE html><html><body><iframe id="r" src="{page.as_uri()}" width="1200" height="900"></iframe>'
        '<pre id="out">not loaded</pre><script>'
        'document.getElementById("r").addEventListener("load", function () {'
        '  var out = [], imgs = this.contentDocument.images;'
        '  for (var i = 0; i < imgs.length; i++)'
        '    out.push(imgs[i].getAttribute("src") + "=" + imgs[i].naturalWidth + "x" + imgs[i].naturalHeight);'
        '  document.getElementById("out").textContent = "images: " + out.join(" ");'
        "});</script></body></html>")
    dom = chromium(profile, "--allow-file-access-from-files", "--dump-dom", wrapper.as_uri())
    loaded = dict(item.split("=") for item in re.search(r"images: ([^<]*)</pre>", dom).group(1).split())
    assert sorted(loaded) == sorted(report.FIGURES.values())
    for src, size in loaded.items():
        width, height = map(int, size.split("x"))
        assert (width, height) == _png_size(page.parent / src), f"{src} did not load in the browser"

    shot = tmp_path / "shot.png"
    chromium(profile, "--window-size=1280,2600", f"--screenshot={shot}", page.as_uri())
    pixels = imread(shot)[..., :3]
    assert pixels.shape[0] >= 2000 and pixels.std() > 0.05  # not blank
    blue = (abs(pixels - [31 / 255, 119 / 255, 180 / 255]).max(axis=-1) < 0.03).sum()
    orange = (abs(pixels - [1.0, 127 / 255, 14 / 255]).max(axis=-1) < 0.03).sum()
    assert blue > 2000 and orange > 500  # the figures' bars were painted on the page

    assert alive_with(str(profile)) == []
