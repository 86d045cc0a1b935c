"""Deadlines, late windows and penalties, and grants of time, on the service's clock: what is
taken when, what a late attempt earns in every output of record, and what a grant of time undoes."""

from __future__ import annotations

import csv
import json

import pytest

from grader.service import publish
from grader.service.models import AuditEvent, Grant, Student, Submission
from grader.service.settings import Policy, Settings, SettingsError, parse

from servicebench import notebook_bytes, results_json, with_settings
from test_instructor import sign_in_instructor

NB = "01_rigid_motion"
FILE = (f"{NB}.ipynb", notebook_bytes())
HOUR = 3600.0


def due(bench, *, late_hours: float = 24.0, penalty: float = 0.25, counts: str = "best", in_hours: float = 1.0):
    """``bench`` with 01's deadline ``in_hours`` from its clock's now."""
    policy = Policy(capacity=5, refill_seconds=60.0, counts=counts, deadline=bench.clock() + in_hours * HOUR,
                    late_seconds=late_hours * HOUR, late_penalty=penalty)
    return with_settings(bench, Settings(notebooks={NB: policy}))


def grades_csv(b) -> dict[str, dict]:
    with open(b.course.results / "grades.csv", newline="") as f:
        return {row["student"]: row for row in csv.DictReader(f)}


def test_on_time_late_and_closed(bench):
    b = due(bench)
    ada = b.sign_in("ada")
    assert "Deadline" in ada.client.get("/").text
    assert ada.hand_in(FILE).status_code == 200  # on time
    b.grade_queued(score=2.0)
    assert results_json(b, "ada", NB)["score"] == 2.0
    b.clock.advance(2 * HOUR)  # an hour late
    page = ada.client.get("/").text
    assert "has passed" in page and "loses 25 %" in page
    late = ada.hand_in(FILE)
    assert late.status_code == 200 and "It is late: its score loses 25 %" in late.text
    b.grade_queued(score=4.0)  # 4 less a quarter: 3 earns more than the on-time 2
    shown = results_json(b, "ada", NB)
    assert shown["score"] == 3.0 and shown["late"] == {"seconds": HOUR, "penalty": 0.25, "score_before": 4.0}
    assert float(grades_csv(b)["ada"][NB]) == 3.0
    feedback = (b.course.results / "ada" / "feedback.md").read_text()
    assert "after the deadline" in feedback and "25 % of the score is taken off (4 before, 3 now)" in feedback
    page = ada.client.get("/").text
    assert "3 / 4" in page and "(late: 4 less 25 %)" in page
    from grader.outputs import export  # the exports read the same gradebook

    assert export.main(results_dir=b.course.results, format="csv", out=b.course.folder / "x.csv") == 0
    assert (b.course.folder / "x.csv").read_text().splitlines()[1].startswith(f"ada,{NB},3,4")
    assert export.main(results_dir=b.course.results, format="jsonl", out=b.course.folder / "x.jsonl") == 0
    assert json.loads((b.course.folder / "x.jsonl").read_text().splitlines()[0])["late"]["penalty"] == 0.25
    b.clock.advance(24 * HOUR)  # past the late window
    ada = b.sign_in("ada")  # a day on: signed in again
    closed = ada.hand_in(FILE)
    assert closed.status_code == 403 and f"{NB} is closed" in closed.text and "late window ended" in closed.text, closed.text
    assert "Closed: the deadline was" in ada.client.get("/").text
    with b.factory() as db:
        assert db.query(Submission).count() == 2  # the refused one took no attempt
    assert len(list(b.course.uploads.glob("*/*"))) == 2  # and its file is not kept


def test_a_hand_in_at_the_deadline_is_on_time_and_without_a_window_one_after_is_refused(bench):
    b = due(bench, late_hours=0.0, in_hours=0.0)
    ada = b.sign_in("ada")
    assert ada.hand_in(FILE).status_code == 200  # received at the deadline itself
    b.clock.advance(0.001)
    refused = ada.hand_in(FILE)
    assert refused.status_code == 403 and "late window" not in refused.text


def test_best_counts_what_an_attempt_earns_after_its_penalty(bench):
    b = due(bench, penalty=0.5)
    ada = b.sign_in("ada")
    ada.hand_in(FILE)
    b.grade_queued(score=3.0)
    b.clock.advance(2 * HOUR)
    ada.hand_in(FILE)
    b.grade_queued(score=4.0)  # late: earns 2, less than the on-time 3
    shown = results_json(b, "ada", NB)
    assert shown["score"] == 3.0 and "late" not in shown and shown["attempt"] == "1"


def test_last_counts_the_last_even_when_late(bench):
    b = due(bench, penalty=0.5, counts="last")
    ada = b.sign_in("ada")
    ada.hand_in(FILE)
    b.grade_queued(score=3.0)
    b.clock.advance(2 * HOUR)
    ada.hand_in(FILE)
    b.grade_queued(score=4.0)
    assert results_json(b, "ada", NB)["score"] == 2.0


def test_a_grant_of_time_reopens_and_takes_the_penalty_away_everywhere(bench):
    b = due(bench, late_hours=1.0, penalty=0.25)
    ada = b.sign_in("ada")
    b.clock.advance(1.5 * HOUR)  # half an hour late
    ada.hand_in(FILE)
    b.grade_queued(score=4.0)
    assert results_json(b, "ada", NB)["score"] == 3.0
    b.clock.advance(HOUR)  # closed now
    assert ada.hand_in(FILE).status_code == 403
    prof = sign_in_instructor(b)
    with b.factory() as db:
        sid = db.query(Student).filter_by(login="ada").one().id
    done = prof.client.post("/instructor/grants", data={"csrf": prof.csrf, "student": str(sid), "notebook": NB,
                                                        "attempts": "0", "hours": "3", "reason": "ill"})
    assert done.status_code == 303, done.text
    shown = results_json(b, "ada", NB)  # written again at once: on time under the new deadline
    assert shown["score"] == 4.0 and "late" not in shown
    assert float(grades_csv(b)["ada"][NB]) == 4.0
    assert "after the deadline" not in (b.course.results / "ada" / "feedback.md").read_text()
    assert "(late:" not in ada.client.get("/").text
    assert ada.hand_in(FILE).status_code == 200  # open again, for ada only
    bob = b.sign_in("bob")
    assert bob.hand_in(FILE).status_code == 403
    page = prof.client.get(f"/instructor/students/{sid}").text
    assert "3 h after the deadline" in page and "ill" in page
    assert "<td>3</td>" in prof.client.get("/instructor/grants").text


@pytest.mark.parametrize("form, why", [
    ({"attempts": "0", "hours": "0"}, "1 to"), ({"attempts": "0", "hours": "-3"}, "1 to"),
    ({"attempts": "0", "hours": "1e9"}, "1 to"), ({"attempts": "0", "hours": "99999"}, "1 to"),
    ({"attempts": "x", "hours": "1"}, "1 to"), ({"hours": "2.5"}, "1 to")])
def test_a_grant_that_is_not_a_grant_is_refused_and_nothing_is_granted(bench, form, why):
    b = due(bench)
    b.sign_in("ada")
    prof = sign_in_instructor(b)
    with b.factory() as db:
        sid = db.query(Student).filter_by(login="ada").one().id
    refused = prof.client.post("/instructor/grants", data={"csrf": prof.csrf, "student": str(sid), "notebook": NB,
                                                           **form})
    assert refused.status_code == 400 and why in refused.text
    with b.factory() as db:
        assert db.query(Grant).count() == 0


def test_a_changed_deadline_rewrites_the_results_at_the_next_start(bench):
    b = due(bench, penalty=0.5)
    ada = b.sign_in("ada")
    b.clock.advance(2 * HOUR)
    ada.hand_in(FILE)
    b.grade_queued(score=4.0)
    assert results_json(b, "ada", NB)["score"] == 2.0
    course = b.course
    # the first start under this version writes what is unpublished (nothing) and records the policies
    assert publish.republish_if_policies_changed(b.factory, course.folder, course.secret, course.settings) == 0
    assert publish.republish_if_policies_changed(b.factory, course.folder, course.secret, course.settings) == 0
    later = course.settings.policy(NB)
    moved = Settings(notebooks={NB: Policy(**{**later.__dict__, "deadline": later.deadline + 10 * HOUR})})
    assert publish.republish_if_policies_changed(b.factory, course.folder, course.secret, moved) == 1
    assert results_json(b, "ada", NB)["score"] == 4.0 and "late" not in results_json(b, "ada", NB)
    with b.factory() as db:  # the change is in the audit log, with what it was and is
        (event,) = db.query(AuditEvent).filter_by(action="policy").all()
    change = json.loads(event.detail)[NB]
    assert change["now"]["deadline"] - change["before"]["deadline"] == 10 * HOUR and list(json.loads(event.detail)) == [NB]


@pytest.mark.parametrize("text, why", [
    ("deadline = 2027-02-01T12:00:00", "say the time zone"),
    ('deadline = "2027-02-01"', "expected a date and time"),
    ("deadline = 2027-02-01", "expected a date and time"),
    ("late_hours = -1", "0 or more"),
    ("late_penalty = 1.5", "from 0 to 1"),
    ('late_penalty = "20%"', "expected a number"),
    ("late_penalty = true", "expected a number"),
])
def test_a_deadline_setting_that_cannot_be_used_is_named(text, why):
    import tomllib

    with pytest.raises(SettingsError, match=why) as raised:
        parse(tomllib.loads(f"[attempts.{NB}]\n{text}\n"))
    assert f"attempts.{NB}.{text.split(' =')[0]}" in str(raised.value)


def test_a_deadline_in_the_settings_is_the_moment_it_says():
    import tomllib

    s = parse(tomllib.loads("[attempts]\ndeadline = 2027-02-01T23:59:00+01:00\nlate_hours = 2\nlate_penalty = 0.1\n"))
    p = s.policy("06_singularities")  # the course-wide deadline reaches every notebook
    assert p.deadline == 1801522740.0  # date -u -d 2027-02-01T22:59:00Z +%s and p.late_seconds == 7200.0 and p.late_penalty == 0.1
    assert json.dumps(p.deadline)  # a float, the same on every database


@pytest.mark.parametrize("text, why", [("[hub]\nroster_only = 1\n", "expected true or false"),
                                       ("[hub]\nroster = true\n", "hub.roster: not a setting"),
                                       ("hub = 3\n", "hub: expected a table")])
def test_the_hub_setting_is_checked_as_every_other(text, why):
    import tomllib

    with pytest.raises(SettingsError, match=why):
        parse(tomllib.loads(text))
    assert parse(tomllib.loads("[hub]\nroster_only = true\n")).hub_roster_only is True
