"""``jgrade export DIR``: the gradebook's latest results for a learning management system.

Formats:

* ``canvas``: Canvas's gradebook CSV — ``Student, ID, SIS User ID, SIS Login ID, Section``, a
  column per notebook, and a ``Points Possible`` row under the header. Students are matched on
  ``SIS Login ID``, which holds the submission folder's name; an assignment column without a
  Canvas id in parentheses is created as a new assignment on import.
* ``csv``: one row per student and notebook: student, notebook, score, max_score, error.
* ``jsonl``: one result per line, exactly as stored.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from exercises.catalog import EXERCISES

from grader.results import SubmissionResult
from grader.outputs.gradebook import latest_results, write_atomic
from grader.outputs.numbers import score_csv
from grader.untrusted import csv_cell, one_line

FORMATS = ("canvas", "csv", "jsonl")


def main(*, results_dir: Path, format: str = "canvas", out: Path | None = None, gradebook: Path | None = None) -> int:
    if format not in FORMATS:
        raise ValueError(f"format: expected one of {', '.join(FORMATS)}, got {format!r}")
    results = latest_results(results_dir, gradebook)
    text = {"canvas": canvas, "csv": flat_csv, "jsonl": jsonl}[format](results)
    suffix = ".jsonl" if format == "jsonl" else ".csv"
    target = Path(out) if out else Path(results_dir) / f"export-{format}{suffix}"
    write_atomic(target, text)
    print(f"wrote {len(results)} result(s) of {len({r.student for r in results})} student(s) to {target}")
    return 0


def canvas(results: list[SubmissionResult]) -> str:
    notebooks = [n for n in EXERCISES if any(r.notebook == n for r in results)]
    by = {(r.student, r.notebook): r for r in results}
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["Student", "ID", "SIS User ID", "SIS Login ID", "Section",
                *[EXERCISES[n].title for n in notebooks]])
    w.writerow(["    Points Possible", "", "", "", "", *[score_csv(EXERCISES[n].max_score) for n in notebooks]])
    for student in sorted({r.student for r in results}):
        row = [csv_cell(student), "", "", csv_cell(student), ""]
        for n in notebooks:
            r = by.get((student, n))
            row.append("" if r is None or r.infrastructure else score_csv(r.score if r.graded else 0.0))
        w.writerow(row)
    return buf.getvalue()


def flat_csv(results: list[SubmissionResult]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["student", "notebook", "score", "max_score", "error"])
    for r in sorted(results, key=lambda r: (r.student, r.notebook)):
        score = "" if r.infrastructure else score_csv(r.score)  # the grader failed: no grade yet
        w.writerow([csv_cell(r.student), csv_cell(r.notebook), score, score_csv(r.max_score),
                    csv_cell(one_line(r.error or ""))])
    return buf.getvalue()


def jsonl(results: list[SubmissionResult]) -> str:
    return "".join(json.dumps(r.to_json(), sort_keys=True) + "\n" for r in sorted(results, key=lambda r: (r.student, r.notebook)))
