"""`jgrade grade` end to end, with real kernels, on the demo's sample students and a few more."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from exercises.catalog import EXERCISES
from grader.course import cells, demo
from grader.batch import command as grade
from grader.options import Options

pytestmark = pytest.mark.kernel
SECRET = "test-secret-0123456789abcdef0123456789"
RESULT_KEYS = {"student", "notebook", "score", "max_score", "tasks", "error", "seed", "grader_version", "run"}
TASK_KEYS = {"name", "score", "max_score", "passed", "total", "feedback"}


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("grade")
    secret = root / "secret.key"
    secret.write_text(SECRET)
    subs = demo.build_submissions(root / "submissions", copying=False)
    out = root / "results"
    code = grade.main(paths=[subs], out=out, secret_file=secret, options=Options(workers=2))
    return {"root": root, "subs": subs, "out": out, "secret": secret, "code": code}


def result(out: Path, student: str, notebook: str) -> dict:
    return json.loads((out / student / f"{notebook}.json").read_text())


def test_exit_status_and_every_submission_has_a_result(graded):
    assert graded["code"] == 0
    for sub in graded["subs"].glob("*/*.ipynb"):
        student = sub.parent.name
        names = [n for n in EXERCISES if sub.stem.startswith(n[:3])] or [sub.stem]
        assert (graded["out"] / student / f"{names[0]}.json").exists(), sub


def test_solved_notebooks_score_full_marks(graded):
    for name, ex in EXERCISES.items():
        r = result(graded["out"], "ada", name)
        assert r["error"] is None
        assert r["score"] == r["max_score"] == ex.max_score, [(t["name"], t["feedback"]) for t in r["tasks"] if t["passed"] < t["total"]]
        assert set(r) == RESULT_KEYS
        for t in r["tasks"]:
            assert set(t) == TASK_KEYS and t["passed"] == t["total"] > 0


def test_released_notebooks_score_zero_without_error(graded):
    for name in EXERCISES:
        r = result(graded["out"], "cleo", name)
        assert r["error"] is None and r["score"] == 0
        for t in r["tasks"]:
            assert t["feedback"]["first_failure"]["status"] == "raised"
            assert "not implemented" in t["feedback"]["first_failure"]["message"]


def test_each_typical_mistake_loses_points_on_its_own_task_only_and_is_named(graded):
    mistakes = demo._load_mistakes()
    solved = {p.stem: cells.read(p) for p in (graded["subs"] / "ada").glob("*.ipynb")}
    for notebook, answers in mistakes.items():
        r = result(graded["out"], "ben", notebook)
        sources = {cells.function_of(c): c.source for c in solved[notebook].cells if cells.role(c) == "answer"}
        for t in r["tasks"]:
            uses_a_mistake = any(f"{m}(" in sources[t["name"]] for m in answers if m != t["name"])
            if uses_a_mistake:
                continue  # it calls a wrong answer given earlier in the notebook: it may lose too
            if t["name"] in answers:
                assert t["score"] < t["max_score"], (notebook, t["name"])
                if answers[t["name"]] is not None:
                    assert t["feedback"].get("mistakes"), (notebook, t["name"], t["feedback"])
            else:
                assert t["score"] == t["max_score"], (notebook, t["name"], t["feedback"])
    feedback = (graded["out"] / "ben" / "feedback.md").read_text()
    for name in ("skew transposed", "[w; v] order", "p_a not rotated into B", "+p^ for -p^", "right singular vector"):
        assert name in feedback


def test_broken_and_unrecognised_files_are_results_with_errors(graded):
    broken = result(graded["out"], "dev", "02_velocity_propagation")
    assert broken["error"] and "not a readable notebook" in broken["error"]
    assert broken["max_score"] == EXERCISES["02_velocity_propagation"].max_score and broken["score"] == 0
    stray = result(graded["out"], "dev", "my_notes")
    assert stray["error"] and "not one of the course's notebooks" in stray["error"]
    assert result(graded["out"], "dev", "01_rigid_motion")["score"] == EXERCISES["01_rigid_motion"].max_score


def test_grades_csv_has_a_row_per_student_and_a_total(graded):
    with open(graded["out"] / "grades.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["student"] for r in rows] == ["ada", "ben", "cleo", "dev"]
    ada = rows[0]
    assert float(ada["total"]) == sum(e.max_score for e in EXERCISES.values())
    assert all(ada[name] != "" for name in EXERCISES)
    assert rows[3]["02_velocity_propagation"] == "0"


def test_feedback_never_shows_the_secret_or_the_seed(graded):
    seeds = {result(graded["out"], "ada", n)["seed"] for n in EXERCISES}
    for student in ("ada", "ben", "cleo", "dev"):
        for name in ("feedback.md", "feedback.html"):
            text = (graded["out"] / student / name).read_text()
            assert SECRET not in text
            assert not any(s in text for s in seeds)
    html = (graded["out"] / "ben" / "feedback.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and "<table>" in html and "<script" not in html


def test_unchanged_submissions_are_reused_and_a_forced_regrade_is_byte_identical(graded, tmp_path):
    out = graded["out"]
    before = {p: p.read_bytes() for p in out.glob("*/*.json")}
    one = tmp_path / "subs" / "ben"
    one.mkdir(parents=True)
    shutil.copy(graded["subs"] / "ben" / "01_rigid_motion.ipynb", one)
    code = grade.main(paths=[one.parent], out=out, secret_file=graded["secret"], options=Options(workers=1))
    assert code == 0
    assert (out / "ben" / "01_rigid_motion.json").read_bytes() == before[out / "ben" / "01_rigid_motion.json"]
    code = grade.main(paths=[one.parent], out=tmp_path / "again", secret_file=graded["secret"],
                      options=Options(workers=1, force=True))
    assert code == 0
    assert (tmp_path / "again" / "ben" / "01_rigid_motion.json").read_bytes() == before[out / "ben" / "01_rigid_motion.json"]


def test_a_reverted_resubmission_earns_what_the_file_now_earns_in_every_output(graded, tmp_path):
    """Mallory hands in a blank 01 (0), then a solved one (4 / 4), then the blank one again: the
    third run reuses the first result, and every output (her result file, grades.csv, her
    feedback, the Canvas export, the gradebook's latest) says 0, not the better grade."""
    from grader.outputs import export
    from grader.outputs.gradebook import latest_results

    folder, out = tmp_path / "subs" / "mallory", tmp_path / "out"
    folder.mkdir(parents=True)
    said = []
    for who in ("cleo", "ada", "cleo"):  # blank, solved, blank
        shutil.copy(graded["subs"] / who / "01_rigid_motion.ipynb", folder)
        stream = io.StringIO()
        assert grade.main(paths=[folder.parent], out=out, secret_file=graded["secret"], options=Options(workers=1),
                          stream=stream) == 0
        said.append(stream.getvalue())
    assert "reused 1 unchanged" in said[2] and "graded 1 submission(s)" in said[1]
    assert result(out, "mallory", "01_rigid_motion")["score"] == 0
    assert next(csv.DictReader((out / "grades.csv").open()))["01_rigid_motion"] == "0"
    assert "Score: **0 / 4**" in (out / "mallory" / "feedback.md").read_text()
    assert export.canvas(latest_results(out)).splitlines()[2].split(",")[-1] == "0"
    assert [r.score for r in latest_results(out)] == [0.0]


def test_renamed_notebook_with_extra_and_edited_cells_is_still_graded(graded, tmp_path):
    nb = cells.read(graded["subs"] / "ada" / "01_rigid_motion.ipynb")
    nb.cells.insert(0, nbformat.v4.new_code_cell("scratch = [1, 2, 3]\nprint('my own cell')"))
    for cell in nb.cells:
        if cells.role(cell) == "given":
            cell.source += "\n# I edited the locked cell\n"
        if cells.role(cell) == "check":
            cell.source = "print('skipping the check')"
    nb.cells.append(nbformat.v4.new_code_cell("raise RuntimeError('a cell that raises does not stop the run')"))
    nb.cells.append(nbformat.v4.new_code_cell("def skew(w):\n    return np.eye(3)  # a later definition wins"))
    folder = tmp_path / "subs" / "eve"
    folder.mkdir(parents=True)
    nbformat.write(nb, str(folder / "homework one (final).ipynb"))
    out = tmp_path / "out"
    assert grade.main(paths=[folder], out=out, secret_file=graded["secret"], options=Options(workers=1)) == 0
    r = result(out, "eve", "01_rigid_motion")
    assert r["error"] is None
    scores = {t["name"]: t["score"] for t in r["tasks"]}
    assert scores == {"skew": 0.0, "unskew": 1.0, "point_velocity": 1.0, "point_velocity_in_base": 1.0}
    assert r["run"]["cells_raised"] == [len(nb.cells) - 2]


def test_bad_arguments_exit_non_zero(tmp_path):
    code = subprocess.run([sys.executable, "-m", "grader", "grade", str(tmp_path / "nothing-here"), "--out",
                           str(tmp_path / "o"), "--secret-file", str(tmp_path / "s.key")], capture_output=True, text=True)
    assert code.returncode == 2 and "no such file" in code.stderr


@pytest.mark.parametrize("workers", ["1", "2"])
def test_ctrl_c_says_in_one_line_what_is_kept_and_a_rerun_resumes(graded, tmp_path, workers):
    """A terminal's Ctrl-C reaches the whole process group: the batch, its workers, their kernels.
    What comes out is one line saying how many results are kept and that a rerun resumes: no
    traceback from the batch, a worker or a stopped kernel's tasks."""
    subs = tmp_path / "subs"
    for student in ("ada", "cleo", "ben"):
        (subs / student).mkdir(parents=True)
        for name in ("01_rigid_motion", "02_velocity_propagation"):
            shutil.copy(graded["subs"] / student / f"{name}.ipynb", subs / student)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "grader", "grade", str(subs), "--out", str(out), "--secret-file", str(graded["secret"]),
           "--workers", workers]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env=dict(os.environ, PYTHONFAULTHANDLER="1"))
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("*/*.json"))) < 2:
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGINT)
    err = _stderr_once_ended(proc, 60)
    kept = len(list(out.glob("*/*.json")))
    assert proc.returncode == 130 and kept < 6, "the interrupt came too late to test"
    said = [line for line in err.splitlines() if " graded · " not in line]  # the progress lines aside
    assert said == [f"jgrade grade: interrupted: {kept} of 6 submission(s) have their results kept (grades.csv and "
                    f"feedback written); run the same command again to grade the other {6 - kept}"], err
    assert (out / "grades.csv").exists()
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and f"reused {kept} unchanged" in again.stdout, again.stdout + again.stderr
    assert len(list(out.glob("*/*.json"))) == 6


def _stderr_once_ended(proc: subprocess.Popen, seconds: float) -> str:
    """``proc``'s standard error once it has ended; if it has not within ``seconds``, the test
    fails with where each of its threads was (``PYTHONFAULTHANDLER`` prints them on SIGABRT)."""
    try:
        return proc.communicate(timeout=seconds)[1]
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
        try:
            _, err = proc.communicate(timeout=30)
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail(f"still running {seconds:g} s after Ctrl-C; where its threads were:\n{err[-8000:]}")


def test_a_batch_killed_midway_resumes_with_every_result_exactly_once(graded, tmp_path):
    subs = tmp_path / "subs"
    for student in ("ada", "cleo"):
        (subs / student).mkdir(parents=True)
        for name in ("01_rigid_motion", "02_velocity_propagation"):
            shutil.copy(graded["subs"] / student / f"{name}.ipynb", subs / student)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "grader", "grade", str(subs), "--out", str(out), "--secret-file", str(graded["secret"]),
           "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("*/*.json"))) < 2:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = len(list(out.glob("*/*.json")))
    assert 2 <= partial < 4, "the kill came too late to test a resume"
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    files = sorted(out.glob("*/*.json"))
    assert len(files) == 4
    db = sqlite3.connect(str(out / "gradebook.sqlite"))
    assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    rows = db.execute("SELECT student, notebook, COUNT(*) FROM results GROUP BY student, notebook").fetchall()
    assert len(rows) == 4 and all(n == 1 for _, _, n in rows)
    for f in files:  # identical to the uninterrupted run
        assert json.loads(f.read_text()) == result(graded["out"], f.parent.name, f.stem)
