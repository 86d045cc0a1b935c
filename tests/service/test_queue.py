"""The queue is a table: claims are atomic, results whole, a killed service's work queued again,
and the counted attempt written where jgrade report and export read."""

from __future__ import annotations

import csv
import threading

import pytest

from grader.options import Options
from grader.outputs.gradebook import latest_results
from grader.results import SubmissionResult
from grader.service import publish, queue, worker
from grader.service.models import AuditEvent, Submission
from grader.service.settings import Policy, Settings

from servicebench import fake_result, notebook_bytes, results_json, with_settings


def hand_in(bench, login="ada", times=1):
    student = bench.sign_in(login)
    for _ in range(times):
        assert student.hand_in(("01_rigid_motion.ipynb", notebook_bytes())).status_code == 200
        bench.clock.advance(1)
    return student


def states(bench) -> list[str]:
    with bench.factory() as db:
        return [s.state for s in db.query(Submission).order_by(Submission.id)]


def test_claims_are_oldest_first_and_each_goes_to_one_worker(bench):
    hand_in(bench, "ada", times=3)
    hand_in(bench, "ben", times=3)
    won: list[tuple[str, int]] = []
    lock = threading.Lock()

    def claimer(name):
        while (c := queue.claim(bench.factory, name)) is not None:
            with lock:
                won.append((name, c.id))

    threads = [threading.Thread(target=claimer, args=(f"w{k}",)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert sorted(i for _, i in won) == [1, 2, 3, 4, 5, 6]  # each exactly once
    assert states(bench) == ["grading"] * 6


def test_the_queue_position_is_shown_and_moves(bench):
    ada = hand_in(bench, "ada", times=2)
    with bench.factory() as db:
        first, second = db.query(Submission).order_by(Submission.id).all()
        assert (queue.position(db, first), queue.position(db, second)) == (1, 2)
    assert "2nd in line" in ada.client.get("/").text
    assert "<strong>2</strong> in line" in ada.client.get(f"/attempts/{second.id}").text
    queue.claim(bench.factory, "w")
    assert "Being graded now" in ada.client.get(f"/attempts/{first.id}").text
    assert "<strong>1</strong> in line" in ada.client.get(f"/attempts/{second.id}").text


def test_what_a_killed_service_left_grading_is_queued_again_and_graded_once(bench):
    hand_in(bench, "ada", times=2)
    old = queue.claim(bench.factory, "killed-worker")
    assert queue.requeue_abandoned(bench.factory) == 1
    assert states(bench) == ["queued", "queued"]
    # the killed worker, were it still running, could no longer store a result over the new one
    assert queue.finish(bench.factory, old, fake_result("ada", "01_rigid_motion", 4.0), "killed-worker") == "queued"
    assert bench.grade_queued(score=4.0) == ["graded", "graded"]
    with bench.factory() as db:
        subs = db.query(Submission).order_by(Submission.id).all()
        assert [s.tries for s in subs] == [2, 1]
        assert db.query(AuditEvent).filter_by(action="requeue").count() == 1


def test_a_grader_failure_is_retried_then_given_up_without_costing_an_attempt(bench):
    b = with_settings(bench, Settings(attempts=Policy(capacity=1)))
    ada = hand_in(b, "ada")
    failure = SubmissionResult.refused("ada", "01_rigid_motion", 4.0, "no kernel could run it", infrastructure=True)
    seen = []
    for _ in range(queue.MAX_TRIES):
        claimed = queue.claim(b.factory, "w")
        seen.append(worker.grade_one(b.factory, b.course, claimed, "w", Options(), grade=lambda *a: failure))
    assert seen == ["queued", "queued", "failed"]
    assert queue.claim(b.factory, "w") is None
    page = ada.client.get("/").text
    assert "the grader failed; it cost no attempt" in page and "Attempts left: <strong>1</strong>" in page
    assert not b.course.results.exists() or not (b.course.results / "ada" / "01_rigid_motion.json").exists()


def test_each_attempt_is_graded_with_its_own_attempt_number(bench):
    hand_in(bench, "ada", times=2)
    seen = []

    def grade(sub, name, secret, options):
        seen.append((sub.student, name, options.attempt, sub.path.name, sub.path.parent.parent.name))
        return fake_result(sub.student, name, 4.0, options.attempt)

    while (c := queue.claim(bench.factory, "w")) is not None:
        worker.grade_one(bench.factory, bench.course, c, "w", Options(),
                         grade=grade)
    assert seen == [("ada", "01_rigid_motion", "1", "01_rigid_motion.ipynb", "uploads"),
                    ("ada", "01_rigid_motion", "2", "01_rigid_motion.ipynb", "uploads")]


@pytest.mark.parametrize("counts,expected", [("best", ("1", 4.0)), ("last", ("2", 2.0))])
def test_the_counted_attempt_is_in_the_results_folder(bench, counts, expected):
    b = with_settings(bench, Settings(attempts=Policy(counts=counts)))
    ada = b.sign_in("ada")
    ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes()))
    assert b.grade_queued(score=4.0) == ["graded"]
    ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes()))
    assert b.grade_queued(score=2.0) == ["graded"]
    result = results_json(b, "ada", "01_rigid_motion")
    assert (result["attempt"], result["score"]) == expected
    (latest,) = latest_results(b.course.results)  # what jgrade report and jgrade export read
    assert (latest.attempt, latest.score) == expected
    rows = list(csv.DictReader((b.course.results / "grades.csv").open()))
    assert rows[0]["student"] == "ada" and float(rows[0]["01_rigid_motion"]) == expected[1]
    assert (b.course.results / "ada" / "feedback.html").exists()
    page = ada.client.get("/").text
    assert f"{expected[1]:g} / 4</span> (attempt {expected[0]})" in page


def test_a_graded_hand_in_not_yet_published_is_published_at_the_next_start(bench):
    hand_in(bench, "ada")
    claimed = queue.claim(bench.factory, "w")
    queue.finish(bench.factory, claimed, fake_result("ada", "01_rigid_motion", 4.0), "w")  # then the service died
    assert not (bench.course.results / "ada" / "01_rigid_motion.json").exists()
    assert publish.publish_pending(bench.factory, bench.course.folder, bench.course.secret, bench.course.settings) == 1
    assert results_json(bench, "ada", "01_rigid_motion")["score"] == 4.0
    assert publish.publish_pending(bench.factory, bench.course.folder, bench.course.secret, bench.course.settings) == 0


def test_a_second_service_on_the_same_course_is_refused(bench):
    held = queue.hold_course(bench.course.folder)
    try:
        with pytest.raises(queue.CourseBusy, match="another jgrade serve is running on this course"):
            queue.hold_course(bench.course.folder)
    finally:
        held.close()
    queue.hold_course(bench.course.folder).close()  # free again once the first lets go


def test_a_hand_in_that_keeps_killing_its_worker_is_given_up_after_max_tries(bench):
    ada = hand_in(bench, "ada")
    for k in range(queue.MAX_TRIES):
        assert queue.claim(bench.factory, f"w{k}") is not None
        assert queue.requeue_abandoned(bench.factory, worker="someone-else") == 0  # only the ended worker's
        queued_again = queue.requeue_abandoned(bench.factory, worker=f"w{k}")  # w{k} ended while grading
        assert queued_again == (1 if k + 1 < queue.MAX_TRIES else 0)
    assert states(bench) == ["failed"] and queue.claim(bench.factory, "w") is None
    assert "it cost no attempt" in ada.client.get("/").text


def test_sign_in_and_sign_out_forms_are_small(bench):
    token = bench.add_students("ada")["ada"]
    client = bench.client()
    assert client.post("/signin", data={"token": token, "pad": "x" * 10_000}).status_code == 400
    assert client.post("/signin", data={"token": token}).status_code == 303
