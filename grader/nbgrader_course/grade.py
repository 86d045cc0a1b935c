"""``jgrade nbgrader grade``: grade what an nbgrader course collected on jgrade's hidden cases,
and write the scores and comments into the course's nbgrader gradebook.

jgrade's own results (one JSON per notebook, ``feedback.md`` and ``feedback.html`` per student,
``grades.csv`` and its gradebook, which lets a rerun reuse unchanged submissions) go to
``<course>/jgrade/`` unless told otherwise.
"""

from __future__ import annotations

import sys
from pathlib import Path

from grader.batch import command as grade_command
from grader.batch import run as batch
from grader.nbgrader_course import gradebook, layout
from grader.options import Options
from grader.outputs.gradebook import Gradebook
from grader.submissions import UsageError, name_for


def main(*, course: Path, assignments: list[str] | None = None, folder: str = "submitted", out: Path | None = None,
         db_url: str | None = None, secret_file: Path | None = None, options: Options = Options(),
         stream=sys.stdout) -> int:
    """Grade ``course/folder/<student>/<assignment>/*.ipynb`` and write nbgrader's gradebook.

    Exit status 0 when every submission's score reached nbgrader's gradebook, 1 when some did
    not (each named on stderr), 2 for a usage error.
    """
    course = Path(course).resolve()
    out = Path(out) if out is not None else course / "jgrade"
    db_url = db_url or gradebook.DEFAULT_DB.format(root=course)
    try:
        import nbgrader.api  # noqa: F401 - only to say early that it is missing
    except ImportError:
        print("jgrade nbgrader: nbgrader is not installed here (pip install nbgrader)", file=sys.stderr)
        return 2
    try:
        found, students = layout.find(course, folder, assignments)
        names = _result_names(found)
    except UsageError as exc:
        print(f"jgrade nbgrader: {exc}", file=sys.stderr)
        return 2
    if not found:
        print(f"jgrade nbgrader: no notebooks in {course / folder}/<student>/<assignment>/"
              + (f" for {', '.join(assignments)}" if assignments else ""), file=sys.stderr)
        return 2
    secret = grade_command.open_secret(secret_file, command="nbgrader grade", stream=stream)
    if secret is None:
        return 2
    grade_command.describe_kernels(options, command="nbgrader grade", stream=stream)
    try:
        summary = batch.run(paths=[], out=out, secret=secret, options=options,
                            found=([s.submission for s in found], students))
    except UsageError as exc:
        print(f"jgrade nbgrader: {exc}", file=sys.stderr)
        return 2
    print(grade_command.format_summary(summary, out), file=stream)
    book = Gradebook(options.gradebook or out / "gradebook.sqlite")
    try:
        latest = {(r.student, r.notebook): r for r in book.latest()}
    finally:
        book.close()
    graded, missing = [], []
    for sub in found:
        result = latest.get((sub.student, names[sub]))
        if result is None:  # the grader's own failure: not stored, regraded next run
            missing.append(f"{sub.student}/{sub.assignment}/{sub.notebook}: not graded (the grader failed on it; "
                           "run again)")
        else:
            graded.append((sub, result))
    written = gradebook.write(db_url, graded)
    print(f"wrote the hidden-case scores of {written.submissions} notebook(s) into nbgrader's gradebook ({db_url})",
          file=stream)
    for why in written.not_in_assignment:
        print(f"left alone: {why}", file=stream)
    for why in missing + written.not_written:
        print(f"jgrade nbgrader: NOT WRITTEN: {why}", file=sys.stderr)
    return 1 if missing or written.not_written else 0


def _result_names(found: list[layout.CourseSubmission]) -> dict[layout.CourseSubmission, str]:
    """The name of each submission's jgrade result; a usage error when two of a student's
    notebooks would share one (the same notebook handed in for two assignments)."""
    names, seen = {}, {}
    for sub in found:
        name = names[sub] = name_for(sub.path)
        other = seen.setdefault((sub.student, name), sub)
        if other is not sub:
            raise UsageError(f"{sub.student} handed in {name} for both {other.assignment} and {sub.assignment}; "
                             "jgrade keeps one result per student and notebook: grade one assignment at a time")
    return names
