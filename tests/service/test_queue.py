"""The queue is a table: claims are atomic, results whole, a killed service's work queued again,
and the counted attempt written where jgrade report and export read; each test on SQLite and on
PostgreSQL (a real cluster, ``conftest.postgres``; skipped, saying why, where none is installed)."""

from __future__ import annotations

import csv
import threading
import time

import pytest

from grader.options import Options
from grader.outputs.gradebook import latest_results
from grader.results import SubmissionResult
from grader.service import models, publish, queue, worker
from grader.service.models import AuditEvent, Submission
from grader.service.settings import Policy, Settings

from servicebench import Bench, fake_result, new_bench, notebook_bytes, results_json, with_settings


@pytest.fixture(params=["sqlite", "postgresql"])
def bench(request, tmp_path, monkeypatch) -> Bench:
    """The bench on the course's SQLite file, or on a new database of the session's PostgreSQL
    cluster (every command and page of the bench then uses it: ``database_url`` is where they ask)."""
    if request.param == "postgresql":
        url = request.getfixturevalue("postgres").new_database()
        monkeypatch.setattr(models, "database_url", lambda course: url)
    b = new_bench(tmp_path / "course")
    engine = b.factory.kw["bind"]
    assert engine.dialect.name == request.param
    yield b
    engine.dispose()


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
    assert "<strong>2nd</strong> in line" in ada.client.get(f"/attempts/{second.id}").text
    queue.claim(bench.factory, "w")
    assert "Being graded now" in ada.client.get(f"/attempts/{first.id}").text
    assert "<strong>1st</strong> in line" in ada.client.get(f"/attempts/{second.id}").text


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


def test_a_lease_not_renewed_is_queued_again_and_its_worker_cannot_finish(bench):
    """A worker that died where no process monitor sees it (another machine) stops renewing its
    lease; the next claim after ``LEASE_SECONDS`` takes the hand-in up again, and only that claim
    can store a result: the hand-in is graded once."""
    hand_in(bench, "ada")
    t0, lease = 1_000.0, queue.LEASE_SECONDS
    lost = queue.claim(bench.factory, "far-away", now=t0)
    assert queue.renew(bench.factory, lost, "far-away", now=t0 + 30)  # still alive at t0 + 30, then gone
    assert queue.claim(bench.factory, "w", now=t0 + 30 + lease - 1) is None  # its lease still holds
    again = queue.claim(bench.factory, "w", now=t0 + 30 + lease + 1)
    assert (again.id, again.tries) == (lost.id, 2)
    assert not queue.renew(bench.factory, lost, "far-away")  # the stale worker learns it lost the hand-in
    assert queue.finish(bench.factory, lost, fake_result("ada", "01_rigid_motion", 1.0), "far-away") == "grading"
    assert queue.finish(bench.factory, again, fake_result("ada", "01_rigid_motion", 4.0), "w") == "graded"
    with bench.factory() as db:
        (sub,) = db.query(Submission).all()
        assert (sub.state, sub.score, sub.tries) == ("graded", 4.0, 2)
        (event,) = db.query(AuditEvent).filter_by(action="requeue").all()
        assert '"lease_expired": true' in event.detail and '"far-away"' in event.detail
        assert db.query(AuditEvent).filter(AuditEvent.action.like("grade_%")).count() == 1


def test_a_claim_cannot_be_renewed_or_finished_by_an_earlier_claim_of_the_same_worker(bench):
    hand_in(bench, "ada")
    first = queue.claim(bench.factory, "w", now=1_000.0)
    second = queue.claim(bench.factory, "w", now=1_000.0 + queue.LEASE_SECONDS + 1)  # the same name, again
    assert second.tries == first.tries + 1
    assert not queue.renew(bench.factory, first, "w") and queue.renew(bench.factory, second, "w")
    assert queue.finish(bench.factory, first, fake_result("ada", "01_rigid_motion", 1.0), "w") == "grading"
    assert queue.finish(bench.factory, second, fake_result("ada", "01_rigid_motion", 4.0), "w") == "graded"


def test_a_hand_in_whose_leases_keep_running_out_is_given_up_after_max_tries(bench):
    ada = hand_in(bench, "ada")
    now = 1_000.0
    for k in range(queue.MAX_TRIES):
        assert queue.claim(bench.factory, f"w{k}", now=now) is not None
        now += queue.LEASE_SECONDS + 1
    assert queue.requeue_expired(bench.factory, now=now) == 0
    assert states(bench) == ["failed"] and queue.claim(bench.factory, "w", now=now) is None
    assert "it cost no attempt" in ada.client.get("/").text


def test_the_heartbeat_renews_the_lease_while_grading_and_stops_once_the_hand_in_is_lost(bench):
    hand_in(bench, "ada")
    hand_in(bench, "ben")

    def claimed_at(sub_id):
        with bench.factory() as db:
            return db.get(Submission, sub_id).claimed_at

    def grade(sub, name, secret, options):  # grades until its lease was renewed twice
        deadline = time.monotonic() + 10
        while claimed_at(held.id) < held_at + 0.1 and time.monotonic() < deadline:
            time.sleep(0.02)
        return fake_result(sub.student, name, 4.0, options.attempt)

    held = queue.claim(bench.factory, "w")
    with bench.factory() as db:
        held_at = db.get(Submission, held.id).claimed_at
    assert worker.grade_one(bench.factory, bench.course, held, "w", Options(), grade=grade,
                            heartbeat_seconds=0.05) == "graded"
    assert claimed_at(held.id) >= held_at + 0.1

    other = queue.claim(bench.factory, "w")
    beat = worker.Heartbeat(bench.factory, other, "w", 0.05)
    try:
        deadline = time.monotonic() + 10
        while beat.beats < 2 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert beat.beats >= 2 and not beat.lost
        assert queue.requeue_abandoned(bench.factory, worker="w") == 1  # its hand-in is taken away
        while not beat.lost and time.monotonic() < deadline:
            time.sleep(0.02)
        assert beat.lost  # and it stops renewing
    finally:
        beat.stop()


def test_a_form_key_hands_each_notebook_in_once_whatever_sends_it_again(bench):
    """The queue itself refuses a second hand-in of a notebook under the same form key (two sends
    of a form racing past the page's own check): it answers with the attempt the first made."""
    hand_in(bench, "ada")  # ada is a student
    with bench.factory() as db:
        ada = db.query(Submission).first().student_id
    folders = iter(range(100))
    enqueue = lambda notebook, key: queue.enqueue(  # noqa: E731
        bench.factory, student_id=ada, login="ada", notebook=notebook, policy=Policy(), now=bench.clock(),
        folder=f"f{next(folders)}", original_name="x.ipynb", content_hash="h", size=1, form_key=key)
    first = enqueue("02_velocity_propagation", "k1")
    assert isinstance(first, queue.Queued) and first.attempt == 1
    assert enqueue("02_velocity_propagation", "k1") == queue.SentAgain(first.id, 1)
    other = enqueue("03_explicit_jacobian", "k1")  # another notebook of the same form
    assert isinstance(other, queue.Queued)
    assert isinstance(enqueue("02_velocity_propagation", "k2"), queue.Queued)  # another form
    assert isinstance(enqueue("02_velocity_propagation", None), queue.Queued)  # no key: a hand-in each time
    with bench.factory() as db:
        assert db.query(Submission).filter_by(notebook="02_velocity_propagation").count() == 3


def test_places_in_line_read_at_once_are_one_more_than_the_queued_ones_ahead(bench):
    """``positions`` (one query for a page's every attempt) says what counting the queue ahead of
    each says, whichever hand-ins are graded or being graded meanwhile."""
    for login in ("ada", "ben", "cleo"):
        hand_in(bench, login, times=3)
    first = queue.claim(bench.factory, "w1")  # the oldest is being graded
    queue.finish(bench.factory, first, fake_result("ada", "01_rigid_motion", 3.0), "w1")
    queue.claim(bench.factory, "w2")  # and the next
    with bench.factory() as db:
        subs = db.query(Submission).order_by(Submission.id).all()
        places = queue.positions(db, subs)
        queued = [s for s in subs if s.state == "queued"]
        assert len(queued) == 7 and set(places) == {s.id for s in queued}
        for s in subs:
            counted = 1 + sum(o.state == "queued" and o.id < s.id for o in subs) if s.state == "queued" else None
            assert places.get(s.id) == counted == queue.position(db, s)
        assert sorted(places.values()) == list(range(1, 8))
        bens = [s for s in subs if s.student.login == "ben"]
        assert queue.positions(db, bens) == {s.id: places[s.id] for s in bens if s.state == "queued"}
