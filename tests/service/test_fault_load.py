"""``jgrade serve`` killed with SIGKILL three times while a few students hand in and it grades,
and started again each time: every hand-in acknowledged is graded exactly once, none lost, no
result half written, all of it published.

The load is ``make bench-serve``'s (``grader.service.loadbench``) at a few students: real
``jgrade serve`` processes on loopback, real kernels, students signed in through their links and
handing in through the upload form; a browser whose upload got no answer (the service was
killed meanwhile) hands it in again once the service is back, as a student would. The single
kill while one hand-in is graded, and its worker's kill, are ``test_serve_end_to_end.py``'s.
Everything is bounded: the run raises past its deadline, and the service's whole process group
is killed however the test ends.

The service's workers leave publishing to its publisher, which publishes in rounds
(``publish.publish_pending``): the first test here checks that a round writes what publishing each
hand-in by itself writes.
"""

from __future__ import annotations

import json
import sqlite3

import pytest

from grader.options import Options
from grader.service import loadbench, publish, queue, worker
from grader.service.models import Student, Submission

from servicebench import fake_result, notebook_bytes


def test_a_publishing_round_writes_what_publishing_each_hand_in_writes(bench):
    scores = {("ada", "01_rigid_motion"): [2.0, 4.0, 3.0], ("ben", "01_rigid_motion"): [1.0],
              ("ben", "02_velocity_propagation"): [4.0]}
    for login in ("ada", "ben"):
        student = bench.sign_in(login)
        for (who, notebook), tries in scores.items():
            for _ in tries if who == login else []:
                assert student.hand_in((f"{notebook}.ipynb", notebook_bytes(notebook))).status_code == 200
                bench.clock.advance(1)
    given = {key: list(tries) for key, tries in scores.items()}
    while (claimed := queue.claim(bench.factory, "w")) is not None:  # graded as the service's workers do now
        score = given[(claimed.login, claimed.notebook)].pop(0)
        assert worker.grade_one(bench.factory, bench.course, claimed, "w", Options(), publish_now=False,
                                grade=lambda sub, name, secret, options: fake_result(
                                    sub.student, name, score, options.attempt)) == "graded"
    results = bench.course.results
    assert not (results / "ada" / "01_rigid_motion.json").exists()  # stored, not yet published
    course = bench.course
    assert publish.publish_pending(bench.factory, course.folder, course.secret, course.settings) == 3
    assert publish.publish_pending(bench.factory, course.folder, course.secret, course.settings) == 0
    with bench.factory() as db:
        assert all(s.published for s in db.query(Submission))
    files = ["ada/01_rigid_motion.json", "ben/01_rigid_motion.json", "ben/02_velocity_propagation.json",
             "ada/feedback.md", "ben/feedback.md", "grades.csv"]
    round_wrote = {name: (results / name).read_text() for name in files}
    assert json.loads(round_wrote["ada/01_rigid_motion.json"])["score"] == 4.0  # the best attempt counts
    with bench.factory() as db, db.begin():
        db.query(Submission).update({Submission.published: False})
    for name in files:
        (results / name).unlink()
    for login, notebook in scores:  # one at a time, as a worker publishing right after grading does
        with bench.factory() as db:
            sid = db.query(Student).filter_by(login=login).one().id
        assert publish.publish(bench.factory, course.folder, course.secret, course.settings, sid, notebook) == 1
    assert {name: (results / name).read_text() for name in files} == round_wrote

STUDENTS = 2  # x 6 notebooks: 12 hand-ins, enough for three kills while uploads come and grading goes on
DEADLINE_SECONDS = 150  # the run gives up (and is cleaned up) past this; it takes ~30 s on an idle machine


@pytest.mark.kernel
def test_three_kill_9s_during_hand_ins_and_grading_lose_nothing_and_grade_each_once(tmp_path):
    klass = loadbench.build_class(tmp_path / "class", STUDENTS)
    run = loadbench.serve_run(tmp_path / "serve", klass, workers=2, window=10.0, browsers=1, kills=3, secret=None,
                              batch_scores=None, timeout=DEADLINE_SECONDS, say=lambda text: None,
                              request_seconds=20.0)
    checks = run.checks
    assert run.kills == 3 and run.kills_during_hand_ins >= 1, run  # killed while uploads came, then while it graded
    assert all(g >= 1 for g in run.grading_at_kills), run.grading_at_kills  # each kill found a hand-in being graded
    assert len(run.start_seconds) == 4  # started again after each kill
    # nothing lost: every acknowledged hand-in is a row, and only one: a form sent again after its
    # upload got no answer hands in nothing twice (its key, ``submissions.form_key``)
    assert checks.acknowledged == STUDENTS * 6 and checks.acknowledged_missing == 0
    assert checks.rows == checks.acknowledged
    # each graded exactly once (one grade_graded audit line a row), none failed, every result whole, all published
    assert checks.graded == checks.rows and checks.failed == 0 and checks.not_graded_once == 0
    assert checks.results_unreadable == 0 and checks.published_missing == 0
    assert checks.requeues >= 1  # what a kill left being graded was queued again at the next start
    assert checks.ok
    course = tmp_path / "serve" / "course"
    with sqlite3.connect(course / "service.sqlite") as db:
        rows = db.execute("SELECT s.id, t.login, s.notebook, s.state, s.score, s.result, s.published FROM submissions s"
                          " JOIN students t ON t.id = s.student_id").fetchall()
        graded = db.execute("SELECT submission_id, count(*) FROM audit WHERE action = 'grade_graded'"
                            " GROUP BY submission_id").fetchall()
    assert sorted(n for _, n in graded) == [1] * len(rows)
    assert {(login, nb) for _, login, nb, *_ in rows} == {(w, nb) for w in klass.logins for nb in klass.notebooks}
    for _, login, notebook, state, score, result, published in rows:
        assert state == "graded" and published == 1 and json.loads(result)["score"] == score
    # the solved notebooks full marks, the wrong ones not: grading went on as it should across the kills
    for login in klass.logins:
        for notebook in klass.notebooks:
            counted = json.loads((course / "results" / login / f"{notebook}.json").read_text())
            full = counted["score"] == counted["max_score"]
            assert full != ((login, notebook) in klass.wrong), (login, notebook, counted["score"])
    with sqlite3.connect(course / "results" / "gradebook.sqlite") as book:
        assert book.execute("SELECT count(DISTINCT student || '/' || notebook) FROM results").fetchone() == (
            STUDENTS * 6,)
