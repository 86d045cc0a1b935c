"""jgrade's results written into an nbgrader course's gradebook, through nbgrader's own API.

Per graded notebook: each check cell's grade (``grade_id`` = the task's name) gets the hidden
cases' score as its ``auto_score`` (the fraction of them passed, of the cell's points in
nbgrader), and each answer cell's comment (``answer_<task>``) gets what jgrade says about the
task as its ``auto_comment``. nbgrader's own rules then apply: a manual score or comment the
instructor gives in formgrader takes precedence, and ``nbgrader generate_feedback`` shows both.
``nbgrader autograde`` sets ``auto_score`` from the public checks; run jgrade after it.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

from exercises.catalog import EXERCISES

from grader.nbgrader_course.layout import CourseSubmission
from grader.outputs.feedback import task_markdown
from grader.results import SubmissionResult
from grader.untrusted import code_span

#: Where nbgrader keeps a course's gradebook by default (its ``CourseDirectory.db_url``).
DEFAULT_DB = "sqlite:///{root}/gradebook.db"


@dataclass
class Written:
    """What :func:`write` did: the submissions written, why each other one was not, and the
    notebooks left alone because nbgrader's assignment does not hold them (a student's extra
    notebook, say)."""

    submissions: int = 0
    not_written: list[str] = field(default_factory=list)
    not_in_assignment: list[str] = field(default_factory=list)


def comment(result: SubmissionResult, task: str) -> str:
    """The comment for ``task``'s answer cell: Markdown in which whatever the student's code
    produced is in a code span (nbgrader renders comments as Markdown, raw HTML included).

    Examples
    --------
    >>> r = SubmissionResult("ada", "01_rigid_motion", 0.0, 4.0, [], error="<img src=x>")
    >>> comment(r, "skew")
    'jgrade could not grade this notebook: `<img src=x>`'
    """
    if not result.graded:
        return f"jgrade could not grade this notebook: {code_span(result.error)}"
    t = next((t for t in result.tasks if t.name == task), None)
    if t is None:
        return "jgrade has no result for this task."
    head = f"jgrade, hidden cases drawn for you: {t.passed} of {t.total} passed."
    return "\n".join([head, "", *task_markdown(t)]).rstrip()


def released(db_url: str) -> list[str]:
    """The course's notebooks that the assignments in nbgrader's gradebook at ``db_url`` hold, in
    the course's order: what it has released so far, for ``grades.csv``'s totals.

    nbgrader's gradebook holds an assignment's notebooks once ``nbgrader generate_assignment`` has
    run on it (an assignment added in formgrader holds none until then). A notebook of another
    name counts as the course's notebook whose tasks its grade cells are.
    """
    from nbgrader.api import Gradebook

    with Gradebook(db_url) as gb:
        names = {nb.name if nb.name in EXERCISES else getattr(_exercise_of(nb), "name", None)
                 for assignment in gb.assignments for nb in assignment.notebooks}
    return [name for name in EXERCISES if name in names]


def write(db_url: str, graded: list[tuple[CourseSubmission, SubmissionResult]]) -> Written:
    """Write each result into nbgrader's gradebook at ``db_url``; one transaction per submission.

    A student or a submission nbgrader does not know yet is added (as ``nbgrader autograde
    --create`` would); an assignment or a notebook it does not know is not written, with why
    (``nbgrader generate_assignment`` has not been run on it, or the notebook was renamed).
    """
    from nbgrader.api import Gradebook, MissingEntry

    done = Written()
    with warnings.catch_warnings(), Gradebook(db_url) as gb:
        # nbgrader's add_submission warns about its own SQLAlchemy session (as in nbgrader autograde)
        warnings.filterwarnings("ignore", message="Object of type .* not in session", module="nbgrader")
        for sub, result in graded:
            where = f"{sub.student}/{sub.assignment}/{sub.notebook}"
            try:
                assignment = gb.find_assignment(sub.assignment)
            except MissingEntry:
                done.not_written.append(f"{where}: nbgrader's gradebook has no assignment {sub.assignment!r} (run "
                                        "nbgrader generate_assignment on it first)")
                continue
            notebook = next((nb for nb in assignment.notebooks if nb.name == sub.notebook), None)
            if notebook is None:
                done.not_in_assignment.append(f"{where}: not a notebook of assignment {sub.assignment!r}")
                continue
            try:
                _write_one(gb, sub, result, notebook)
                gb.db.commit()
                done.submissions += 1
            except MissingEntry as exc:
                gb.db.rollback()
                done.not_written.append(f"{where}: {exc}")
    return done


def _write_one(gb, sub: CourseSubmission, result: SubmissionResult, notebook) -> None:
    from nbgrader.api import MissingEntry

    expected = _exercise_of(notebook)
    if expected is not None and result.notebook != expected.name:  # its metadata names another notebook
        result = SubmissionResult.refused(
            sub.student, expected.name, expected.max_score,
            f"this notebook says it is {result.notebook}, but it was handed in as {expected.name}, which nbgrader's "
            f"assignment {sub.assignment} holds here; hand in {expected.name} itself", attempt=result.attempt)
    gb.update_or_create_student(sub.student)
    try:
        gb.find_submission(sub.assignment, sub.student)
    except MissingEntry:
        gb.add_submission(sub.assignment, sub.student)
    tasks = _tasks_of(result)
    # the fraction of the hidden cases passed, of the points the cell has in nbgrader (which the
    # instructor may have changed in the source notebook)
    passed = {t.name: t.score / t.max_score for t in result.tasks if t.max_score} if result.graded else {}
    for cell in notebook.grade_cells:  # an instructor's own test cells are left to nbgrader
        if cell.name in tasks:
            grade = gb.find_grade(cell.name, sub.notebook, sub.assignment, sub.student)
            grade.auto_score = round(float(cell.max_score) * min(1.0, passed.get(cell.name, 0.0)), 6)
    for cell in notebook.solution_cells:
        task = cell.name.removeprefix("answer_")
        if cell.name.startswith("answer_") and task in tasks:
            found = gb.find_comment(cell.name, sub.notebook, sub.assignment, sub.student)
            found.auto_comment = comment(result, task)


def _exercise_of(notebook):
    """The course's exercise that nbgrader's ``notebook`` is (every task of it is one of the
    notebook's grade cells), or ``None`` for a notebook of the instructor's own."""
    cells = {c.name for c in notebook.grade_cells}
    return next((e for e in EXERCISES.values() if {t.name for t in e.tasks} <= cells), None)


def _tasks_of(result: SubmissionResult) -> set[str]:
    """The names of the tasks of ``result``'s notebook: its exercise's, when it is one of the course's."""
    exercise = EXERCISES.get(result.notebook)
    return {t.name for t in exercise.tasks} if exercise is not None else {t.name for t in result.tasks}
