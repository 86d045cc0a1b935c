"""Attempts as a token bucket, on an injected clock: attempts left, refill, refusal, grants, a flood."""

from __future__ import annotations

import threading
import time

from hypothesis import given, settings as hsettings, strategies as st

from grader.service.bucket import attempts_left
from grader.service.models import Grant, Submission
from grader.service.settings import Policy, Settings

from servicebench import notebook_bytes, with_settings

TWO_AN_HOUR = Settings(attempts=Policy(capacity=2, refill_seconds=1800.0))


def attempts(bench, login="ada") -> list[int]:
    with bench.factory() as db:
        return [s.attempt for s in db.query(Submission).filter(Submission.notebook == "01_rigid_motion")]


def test_attempts_left_refill_and_refusal_through_the_pages(bench):
    b = with_settings(bench, TWO_AN_HOUR)
    ada = b.sign_in("ada")
    nb = ("01_rigid_motion.ipynb", notebook_bytes())
    assert "Attempts left: <strong>2</strong> of 2" in ada.client.get("/").text
    assert ada.hand_in(nb).status_code == 200
    b.clock.advance(60)
    assert ada.hand_in(nb).status_code == 200
    page = ada.client.get("/").text
    assert "Attempts left: <strong>0</strong> of 2" in page and "the next comes" in page and "(in 29 min)" in page
    refused = ada.hand_in(nb)
    assert refused.status_code == 429 and "no attempt of 01_rigid_motion is left" in refused.text
    assert "(in 29 min)" in refused.text
    assert attempts(b) == [1, 2]
    assert len(list(b.course.uploads.glob("*/*"))) == 2  # the refused file is not kept
    b.clock.advance(29 * 60 + 1)  # the first attempt's half hour is up
    assert "Attempts left: <strong>1</strong> of 2" in ada.client.get("/").text
    assert ada.hand_in(nb).status_code == 200
    assert attempts(b) == [1, 2, 3]
    b.clock.advance(10 * 3600)
    assert "Attempts left: <strong>2</strong> of 2" in ada.client.get("/").text  # never more than the capacity


def test_each_notebook_has_its_own_bucket_and_policy(bench):
    b = with_settings(bench, TWO_AN_HOUR.with_(notebooks={"02_velocity_propagation": Policy(capacity=1)}))
    ada = b.sign_in("ada")
    assert ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes())).status_code == 200
    assert ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes())).status_code == 200
    second = ("02.ipynb", notebook_bytes("02_velocity_propagation"))
    assert ada.hand_in(second).status_code == 200
    assert ada.hand_in(second).status_code == 429


def test_a_grant_adds_attempts_once_the_bucket_is_empty(bench):
    b = with_settings(bench, Settings(attempts=Policy(capacity=1, refill_seconds=3600.0)))
    ada = b.sign_in("ada")
    nb = ("01_rigid_motion.ipynb", notebook_bytes())
    assert ada.hand_in(nb).status_code == 200
    assert ada.hand_in(nb).status_code == 429
    with b.factory() as db, db.begin():
        student_id = db.query(Submission).first().student_id
        db.add(Grant(student_id=student_id, notebook="01_rigid_motion", attempts=1, reason="ill", created_at=b.clock()))
    assert "Attempts left: <strong>1</strong>" in ada.client.get("/").text
    assert ada.hand_in(nb).status_code == 200
    assert ada.hand_in(nb).status_code == 429


def test_a_failed_hand_in_costs_no_attempt(bench):
    b = with_settings(bench, Settings(attempts=Policy(capacity=1)))
    ada = b.sign_in("ada")
    assert ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes())).status_code == 200
    with b.factory() as db, db.begin():
        db.query(Submission).update({"state": "failed"})
    assert ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes())).status_code == 200


def test_a_flood_from_one_student_is_refused_without_slowing_another(bench):
    b = with_settings(bench, Settings(attempts=Policy(capacity=3, refill_seconds=3600.0)))
    ada, ben = b.sign_in("ada"), b.sign_in("ben")
    nb = ("01_rigid_motion.ipynb", notebook_bytes())
    statuses: list[int] = []

    def flood():
        for _ in range(15):
            statuses.append(ada.hand_in(nb).status_code)

    threads = [threading.Thread(target=flood) for _ in range(2)]
    for t in threads:
        t.start()
    bens, slowest = [], 0.0
    for _ in range(3):
        start = time.perf_counter()
        bens.append(ben.hand_in(nb).status_code)
        slowest = max(slowest, time.perf_counter() - start)
    for t in threads:
        t.join(timeout=60)
    assert bens == [200, 200, 200]
    assert statuses.count(200) == 3 and set(statuses) <= {200, 429} and len(statuses) == 30
    with b.factory() as db:
        by = {}
        for s in db.query(Submission):
            by.setdefault(s.student.login, []).append(s.attempt)
    assert sorted(by["ada"]) == [1, 2, 3] and sorted(by["ben"]) == [1, 2, 3]
    assert len(list(b.course.uploads.glob("*/*.ipynb"))) == 6  # a refused file is not kept
    assert slowest < 10.0


@hsettings(max_examples=200, deadline=None)
@given(capacity=st.integers(1, 6), gaps=st.lists(st.floats(0, 5000), max_size=12), later=st.floats(0, 20000))
def test_the_bucket_never_exceeds_its_capacity_and_refills_at_its_rate(capacity, gaps, later):
    policy = Policy(capacity=capacity, refill_seconds=600.0)
    times, now, taken = [], 0.0, []
    for gap in gaps:
        now += gap
        left = attempts_left(policy, times, now)
        assert 0 <= left.left <= capacity
        if left.left:
            times.append(now)
            taken.append(now)
    final = attempts_left(policy, times, now + later)
    assert 0 <= final.left <= capacity
    assert (final.next_at is None) == (final.left == capacity)
    if final.next_at is not None:
        assert final.next_at > now + later - 1e-6
        assert attempts_left(policy, times, final.next_at + 1e-3).left == final.left + 1
    # over any window, no more hand-ins than the capacity plus what the window refilled
    for i, start in enumerate(taken):
        inside = [t for t in taken[i:] if t <= start + 3000]
        assert len(inside) <= capacity + 3000 / 600 + 1


def form_key_of(html: str) -> str:
    import re

    return re.search(r'name="form_key" value="([^"]+)"', html).group(1)


def test_the_same_form_sent_again_hands_nothing_in_again(bench):
    """A reload of the answer page (or Back then Forward) sends the form again: it costs no attempt."""
    ada = bench.sign_in("ada")
    page = ada.client.get("/").text
    key = form_key_of(page)
    send = lambda who, k: who.client.post("/submit", data={"csrf": who.csrf, "form_key": k}, files=[
        ("notebooks", ("01_rigid_motion.ipynb", notebook_bytes(), "application/x-ipynb+json")),
        ("notebooks", ("02.ipynb", notebook_bytes("02_velocity_propagation"), "application/x-ipynb+json"))])
    first = send(ada, key)
    assert first.status_code == 200 and first.text.count("and queued") == 2
    again = send(ada, key)
    assert again.status_code == 200 and again.text.count("already sent, so nothing was handed in again") == 2
    assert "attempt 1" in again.text and "attempt 2" not in again.text
    with bench.factory() as db:
        assert db.query(Submission).count() == 2
    assert "Attempts left: <strong>4</strong>" in ada.client.get("/").text
    fresh = form_key_of(ada.client.get("/").text)  # each drawing of the page has a key of its own
    assert fresh != key and send(ada, fresh).text.count("and queued") == 2
    bob = bench.sign_in("bob")  # another student's key is no key of theirs
    assert send(bob, key).text.count("and queued") == 2
    assert send(bob, "not a key!").text.count("and queued") == 2  # a malformed key is no key
    with bench.factory() as db:
        assert db.query(Submission).count() == 8


def test_a_form_sent_again_after_the_service_stopped_halfway_hands_in_only_what_it_had_not(bench):
    """The service stopped after the first notebook of a form was queued, before the second: the
    browser sends the whole form again, and the second is handed in, the first not again."""
    ada = bench.sign_in("ada")
    key = form_key_of(ada.client.get("/").text)
    one = ("notebooks", ("01_rigid_motion.ipynb", notebook_bytes(), "application/x-ipynb+json"))
    two = ("notebooks", ("02.ipynb", notebook_bytes("02_velocity_propagation"), "application/x-ipynb+json"))
    halfway = ada.client.post("/submit", data={"csrf": ada.csrf, "form_key": key}, files=[one])
    assert halfway.text.count("and queued") == 1
    again = ada.client.post("/submit", data={"csrf": ada.csrf, "form_key": key}, files=[one, two])
    assert again.status_code == 200
    assert again.text.count("already sent, so nothing was handed in again") == 1
    assert again.text.count("and queued") == 1 and "02_velocity_propagation, attempt 1" in again.text
    with bench.factory() as db:
        assert sorted((s.notebook, s.attempt) for s in db.query(Submission)) == [
            ("01_rigid_motion", 1), ("02_velocity_propagation", 1)]
    assert len(list(bench.course.uploads.glob("*/*.ipynb"))) == 2  # the copy sent again is not kept
