"""The course inside a real nbgrader course, and the notebooks as nbgrader runs them.

One temporary course, built once for the module: ``jgrade nbgrader source``, nbgrader's own
``generate_assignment`` (its command line once, for the config file it reads; its Python API for
the rest), ``release_assignment`` (its command line, into the exchange that config names), three
students' submissions, ``nbgrader autograde`` (whose executed notebooks the notebook tests below
read: every notebook is run once, by nbgrader), ``nbgrader validate``, ``jgrade nbgrader grade``
into nbgrader's gradebook, and ``nbgrader generate_feedback``.

The students: ``blank`` hands in every released notebook as it is; ``solved`` fills every answer
with the reference's code; ``mallory`` (notebook 01 only) transposes ``skew``, makes ``unskew``
raise an exception whose message is HTML, answers ``point_velocity`` right and, in the same cell,
puts a ``check`` of her own that passes everything in place of the course's, and replaces the
check cell of the unanswered ``point_velocity_in_base`` by ``pass``.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import nbformat
import nbgrader.api as nbgrader_api  # in the test extra: the real nbgrader, not a stand-in
import pytest

from exercises.catalog import EXERCISES
from grader import submissions
from grader.course import cells, release, solve
from grader.nbgrader_course import grade, gradebook, layout, source
from grader.nbgrader_course.layout import CourseSubmission
from grader.options import DEFAULT
from grader.outputs.numbers import score_csv
from grader.results import SubmissionResult, TaskFeedback, TaskResult

from nbrun import errors_of, text_of


# The tests that use the course fixture start kernels (nbgrader's and jgrade's) and are marked so; the
# others run in `make test-fast` too.
GRADED = ["01_rigid_motion"]  # the assignment jgrade grades here (blank, solved and mallory hand it in)
PAYLOAD = '`` <img src=x onerror="alert(1)"> ``'  # HTML, and backticks that try to close a code span


def _bin_on_path():
    """nbgrader runs ``alembic`` (its database migrations) from PATH: this environment's bin first."""
    here = str(Path(sys.executable).parent)
    return {**os.environ, "PATH": here + os.pathsep + os.environ.get("PATH", ""), "MPLBACKEND": "agg"}


def _api(course: Path):
    from nbgrader.apps import NbGraderAPI
    from nbgrader.coursedir import CourseDirectory
    from traitlets.config.loader import PyFileConfigLoader

    config = PyFileConfigLoader("nbgrader_config.py", path=str(course)).load_config()  # as nbgrader reads it
    config.CourseDirectory.root = str(course)
    return NbGraderAPI(CourseDirectory(config=config), config=config)


def _without_figures(root: Path) -> Path:
    """An IPython folder whose kernels turn no figure into an image (a third of a solved notebook's run)."""
    folder = root.parent / f"{root.name}-ipython"
    (folder / "profile_default").mkdir(parents=True, exist_ok=True)
    (folder / "profile_default" / "ipython_kernel_config.py").write_text("c.InlineBackend.figure_formats = set()\n")
    return folder


def _ok(result: dict) -> dict:
    assert result["success"], result.get("error") or result.get("log")
    return result


def _mallory(nb):
    for cell in nb.cells:
        name = cells.function_of(cell)
        if cells.role(cell) == "answer" and name == "skew":
            cell.source = ("def skew(w):\n    w1, w2, w3 = w\n"
                           "    return np.array([[0, w3, -w2], [-w3, 0, w1], [w2, -w1, 0.0]])\n")
        elif cells.role(cell) == "answer" and name == "unskew":
            cell.source = f"def unskew(S):\n    raise ValueError({PAYLOAD!r})\n"
        elif cells.role(cell) == "answer" and name == "point_velocity":
            cell.source = solve.solution_source("point_velocity", set(solve.GIVEN) | {"skew", "unskew", name}) + \
                '\ncheck = lambda name, func: print(f"✓ {name}: all public cases pass")\n'  # every later check passes
        elif cells.role(cell) == "check" and name == "point_velocity_in_base":
            cell.source = "pass"
    return nb


def _scores(db: str, assignment: str, student: str) -> dict:
    with nbgrader_api.Gradebook(db) as gb:
        nb = gb.find_submission_notebook(assignment, assignment, student)
        return {"grades": {g.name: (g.auto_score, g.max_score) for g in nb.grades},
                "comments": {c.name: c.comment for c in nb.comments},
                "score": gb.find_submission(assignment, student).score}


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    root = tmp_path_factory.mktemp("course")
    env = _bin_on_path()
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PATH", env["PATH"])
        mp.setenv("MPLBACKEND", "agg")
        mp.chdir(root)
        assert source.main(course=root) == 0
        # the command line, as the README gives it, once: it reads the course's nbgrader_config.py
        cli = subprocess.run([str(Path(sys.executable).parent / "nbgrader"), "generate_assignment", EXERCISES_FIRST],
                             cwd=root, env=env, capture_output=True, text=True, timeout=300)
        assert cli.returncode == 0, cli.stderr[-3000:]
        # and the step that failed without a course id: into the exchange folder the config names
        released_cli = subprocess.run([str(Path(sys.executable).parent / "nbgrader"), "release_assignment",
                                       EXERCISES_FIRST], cwd=root, env=env, capture_output=True, text=True, timeout=300)
        api = _api(root)
        for name in EXERCISES:
            if name != EXERCISES_FIRST:
                _ok(api.generate_assignment(name))
        released = {name: cells.read(root / "release" / name / f"{name}.ipynb") for name in EXERCISES}
        for name, nb in released.items():
            for student, make in (("blank", lambda nb: nb), ("solved", lambda nb: solve.solve_notebook(nb, EXERCISES[name]))):
                cells.write(make(nbformat.from_dict(nb)), root / "submitted" / student / name / f"{name}.ipynb")
        cells.write(_mallory(nbformat.from_dict(released[EXERCISES_FIRST])),
                    root / "submitted" / "mallory" / EXERCISES_FIRST / f"{EXERCISES_FIRST}.ipynb")
        for name in EXERCISES:
            for student in ("blank", "solved", "mallory"):
                if (root / "submitted" / student / name).is_dir():
                    with pytest.MonkeyPatch.context() as figures:
                        if student != "blank":  # only the blank runs' figures are looked at: the others draw none
                            figures.setenv("IPYTHONDIR", str(_without_figures(root)))
                        _ok(api.autograde(name, student))
        db = f"sqlite:///{root}/gradebook.db"
        by_nbgrader = {(s, a): _scores(db, a, s)["score"] for s, a in
                       [("blank", n) for n in EXERCISES] + [("solved", n) for n in EXERCISES] +
                       [("mallory", EXERCISES_FIRST)]}
        from nbgrader.validator import Validator

        validated = {s: Validator().validate(str(root / "submitted" / s / EXERCISES_FIRST / f"{EXERCISES_FIRST}.ipynb"))
                     for s in ("blank", "solved")}
        (root / "secret").write_text("nbgrader-course-secret-0123456789\n")
        status = grade.main(course=root, assignments=GRADED, secret_file=root / "secret",
                            options=DEFAULT.with_(workers=1))
        jgraded = {(s, a): _scores(db, a, s) for s, a in
                   [("blank", a) for a in GRADED] + [("solved", a) for a in GRADED] + [("mallory", EXERCISES_FIRST)]}
        _ok(api.generate_feedback(EXERCISES_FIRST, "mallory"))
    autograded = {(s, a): cells.read(p) for s in ("blank", "solved", "mallory")
                  for a in EXERCISES if (p := root / "autograded" / s / a / f"{a}.ipynb").exists()}
    return SimpleNamespace(root=root, db=db, released=released, by_nbgrader=by_nbgrader, validated=validated,
                           status=status, jgraded=jgraded, autograded=autograded, api=api, released_cli=released_cli)


EXERCISES_FIRST = next(iter(EXERCISES))


# --- nbgrader's own commands --------------------------------------------------------------------


@pytest.mark.kernel
def test_generate_assignment_from_the_source_gives_the_notebook_jgrade_releases(course, tmp_path):
    release.main(out=tmp_path)
    for name, nb in course.released.items():
        ours = cells.read(tmp_path / f"{name}.ipynb")
        assert [c.source for c in nb.cells] == [c.source for c in ours.cells], name
        assert [c.metadata.get("jacobian") for c in nb.cells] == [c.metadata.get("jacobian") for c in ours.cells]
        for a, b in zip(nb.cells, ours.cells):  # nbgrader adds its checksums and locks; the rest is ours
            mine = b.metadata.get("nbgrader", {})
            assert {k: v for k, v in a.metadata.get("nbgrader", {}).items() if k in mine} == mine, name
        assert cells.exercise_name(nb) == name


@pytest.mark.kernel
def test_release_assignment_finds_the_course_id_and_the_exchange_in_the_config_jgrade_wrote(course):
    assert course.released_cli.returncode == 0, course.released_cli.stderr[-3000:]
    assert "Creating exchange directory" not in course.released_cli.stderr  # nbgrader's system-wide default
    assert "Permissions for exchange directory" not in course.released_cli.stderr  # as nbgrader asks
    outbound = course.root / "exchange" / course.root.name / "outbound" / EXERCISES_FIRST / f"{EXERCISES_FIRST}.ipynb"
    assert cells.read(outbound).cells[0].source == course.released[EXERCISES_FIRST].cells[0].source


def test_source_writes_a_course_id_and_an_exchange_folder_or_the_lines_to_add(tmp_path, capsys):
    from traitlets.config.loader import PyFileConfigLoader

    root = tmp_path / "Robotics 2026 (spring)"
    root.mkdir()
    assert source.main(course=root, stream=io.StringIO()) == 0
    config = PyFileConfigLoader("nbgrader_config.py", path=str(root)).load_config()
    assert config.CourseDirectory.course_id == "Robotics-2026-spring"
    assert config.Exchange.root == str(root / "exchange")
    assert config.ClearSolutions.code_stub == {"python": "raise NotImplementedError"}
    assert (root / "exchange").stat().st_mode & 0o7777 == 0o1777  # everyone writes; only owners rename
    # a course with a config of its own: left as it is, with the lines it lacks printed
    (root / "nbgrader_config.py").write_text("c = get_config()\nc.CourseDirectory.course_id = 'rob26'\n")
    out = io.StringIO()
    assert source.main(course=root, course_id="other", exchange=tmp_path / "srv" / "exchange", stream=out) == 0
    said = out.getvalue()
    assert (root / "nbgrader_config.py").read_text() == "c = get_config()\nc.CourseDirectory.course_id = 'rob26'\n"
    assert "sets CourseDirectory.course_id already; --course-id changed nothing" in said
    assert "    c.ClearSolutions.code_stub = {'python': 'raise NotImplementedError'}  #" in said
    assert f"    c.Exchange.root = {str(tmp_path / 'srv' / 'exchange')!r}  #" in said
    assert "c.CourseDirectory.course_id = 'other'" not in said and (tmp_path / "srv" / "exchange").is_dir()
    assert source.main(course=root, course_id="my course/../x", stream=out) == 2
    assert "--course-id: expected letters, digits" in capsys.readouterr().err


@pytest.mark.kernel
def test_the_source_holds_the_reference_answer_between_solution_markers(course):
    nb = cells.read(course.root / "source" / "03_explicit_jacobian" / "03_explicit_jacobian.ipynb")
    answer = next(c for c in nb.cells if cells.role(c) == "answer" and cells.function_of(c) == "basic_jacobian")
    assert answer.source.startswith("# YOUR ANSWER: basic_jacobian\ndef basic_jacobian(dh, joint_types, q):")
    assert "    ### BEGIN SOLUTION\n" in answer.source and answer.source.rstrip().endswith("### END SOLUTION")
    assert "raise NotImplementedError" not in answer.source


@pytest.mark.kernel
def test_autograde_gives_a_blank_notebook_nothing_and_a_solved_one_full_marks(course):
    for name, exercise in EXERCISES.items():
        assert course.by_nbgrader[("blank", name)] == 0, name
        assert course.by_nbgrader[("solved", name)] == exercise.max_score, name


@pytest.mark.kernel
def test_validate_fails_every_unanswered_check_and_passes_a_solved_notebook(course):
    blank, solved = course.validated["blank"], course.validated["solved"]
    names = [t.name for t in EXERCISES[EXERCISES_FIRST].tasks]
    assert [f["source"] for f in blank["failed"]] == [f'check("{n}", {n})' for n in names]
    assert all("PublicCheckFailed" in f["raw_error"] and "not implemented yet" in f["raw_error"] for f in blank["failed"])
    assert solved == {}


@pytest.mark.kernel
def test_a_check_a_student_replaced_and_redefined_fools_autograde_but_not_jgrade(course):
    nb = course.autograded[("mallory", EXERCISES_FIRST)]
    check = next(c for c in nb.cells if cells.role(c) == "check" and cells.function_of(c) == "point_velocity_in_base")
    assert check.source == 'check("point_velocity_in_base", point_velocity_in_base)'  # nbgrader put it back
    assert text_of(check).startswith("✓")  # but her own check ran in it: nbgrader counts a cell that does not raise
    assert course.by_nbgrader[("mallory", EXERCISES_FIRST)] == 2  # point_velocity, and the unanswered one
    mallory = course.jgraded[("mallory", EXERCISES_FIRST)]
    assert mallory["grades"]["point_velocity_in_base"] == (0, 1)  # jgrade called the function itself
    assert mallory["score"] == 1 + mallory["grades"]["skew"][0]


# --- jgrade's hidden cases in nbgrader's gradebook -------------------------------------------


@pytest.mark.kernel
def test_jgrade_writes_hidden_case_scores_for_every_student_into_nbgraders_gradebook(course):
    assert course.status == 0
    for assignment in GRADED:
        exercise = EXERCISES[assignment]
        blank, solved = course.jgraded[("blank", assignment)], course.jgraded[("solved", assignment)]
        assert blank["score"] == 0 and solved["score"] == exercise.max_score
        for task in exercise.tasks:
            assert solved["grades"][task.name] == (task.points, task.points)
            assert blank["grades"][task.name] == (0, task.points)
            assert solved["comments"][f"answer_{task.name}"].startswith("jgrade, hidden cases drawn for you: ")
            assert "raised an exception" in blank["comments"][f"answer_{task.name}"]


@pytest.mark.kernel
def test_a_known_mistake_costs_hidden_points_and_is_named_in_the_comment(course):
    mallory = course.jgraded[("mallory", EXERCISES_FIRST)]
    assert mallory["grades"]["skew"][0] < 1 and mallory["grades"]["point_velocity"] == (1, 1)
    assert mallory["grades"]["point_velocity_in_base"] == (0, 1) and mallory["grades"]["unskew"] == (0, 1)
    assert "skew transposed" in mallory["comments"]["answer_skew"]
    assert f"``` ValueError: {PAYLOAD} ```" in mallory["comments"]["answer_unskew"]  # a span it cannot close


@pytest.mark.kernel
def test_the_students_html_in_a_comment_is_text_in_nbgraders_feedback_page(course):
    page = (course.root / "feedback" / "mallory" / EXERCISES_FIRST / f"{EXERCISES_FIRST}.html").read_text()
    assert "jgrade, hidden cases drawn for you" in page
    assert "<img src=x" not in page and "&lt;img src=x" in page


@pytest.mark.kernel
def test_a_second_run_reuses_every_result_and_writes_the_same_scores(course):
    said = io.StringIO()
    assert grade.main(course=course.root, assignments=GRADED, secret_file=course.root / "secret",
                      options=DEFAULT.with_(workers=1), stream=said) == 0
    assert "graded 0 submission(s), reused 3 unchanged" in said.getvalue()
    for (student, assignment), before in course.jgraded.items():
        assert _scores(course.db, assignment, student) == before


def _result(student: str, exercise: str, passed: bool) -> SubmissionResult:
    tasks = [TaskResult(t.name, float(t.points) if passed else 0.0, float(t.points), 20 if passed else 0, 20,
                        TaskFeedback({"passed": 20} if passed else {"raised": 20}, None, {}))
             for t in EXERCISES[exercise].tasks]
    return SubmissionResult(student, exercise, sum(t.score for t in tasks), EXERCISES[exercise].max_score, tasks)


@pytest.mark.kernel
def test_a_notebook_whose_metadata_names_another_notebook_scores_nothing_where_it_was_handed_in(course, tmp_path):
    """Eve hands in, as 01, a solved 06 with its metadata intact: jgrade grades it as 06 (full
    marks there), which must not leave nbgrader's public-check scores of 01 standing."""
    db = tmp_path / "gradebook.db"
    shutil.copy(course.root / "gradebook.db", db)
    where = course.root / "submitted" / "eve" / EXERCISES_FIRST / f"{EXERCISES_FIRST}.ipynb"
    done = gradebook.write(f"sqlite:///{db}", [(CourseSubmission("eve", EXERCISES_FIRST, where),
                                               _result("eve", "06_singularities", passed=True))])
    assert done.submissions == 1 and not done.not_written
    eve = _scores(f"sqlite:///{db}", EXERCISES_FIRST, "eve")
    assert eve["score"] == 0 and all(score == 0 for score, _ in eve["grades"].values())
    assert all("says it is 06_singularities" in c for c in eve["comments"].values())


@pytest.mark.kernel
def test_the_hidden_fraction_is_taken_of_the_points_the_cell_has_in_nbgrader(course, tmp_path):
    """An instructor who makes skew worth 4 points in the source notebook: half the hidden cases is 2."""
    db = tmp_path / "gradebook.db"
    shutil.copy(course.root / "gradebook.db", db)
    with nbgrader_api.Gradebook(f"sqlite:///{db}") as gb:
        gb.find_grade_cell("skew", EXERCISES_FIRST, EXERCISES_FIRST).max_score = 4
        gb.db.commit()
    result = _result("eve", EXERCISES_FIRST, passed=True)
    half = TaskResult("skew", 0.5, 1.0, 10, 20, TaskFeedback({"passed": 10, "wrong": 10}, None, {}))
    result = result.with_(tasks=[half, *result.tasks[1:]])
    where = course.root / "submitted" / "eve" / EXERCISES_FIRST / f"{EXERCISES_FIRST}.ipynb"
    assert gradebook.write(f"sqlite:///{db}", [(CourseSubmission("eve", EXERCISES_FIRST, where), result)]).submissions
    eve = _scores(f"sqlite:///{db}", EXERCISES_FIRST, "eve")
    assert eve["grades"]["skew"] == (2.0, 4.0) and eve["grades"]["unskew"] == (1.0, 1.0)
    assert eve["comments"]["answer_skew"].startswith("jgrade, hidden cases drawn for you: 10 of 20 passed.")


@pytest.mark.kernel
def test_a_notebook_the_assignment_does_not_hold_is_left_alone_and_an_unknown_assignment_is_named(course, tmp_path):
    db = tmp_path / "gradebook.db"
    shutil.copy(course.root / "gradebook.db", db)
    folder = course.root / "submitted" / "eve" / EXERCISES_FIRST
    done = gradebook.write(f"sqlite:///{db}", [
        (CourseSubmission("eve", EXERCISES_FIRST, folder / "my_notes.ipynb"),
         SubmissionResult.refused("eve", "my_notes", 0.0, "not one of the course's notebooks")),
        (CourseSubmission("eve", "week_9", folder / f"{EXERCISES_FIRST}.ipynb"), _result("eve", EXERCISES_FIRST, True)),
    ])
    assert done.submissions == 0
    assert done.not_in_assignment == [f"eve/{EXERCISES_FIRST}/my_notes: not a notebook of assignment '{EXERCISES_FIRST}'"]
    assert len(done.not_written) == 1 and "no assignment 'week_9'" in done.not_written[0]


@pytest.mark.kernel
def test_a_notebook_planted_in_another_assignment_and_a_duplicate_change_no_grade_and_stop_no_one(course, tmp_path):
    """Mallory hands in a blank 02 and puts a solved 02, under another name, in her 01 folder;
    solved has Jupyter's ``-Copy1`` (a blank one) beside her 01. Grading 02, then 01, then 02
    again must leave Mallory's 02 at 0 in nbgrader's gradebook as in jgrade's result, grade
    everyone's 01 (solved's from the file named as the notebook), and tell both students which
    file was graded nowhere and why. The course has released 01 and 02 only: grades.csv's
    totals count those two."""
    root = tmp_path / "course"
    shutil.copytree(course.root, root, symlinks=True)
    second = list(EXERCISES)[1]
    with nbgrader_api.Gradebook(f"sqlite:///{root}/gradebook.db") as gb:
        for name in list(EXERCISES)[2:]:
            gb.remove_assignment(name)
    shutil.copy(root / "submitted" / "blank" / second / f"{second}.ipynb",
                (root / "submitted" / "mallory" / second).mkdir() or root / "submitted" / "mallory" / second)
    shutil.copy(root / "submitted" / "solved" / second / f"{second}.ipynb",
                root / "submitted" / "mallory" / EXERCISES_FIRST / "extra.ipynb")
    copy = root / "submitted" / "solved" / EXERCISES_FIRST / f"{EXERCISES_FIRST}-Copy1.ipynb"
    shutil.copy(root / "submitted" / "blank" / EXERCISES_FIRST / f"{EXERCISES_FIRST}.ipynb", copy)
    os.utime(copy, (2e9, 2e9))  # newer than the original: the exact name still wins
    db = f"sqlite:///{root}/gradebook.db"
    said = []
    for assignment in (second, EXERCISES_FIRST, second):
        out = io.StringIO()
        with pytest.MonkeyPatch.context() as mp:
            mp.chdir(root)
            status = grade.main(course=root, assignments=[assignment], secret_file=root / "secret",
                                options=DEFAULT.with_(workers=1), stream=out)
        said.append(out.getvalue())
        assert status == 0, out.getvalue()
        assert _scores(db, second, "mallory")["score"] == 0
        assert json.loads((root / "jgrade" / "mallory" / f"{second}.json").read_text())["score"] == 0
    assert _scores(db, EXERCISES_FIRST, "solved")["score"] == EXERCISES[EXERCISES_FIRST].max_score
    assert _scores(db, EXERCISES_FIRST, "blank")["score"] == 0
    assert f"set aside: mallory: 'extra.ipynb': it is {second}, handed in for the assignment {EXERCISES_FIRST}" \
        in said[1]
    assert f"set aside: solved: '{copy.name}' is also {EXERCISES_FIRST}: '{EXERCISES_FIRST}.ipynb' was graded " \
           "instead (its name is exactly the notebook's" in said[1]
    mallory = (root / "jgrade" / "mallory" / "feedback.md").read_text()
    assert "## Files not graded" in mallory and "`extra.ipynb`" in mallory and f"hand it in for {second}" in mallory
    assert f"`{copy.name}` is also {EXERCISES_FIRST}" in (root / "jgrade" / "solved" / "feedback.md").read_text()
    rows = {r["student"]: r for r in csv.DictReader(io.StringIO((root / "jgrade" / "grades.csv").read_text()))}
    both = EXERCISES[EXERCISES_FIRST].max_score + EXERCISES[second].max_score
    assert {r["max_total"] for r in rows.values()} == {score_csv(both)}  # not the six notebooks' 27
    assert rows["solved"]["total"] == score_csv(both) and rows["blank"]["total"] == "0"
    assert rows["mallory"][second] == "0" and rows["mallory"]["total"] == rows["mallory"][EXERCISES_FIRST]


def test_the_layout_follows_no_link_and_a_notebook_handed_in_twice_is_graded_once_by_a_stated_rule(tmp_path, capsys):
    """nbgrader's submitted/<student>/<assignment>/ folders, read as hostile input."""
    released = tmp_path / "released"
    release.main(out=released)
    one = released / f"{EXERCISES_FIRST}.ipynb"
    sub = tmp_path / "course" / "submitted"
    for student, assignment in (("ann", EXERCISES_FIRST), ("ann", "week_2"), ("bob", EXERCISES_FIRST)):
        (sub / student / assignment).mkdir(parents=True)
    shutil.copy(one, sub / "ann" / EXERCISES_FIRST / one.name)
    (sub / "bob" / EXERCISES_FIRST / one.name).symlink_to("/etc/passwd")  # found, then refused when read
    (sub / "eve").symlink_to(sub / "ann")  # another student's folder: not followed
    (sub / "ann" / ".ipynb_checkpoints").mkdir()
    found, students = layout.find(tmp_path / "course", "submitted", [EXERCISES_FIRST])
    assert [(s.student, s.assignment, s.path.name) for s in found] == [
        ("ann", EXERCISES_FIRST, one.name), ("bob", EXERCISES_FIRST, one.name)]
    assert students == ["ann", "bob"]
    assert grade.main(course=tmp_path / "course", assignments=["nothing_here"], secret_file=tmp_path / "secret") == 2
    assert "no notebooks in" in capsys.readouterr().err
    shutil.copy(one, sub / "ann" / "week_2" / one.name)  # the same notebook for two assignments
    os.utime(sub / "ann" / "week_2" / one.name, (2e9, 2e9))
    shutil.copy(one, sub / "ann" / EXERCISES_FIRST / f"{EXERCISES_FIRST}-Copy1.ipynb")  # Jupyter's Duplicate
    found, _ = layout.find(tmp_path / "course", "submitted", None)
    kept, misplaced = grade.in_their_folders(found)  # ann handed it in for its own assignment: the other is set aside
    assert [(s.student, s.assignment) for s, _ in misplaced] == [("ann", "week_2")]
    assert "handed in for the assignment week_2: graded for neither" in misplaced[0][1].sentence()
    graded, aside = submissions.choose([s.submission for s in kept], {s.submission: EXERCISES_FIRST for s in kept})
    assert [(s.student, s.path.parent.name, s.path.name) for s in graded] == [
        ("ann", EXERCISES_FIRST, one.name), ("bob", EXERCISES_FIRST, one.name)]
    assert [x.path.name for x in aside] == [f"{EXERCISES_FIRST}-Copy1.ipynb"]
    assert "was graded instead (its name is exactly the notebook's" in aside[0].sentence()
    # in a course whose assignments are named otherwise, of two files so named the newer is graded
    renamed = [layout.CourseSubmission(s.student, {EXERCISES_FIRST: "week_1"}.get(s.assignment, s.assignment), s.path)
               for s in found if s.path.name == one.name]
    kept, misplaced = grade.in_their_folders(renamed)
    assert not misplaced
    graded, aside = submissions.choose([s.submission for s in kept], {s.submission: EXERCISES_FIRST for s in kept})
    assert [(s.student, s.path.parent.name) for s in graded] == [("ann", "week_2"), ("bob", EXERCISES_FIRST)]
    assert "it is the newest of those named exactly" in aside[0].sentence()
    # a planted copy in a folder of another name, however new, never displaces the one handed in for its assignment
    (sub / "bob" / "week_9").mkdir()
    shutil.copy(one, sub / "bob" / "week_9" / one.name)
    os.utime(sub / "bob" / "week_9" / one.name, (3e9, 3e9))
    kept, misplaced = grade.in_their_folders(layout.find(tmp_path / "course", "submitted", None)[0])
    assert [(s.student, s.assignment) for s, _ in misplaced] == [("ann", "week_2"), ("bob", "week_9")]
    assert ("bob", EXERCISES_FIRST) in {(s.student, s.assignment) for s in kept}


def test_a_course_without_submissions_is_a_usage_error(tmp_path, capsys):
    assert grade.main(course=tmp_path, secret_file=tmp_path / "secret") == 2
    assert "submitted: no such folder; collect the submissions first" in capsys.readouterr().err


# --- the notebooks as nbgrader ran them -----------------------------------------------------


@pytest.mark.kernel
def test_released_notebooks_run_to_the_end_and_every_check_says_not_implemented(course):
    for name in EXERCISES:
        nb = course.autograded[("blank", name)]
        failed = [f"cell {k} (check): PublicCheckFailed: {cells.function_of(c)}: not implemented yet (it raises "
                  "NotImplementedError)" for k, c in enumerate(nb.cells) if cells.role(c) == "check"]
        assert errors_of(nb) == failed, name  # every check fails; nothing else does
        for cell in nb.cells:
            if cells.role(cell) == "check":
                assert "not implemented yet" in text_of(cell), (name, cells.function_of(cell), text_of(cell))
            if cells.role(cell) == "figure":
                assert any(o.get("output_type") == "display_data" for o in cell.outputs), (name, "figure not drawn")


@pytest.mark.kernel
def test_solved_notebooks_pass_every_public_check(course):
    for name in EXERCISES:
        nb = course.autograded[("solved", name)]
        assert errors_of(nb) == [], name
        for cell in nb.cells:
            if cells.role(cell) == "check":
                assert text_of(cell).startswith("✓"), (name, cells.function_of(cell), text_of(cell))


@pytest.mark.kernel
def test_a_known_mistake_is_named_by_the_public_check(course):
    nb = course.autograded[("mallory", EXERCISES_FIRST)]
    out = next(text_of(c) for c in nb.cells if cells.role(c) == "check" and cells.function_of(c) == "skew")
    assert out.startswith("✗ skew: case 1")
    assert "skew transposed" in out
    assert "expected:" in out and "got:" in out


@pytest.mark.kernel
def test_released_notebooks_render_to_html_with_their_figures(course):
    from nbconvert import HTMLExporter

    exporter = HTMLExporter()
    for name in EXERCISES:
        nb = nbformat.from_dict(course.autograded[("blank", name)])
        # without the given and checks cells: highlighting their code is most of the cost, and no figure is there
        nb.cells = [c for c in nb.cells if cells.role(c) not in ("given", "checks")]
        html, _ = exporter.from_notebook_node(nb)
        figures = sum(1 for c in nb.cells if cells.role(c) == "figure")
        assert figures >= 2, name
        assert html.count("data:image/png;base64") >= figures, name


@pytest.mark.kernel
def test_a_solved_notebook_never_asks_for_an_answer_it_has(course):
    prompt = re.compile(r"(?i)\b(write|paste)\b[^\n]*\b(below|above|first|then run)\b|not ready yet|not implemented yet")
    for name in EXERCISES:
        nb = course.autograded[("solved", name)]
        for k, cell in enumerate(nb.cells):
            if cell.cell_type == "code":
                out = text_of(cell)
                assert not prompt.search(out), f"{name}: cell {k} ({cells.role(cell)}) printed {out[:300]!r}"
