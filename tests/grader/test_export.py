"""`jgrade export`: the gradebook's latest results as Canvas CSV, plain CSV and JSON lines."""

from __future__ import annotations

import csv
import json

import pytest

from exercises.catalog import EXERCISES
from grader.outputs import export
from grader.outputs.gradebook import Gradebook
from grader.results import SubmissionResult


def _result(student, notebook, score, error=None):
    result = {"student": student, "notebook": notebook, "score": score, "max_score": EXERCISES[notebook].max_score,
            "tasks": [], "error": error, "seed": f"seed-{student}", "grader_version": "test"}
    return SubmissionResult.from_json(result)


@pytest.fixture
def results_dir(tmp_path):
    book = Gradebook(tmp_path / "gradebook.sqlite")
    book.store(_result("ada", "01_rigid_motion", 4.0), "h1")
    book.store(_result("ada", "03_explicit_jacobian", 2.5), "h2")
    book.store(_result("ben", "01_rigid_motion", 1.0), "h3")
    book.store(_result("ben", "01_rigid_motion", 3.0), "h4")  # a resubmission: the latest counts
    book.store(_result("cy", "03_explicit_jacobian", 0.0, error="not a readable notebook"), "h5")
    book.close()
    return tmp_path


def test_canvas_layout_points_possible_and_latest_scores(results_dir):
    assert export.main(results_dir=results_dir, format="canvas") == 0
    rows = list(csv.reader(open(results_dir / "export-canvas.csv", newline="")))
    assert rows[0][:5] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
    assert rows[0][5:] == [EXERCISES["01_rigid_motion"].title, EXERCISES["03_explicit_jacobian"].title]
    assert rows[1][0].strip() == "Points Possible" and rows[1][5:] == ["4", "4"]
    body = {r[3]: r[5:] for r in rows[2:]}
    assert body == {"ada": ["4", "2.5"], "ben": ["3", ""], "cy": ["", "0"]}


def test_plain_csv_and_json_lines(results_dir):
    export.main(results_dir=results_dir, format="csv")
    rows = list(csv.DictReader(open(results_dir / "export-csv.csv", newline="")))
    assert [(r["student"], r["notebook"], r["score"]) for r in rows] == [
        ("ada", "01_rigid_motion", "4"), ("ada", "03_explicit_jacobian", "2.5"), ("ben", "01_rigid_motion", "3"),
        ("cy", "03_explicit_jacobian", "0")]
    assert rows[-1]["error"] == "not a readable notebook"
    export.main(results_dir=results_dir, format="jsonl", out=results_dir / "all.jsonl")
    lines = [json.loads(line) for line in open(results_dir / "all.jsonl")]
    assert len(lines) == 4 and lines[2]["score"] == 3.0


def test_no_gradebook_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no gradebook"):
        export.main(results_dir=tmp_path, format="csv")


def test_a_score_is_written_as_grades_csv_writes_it(tmp_path):
    from grader.outputs.gradebook import write_grades_csv

    # 1/3 of a point, and a sum of floats a hair under 3 (once written "3." here, "3" in grades.csv)
    results = [_result("ada", "01_rigid_motion", 1 / 3), _result("ben", "01_rigid_motion", 0.7 + 0.7 + 0.7 + 0.9)]
    assert results[1].score != 3.0
    book = Gradebook(tmp_path / "gradebook.sqlite")
    for i, r in enumerate(results):
        book.store(r, f"h{i}")
    book.close()
    export.main(results_dir=tmp_path, format="csv")
    exported = {r["student"]: r["score"] for r in csv.DictReader(open(tmp_path / "export-csv.csv", newline=""))}
    assert exported == {"ada": "0.3333", "ben": "3"}
    grades_csv = write_grades_csv(tmp_path, ["ada", "ben"], results)
    grades = {r["student"]: r["01_rigid_motion"] for r in csv.DictReader(open(grades_csv, newline=""))}
    assert grades == exported
