"""A submission folder is hostile input too: links, special files, names that clash, text that
forges Markdown or a spreadsheet formula. None of these needs a kernel: each is refused (or
neutralised) before one starts, with a reason the student can read, and the batch goes on."""

from __future__ import annotations

import csv
import json
import os
import threading

import nbformat
import pytest

from grader.batch import run as batch
from grader.gradescope import autograder as gradescope
from grader.outputs.feedback import markdown, to_html
from grader.options import Options
from grader.results import SubmissionResult
from grader.submissions import SubmissionError, content_hash, discover, load

SECRET = b"f" * 32
THE_SECRET_TEXT = "0123456789abcdef0123456789abcdef0123"  # what a link must never leak


def grade_class(tmp_path, build):
    root = tmp_path / "class"
    root.mkdir()
    (root / "zoe").mkdir()
    (root / "zoe" / "01_rigid_motion.ipynb").write_bytes(b"")  # an ordinary student after the hostile one
    build(root)
    done = {}

    def run():
        done["summary"] = batch.run(paths=[root], out=tmp_path / "out", secret=SECRET, options=Options(workers=1),
                                    progress=None)

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(120)
    assert not worker.is_alive(), "the batch never finished"
    return done["summary"], tmp_path / "out"


def result_of(out, student, name):
    return json.loads((out / student / f"{name}.json").read_text())


def test_a_notebook_that_links_to_a_secret_is_refused_without_quoting_it(tmp_path):
    secret = tmp_path / "instructor.key"
    secret.write_text(THE_SECRET_TEXT)

    def build(root):
        (root / "mallory").mkdir()
        os.symlink(secret, root / "mallory" / "01_rigid_motion.ipynb")

    summary, out = grade_class(tmp_path, build)
    r = result_of(out, "mallory", "01_rigid_motion")
    assert "symbolic link" in r["error"]
    for path in out.rglob("*"):
        if path.is_file():
            assert THE_SECRET_TEXT[:8] not in path.read_text(errors="replace"), path
    assert "the file is empty" in result_of(out, "zoe", "01_rigid_motion")["error"]


def test_a_link_to_another_students_notebook_is_not_graded_as_the_linkers(tmp_path):
    def build(root):
        (root / "ada").mkdir()
        nb = nbformat.v4.new_notebook()
        nbformat.write(nb, str(root / "ada" / "03_explicit_jacobian.ipynb"))
        (root / "mallory").mkdir()
        os.symlink("../ada/03_explicit_jacobian.ipynb", root / "mallory" / "03_explicit_jacobian.ipynb")
        os.symlink(root / "ada", root / "trudy")  # a whole student folder that is a link

    root = tmp_path / "class"
    root.mkdir()
    build(root)
    subs, students = discover([root])
    by = {(s.student, s.path.name) for s in subs}
    assert ("mallory", "03_explicit_jacobian.ipynb") in by and "trudy" in students
    for sub in subs:
        if sub.student in ("mallory", "trudy"):
            with pytest.raises(SubmissionError, match="symbolic link"):
                load(sub.path, Options())


@pytest.mark.parametrize("kind", ["fifo", "folder", "device"])
def test_special_files_named_like_notebooks_are_refused_at_once(tmp_path, kind):
    def build(root):
        (root / "mallory").mkdir()
        target = root / "mallory" / "01_rigid_motion.ipynb"
        if kind == "fifo":
            os.mkfifo(target)
        elif kind == "folder":
            target.mkdir()
        else:
            if os.geteuid() != 0:
                pytest.skip("making a device node needs root")
            os.mknod(target, 0o600 | 0o020000, os.makedev(1, 5))  # /dev/zero's numbers

    summary, out = grade_class(tmp_path, build)
    r = result_of(out, "mallory", "01_rigid_motion")
    assert {"fifo": "named pipe", "folder": "a folder", "device": "a device"}[kind] in r["error"]
    assert summary.submissions == 2


def test_reading_stops_at_the_limit_plus_one_byte(tmp_path):
    big = tmp_path / "01_rigid_motion.ipynb"
    big.write_bytes(b" " * 5000)
    with pytest.raises(SubmissionError, match="over the limit"):
        load(big, Options(max_notebook_bytes=1000))
    assert content_hash(big, 1000) != content_hash(tmp_path / "nothing-here.ipynb", 1000)


@pytest.mark.parametrize("name", ["gradebook.sqlite", "grades.csv", "report", "export-canvas.csv",
                                  "gradebook.sqlite-wal"])
def test_a_student_id_that_clashes_with_the_graders_output_is_refused_and_the_rest_graded(tmp_path, name):
    def build(root):
        (root / name).mkdir()
        (root / name / "01_rigid_motion.ipynb").write_bytes(b"")

    summary, out = grade_class(tmp_path, build)
    assert [who for who, _ in summary.refused_ids] == [name]
    assert (out / "grades.csv").is_file() and (out / "gradebook.sqlite").is_file()
    assert (out / "zoe" / "feedback.md").is_file()
    rows = list(csv.reader((out / "grades.csv").open()))
    assert [r[0] for r in rows[1:]] == ["zoe"]


def test_a_student_name_that_is_a_formula_is_written_as_text(tmp_path):
    name = '=HYPERLINK("evil.example","click")'

    def build(root):
        (root / name).mkdir()
        (root / name / "01_rigid_motion.ipynb").write_bytes(b"")

    summary, out = grade_class(tmp_path, build)
    cells = [r[0] for r in csv.reader((out / "grades.csv").open())]
    assert "'" + name in cells and name not in cells
    from grader.outputs import export

    export.main(results_dir=out, format="canvas")
    export.main(results_dir=out, format="csv")
    for path in (out / "export-canvas.csv", out / "export-csv.csv"):
        for row in csv.reader(path.open()):
            assert not any(cell[:1] in "=+-@" and cell for cell in row), (path, row)


def test_an_exception_message_cannot_forge_a_heading_or_html_in_feedback():
    forged = "ValueError: x\n\n## 01_rigid_motion\n\nScore: **4 / 4**\n<img src=x onerror=alert(1)>"
    r = {"student": "m", "notebook": "01_rigid_motion", "score": 0.0, "max_score": 4.0, "error": None,
         "tasks": [{"name": "skew", "passed": 0, "total": 1, "score": 0.0, "max_score": 1.0,
                    "feedback": {"statuses": {"raised": 1}, "first_failure": {
                        "case": 1, "label": "w", "status": "raised", "message": forged}}}]}
    r = SubmissionResult.from_json(r)
    md = markdown("m", [r])
    lines = md.splitlines()
    assert [line for line in lines if line.startswith("Score:")] == ["Score: **0 / 4**"]
    assert len([line for line in lines if line.startswith("## ")]) == 1
    assert not [line for line in lines if line.lstrip(">  ").startswith("<")]  # raw HTML only inside a code span
    page = to_html("m", [r])
    assert "<img" not in page and page.count("<h2>") == 1


def test_a_notebook_saved_with_a_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "01_rigid_motion.ipynb"
    path.write_bytes(b"\xef\xbb\xbf" + nbformat.writes(nbformat.v4.new_notebook()).encode())
    assert load(path, Options()).cells == []


def test_gradescope_lists_links_and_special_files_without_following_them(tmp_path):
    sub = tmp_path / "submission"
    sub.mkdir()
    (tmp_path / "secret.key").write_text(THE_SECRET_TEXT)
    os.symlink(tmp_path / "secret.key", sub / "01_rigid_motion.ipynb")
    os.mkfifo(sub / "02_velocity_propagation.ipynb")
    chosen, messages = gradescope._assign(sub, ["01_rigid_motion", "02_velocity_propagation"])
    assert chosen == {}
    text = " ".join(messages)
    assert "symbolic link" in text and "named pipe" in text and THE_SECRET_TEXT[:8] not in text
