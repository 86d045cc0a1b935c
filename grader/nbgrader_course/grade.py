"""``jgrade nbgrader grade``: grade what an nbgrader course collected on jgrade's hidden cases,
and write the scores and comments into the course's nbgrader gradebook.

jgrade's own results (one JSON per notebook, ``feedback.md`` and ``feedback.html`` per student,
``grades.csv`` and its gradebook, which lets a rerun reuse unchanged submissions) go to
``<course>/jgrade/`` unless told otherwise. ``grades.csv``'s ``total`` and ``max_total`` count the
notebooks the course has released (those in nbgrader's gradebook), not every notebook of the course.
"""

from __future__ import annotations

import sys
from pathlib import Path

from exercises.catalog import EXERCISES

from grader.batch import command as grade_command
from grader.batch import run as batch
from grader.nbgrader_course import gradebook, layout
from grader.options import Options
from grader.results import SubmissionResult
from grader.submissions import SetAside, UsageError, name_for


def main(*, course: Path, assignments: list[str] | None = None, folder: str = "submitted", out: Path | None = None,
         db_url: str | None = None, secret_file: Path | None = None, options: Options = Options(),
         new_secret: bool = False, stream=sys.stdout) -> int:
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
    except UsageError as exc:
        print(f"jgrade nbgrader: {exc}", file=sys.stderr)
        return 2
    if not found:
        print(f"jgrade nbgrader: no notebooks in {course / folder}/<student>/<assignment>/"
              + (f" for {', '.join(assignments)}" if assignments else ""), file=sys.stderr)
        return 2
    found, misplaced = in_their_folders(found)
    secret = grade_command.open_secret(secret_file, command="nbgrader grade", stream=stream, create=new_secret,
                                       graded=batch.gradebook_path(out, options))
    if secret is None:
        return 2
    try:
        batch.check_secret(out, secret, options, new_secret=new_secret)
    except UsageError as exc:
        print(f"jgrade nbgrader: {exc}", file=sys.stderr)
        return 2
    grade_command.describe_kernels(options, command="nbgrader grade", stream=stream)
    released = gradebook.released(db_url)  # grades.csv counts what the course has released, not all six
    try:
        summary = batch.run(paths=[], out=out, secret=secret, options=options, new_secret=new_secret,
                            found=([s.submission for s in found], students), set_aside=[x for _, x in misplaced],
                            assigned=released)
    except UsageError as exc:
        print(f"jgrade nbgrader: {exc}", file=sys.stderr)
        return 2
    print(grade_command.format_summary(summary, out), file=stream)
    graded, missing = [], []
    set_aside = {x.path for x in summary.set_aside}
    for sub in found:
        result = summary.results.get(sub.submission)  # the result of the file this submission holds
        if sub.path in set_aside:
            continue
        if result is None or result.infrastructure:  # the grader's own failure: regraded next run
            missing.append(f"{sub.student}/{sub.assignment}/{sub.notebook}: not graded (the grader failed on it; "
                           "run again)")
        else:
            graded.append((sub, result))
    for sub, x in misplaced:  # zero where it was handed in, with why: no earlier score of that notebook stands
        graded.append((sub, SubmissionResult.refused(x.student, x.notebook, 0.0, x.sentence())))
    written = gradebook.write(db_url, graded)
    print(f"wrote the hidden-case scores of {written.submissions} notebook(s) into nbgrader's gradebook ({db_url})",
          file=stream)
    for why in written.not_in_assignment:
        print(f"left alone: {why}", file=stream)
    for why in missing + written.not_written:
        print(f"jgrade nbgrader: NOT WRITTEN: {why}", file=sys.stderr)
    return 1 if missing or written.not_written else 0


def in_their_folders(found: list[layout.CourseSubmission]
                     ) -> tuple[list[layout.CourseSubmission], list[tuple[layout.CourseSubmission, SetAside]]]:
    """The notebooks handed in for the assignment they belong to, and the others set aside.

    Each of the course's assignments is one of its notebooks, named after it (``jgrade nbgrader
    source``). One of the course's notebooks found in another assignment's folder is graded
    nowhere when that folder is one of the course's assignments, or when the student handed the
    notebook in for its own assignment too: it could otherwise stand in for what the student
    handed in there. Only in a course whose assignments are named otherwise may a notebook be
    graded from another folder. Returns the notebooks to grade, and each one set aside with why.
    """
    names = {sub: name_for(sub.path) for sub in found}
    own = {(sub.student, names[sub]) for sub in found if sub.assignment == names[sub]}
    kept, aside = [], []
    for sub in found:
        name = names[sub]
        if name in EXERCISES and name != sub.assignment and (sub.assignment in EXERCISES or (sub.student, name) in own):
            aside.append((sub, SetAside(sub.student, sub.path, name,
                                        f"it is {name}, handed in for the assignment {sub.assignment}: graded for "
                                        f"neither; hand it in for {name}")))
        else:
            kept.append(sub)
    return kept, aside
