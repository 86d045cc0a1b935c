"""The instructor's pages: every route as an instructor, as a student and as nobody; grants, regrades,
exports and the audit log, graded by the bench's stand-in grader (no kernel)."""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import pytest
from starlette.routing import Match

from grader import cli
from grader.outputs.gradebook import latest_results
from grader.service import auth, command, instructor
from grader.service.models import AuditEvent, Grant, Instructor, SignInLink, Student, Submission
from grader.service.settings import Policy, Settings

from servicebench import csrf_of, notebook_bytes, results_json, with_settings

NB = ("01_rigid_motion.ipynb", notebook_bytes())


def add_instructor(bench, login="prof", name="Prof") -> str:
    """``jgrade serve instructors add``'s link's token."""
    out = io.StringIO()
    assert command.add_instructor(course=bench.course.folder, login=login, name=name, base_url="http://testserver",
                                  stream=out, now=bench.clock()) == 0
    link = out.getvalue().strip()
    assert link.startswith("http://testserver/instructor/signin/")
    return link.rsplit("/", 1)[1]


class Signed:
    def __init__(self, client, csrf):
        self.client, self.csrf = client, csrf


def sign_in_instructor(bench, login="prof") -> Signed:
    token = add_instructor(bench, login)
    client = bench.client()
    assert client.get(f"/instructor/signin/{token}").status_code == 200
    done = client.post("/instructor/signin", data={"token": token})
    assert done.status_code == 303 and done.headers["location"] == "/instructor/"
    return Signed(client, csrf_of(client.get("/instructor/").text))


def ids(bench) -> dict[str, int]:
    with bench.factory() as db:
        return {s.login: s.id for s in db.query(Student)}


@pytest.fixture()
def course(bench):
    """One capacity-1 attempt a student: ada and ben handed in 01, graded 3 / 4; prof signed in."""
    b = with_settings(bench, Settings(attempts=Policy(capacity=1, refill_seconds=86400.0)))
    ada, ben = b.sign_in("ada"), b.sign_in("ben")
    assert ada.hand_in(NB).status_code == 200 and ben.hand_in(NB).status_code == 200
    assert b.grade_queued(score=3.0) == ["graded", "graded"]
    prof = sign_in_instructor(b)
    with b.factory() as db:
        sid = db.query(Submission).filter(Submission.student_id == ids(b)["ada"]).one().id
    return b, ada, ben, prof, sid


def routes(b, sid: int, csrf: str) -> list[tuple[str, str, dict]]:
    """Every instructor page but the sign-in ones: (method, path, form)."""
    student = ids(b)["ada"]
    return [("GET", "/instructor/", {}), ("GET", f"/instructor/students/{student}", {}),
            ("GET", f"/instructor/attempts/{sid}/feedback", {}), ("GET", "/instructor/grants", {}),
            ("POST", "/instructor/grants", {"csrf": csrf, "student": str(student), "notebook": "01_rigid_motion",
                                            "attempts": "1", "reason": ""}),
            ("POST", "/instructor/regrade", {"csrf": csrf, "student": str(student), "notebook": "01_rigid_motion"}),
            ("GET", "/instructor/audit", {}), ("GET", "/instructor/export/canvas", {})]


def test_every_instructor_route_is_in_the_access_tests(course):
    """A new instructor route fails here until ``routes`` (so the access tests below) has it."""
    b, _, _, prof, sid = course
    served = {(r.path, m) for r in b.app.routes for m in r.methods
              if m != "HEAD" and r.path.startswith("/instructor/") and not r.path.startswith("/instructor/signin")}
    tested = set()
    for method, path, _ in routes(b, sid, prof.csrf):
        scope = {"type": "http", "path": path, "method": method}
        (route,) = [r for r in b.app.routes if r.matches(scope)[0] == Match.FULL]
        tested.add((route.path, method))
    assert tested == served


def test_every_instructor_page_opens_for_an_instructor(course):
    b, _, _, prof, sid = course
    for method, path, form in routes(b, sid, prof.csrf):
        response = prof.client.request(method, path, data=form or None)
        assert response.status_code in (200, 303), (method, path, response.text[:300])
        assert "default-src 'none'" in response.headers["content-security-policy"], path
        assert response.headers["cache-control"] == "no-store" and response.headers["x-frame-options"] == "DENY"
        if response.headers.get("content-type", "").startswith("text/html"):
            assert "<script" not in response.text


@pytest.mark.parametrize("who", ["student", "nobody"])
def test_a_student_and_nobody_get_what_a_missing_page_gets(course, who):
    """404, exactly as for a page that does not exist: nothing tells the instructor's pages from none."""
    b, ada, _, prof, sid = course
    client = ada.client if who == "student" else b.client()
    missing = client.get("/instructor/no-such-page")
    assert missing.status_code == 404
    with b.factory() as db:
        before = (db.query(Grant).count(), [s.state for s in db.query(Submission)])
    for method, path, form in routes(b, sid, ada.csrf if who == "student" else prof.csrf):
        response = client.request(method, path, data=form or None)
        assert (response.status_code, response.text) == (404, missing.text), (who, method, path)
        assert "3 / 4" not in response.text and "ben" not in response.text
    with b.factory() as db:
        assert (db.query(Grant).count(), [s.state for s in db.query(Submission)]) == before  # nothing done


def test_a_students_link_does_not_sign_in_as_an_instructor(course):
    b = course[0]
    token = b.add_students("cleo")["cleo"]
    client = b.client()
    assert client.get(f"/instructor/signin/{token}").status_code == 404
    assert client.post("/instructor/signin", data={"token": token}).status_code == 404
    assert "set-cookie" not in client.post("/instructor/signin", data={"token": token}).headers
    assert client.post("/instructor/signin", data={"token": "y" * 43}).status_code == 404
    b.clock.advance(b.course.settings.link_seconds + 1)  # an instructor's link expires as a student's does
    token = add_instructor(b, "ta")
    b.clock.advance(b.course.settings.link_seconds + 1)
    assert b.client().post("/instructor/signin", data={"token": token}).status_code == 404


def test_an_instructors_link_is_stored_hashed_and_a_students_login_is_refused(bench, capsys):
    token = add_instructor(bench, "prof")
    with bench.factory() as db:
        (link,) = db.query(SignInLink).all()
        assert link.token_hash == auth.digest(token) and db.query(Instructor).count() == 1
    assert token.encode() not in (bench.course.folder / "service.sqlite").read_bytes()
    bench.add_students("ada")
    out = io.StringIO()
    assert command.add_instructor(course=bench.course.folder, login="ada", stream=out, now=bench.clock()) == 2
    assert "is a student of this course" in capsys.readouterr().err and out.getvalue() == ""
    assert command.add_instructor(course=bench.course.folder, login="../x", stream=out, now=bench.clock()) == 2
    with bench.factory() as db:
        assert db.query(Instructor).count() == 1


def test_the_command_line_translates_instructors_add(monkeypatch):
    seen = {}
    monkeypatch.setattr(command, "add_instructor", lambda **kw: seen.update(kw) or 9)
    assert cli.main(["serve", "instructors", "add", "prof", "--course", "c", "--base-url", "https://x"]) == 9
    assert seen == {"course": Path("c"), "login": "prof", "name": "", "base_url": "https://x", "database": None}


def test_an_instructor_cannot_hand_in_nor_be_given_a_students_link(bench, capsys):
    """An instructor's hand-in would be graded as a student's and counted in the class; a roster
    row with an instructor's login would give a link to the instructor's pages."""
    prof = sign_in_instructor(bench)
    refused = prof.client.post("/submit", data={"csrf": prof.csrf},
                               files=[("notebooks", (NB[0], NB[1], "application/x-ipynb+json"))])
    assert refused.status_code == 403 and "Instructors do not hand in" in refused.text
    with bench.factory() as db:
        assert db.query(Submission).count() == 0
    roster = bench.course.folder / "roster.csv"
    roster.write_text("login,name\nada,Ada\nprof,Prof\n")
    out = io.StringIO()
    assert command.import_students(course=bench.course.folder, roster=roster, stream=out, now=bench.clock()) == 2
    assert "'prof' sign(s) in as an instructor" in capsys.readouterr().err and out.getvalue() == ""
    assert set(ids(bench)) == {"prof"}  # no one was added


def test_every_instructor_post_needs_the_sessions_csrf_token(course):
    b, ada, _, prof, _ = course
    student = str(ids(b)["ada"])
    for token in [None, "", "x" * 43, ada.csrf]:  # none, empty, wrong, a student's session's
        for path, form in [("/instructor/grants", {"student": student, "notebook": "01_rigid_motion",
                                                   "attempts": "1"}),
                           ("/instructor/regrade", {"student": student})]:
            data = form if token is None else {**form, "csrf": token}
            response = prof.client.post(path, data=data)
            assert response.status_code == 403 and "security token" in response.text, (path, token)
    with b.factory() as db:
        assert db.query(Grant).count() == 0 and {s.state for s in db.query(Submission)} == {"graded"}


def test_the_class_page_is_the_class_report_kept_current(course):
    b, ada, ben, prof, _ = course
    page = prof.client.get("/instructor/").text
    ranking = page[page.index('id="students"'):page.index('id="tasks"')]
    assert ranking.index(">ada<") < ranking.index(">ben<")  # equal totals: by login
    assert "3 · 1 att." in ranking and "prof" not in ranking  # an instructor is no student
    assert "0 (0 %)" in page and "15 %" in page  # skew: no full marks, 3 of 20 cases
    assert ada.hand_in(NB).status_code == 429  # ada's one attempt is used
    cleo = b.sign_in("cleo")  # a third student, graded 4 / 4 later: the page follows at once
    assert cleo.hand_in(NB).status_code == 200
    assert "1 hand-in(s) queued or being graded" in prof.client.get("/instructor/").text
    b.grade_queued(score=4.0)
    page = prof.client.get("/instructor/").text
    ranking = page[page.index('id="students"'):page.index('id="tasks"')]
    assert ranking.index(">ada<") < ranking.index(">ben<") < ranking.index(">cleo<")  # lowest first
    assert "1 (33 %)" in page


def test_a_grant_raises_the_students_attempts_left_at_once_and_is_shown_and_audited(course):
    b, ada, _, prof, _ = course
    assert "Attempts left: <strong>0</strong>" in ada.client.get("/").text
    student = ids(b)["ada"]
    done = prof.client.post("/instructor/grants", data={"csrf": prof.csrf, "student": str(student),
                                                         "notebook": "01_rigid_motion", "attempts": "2",
                                                         "reason": "ill <b>all</b> week"})
    assert done.status_code == 303 and done.headers["location"] == f"/instructor/students/{student}"
    assert "Attempts left: <strong>2</strong>" in ada.client.get("/").text
    theirs = prof.client.get(done.headers["location"]).text
    assert "Attempts left: <strong>2</strong> (0 of the 1 the bucket holds, 2 granted)" in theirs
    grants = prof.client.get("/instructor/grants").text
    assert "ill &lt;b&gt;all&lt;/b&gt; week" in grants and "<b>all" not in grants
    assert re.search(r"<td>ada</a></td><td>01_rigid_motion</td><td>2</td>.*<td>prof</td>", grants.replace(
        f'<a href="/instructor/students/{student}">', "<td>").replace("<td><td>", "<td>"))
    assert ada.hand_in(NB).status_code == 200 and ada.hand_in(NB).status_code == 200
    assert ada.hand_in(NB).status_code == 429
    with b.factory() as db:
        (event,) = db.query(AuditEvent).filter(AuditEvent.action == "grant").all()
        assert event.actor == "prof" and event.student_id == student
        assert json.loads(event.detail)["attempts"] == 2


def test_a_grant_that_is_not_one_is_refused(course):
    b, _, _, prof, _ = course
    for form in [{"attempts": "0"}, {"attempts": "21"}, {"attempts": "x"}, {"notebook": "07_x"}, {"student": "999"},
                 {"student": "-1"}, {"student": str(ids(b)["prof"])}]:
        data = {"csrf": prof.csrf, "student": str(ids(b)["ada"]), "notebook": "01_rigid_motion", "attempts": "1",
                **form}
        assert prof.client.post("/instructor/grants", data=data).status_code == 400, form
    with b.factory() as db:
        assert db.query(Grant).count() == 0


def test_a_regrade_of_one_notebook_queues_it_again_and_changes_only_its_score(course):
    b, ada, ben, prof, sid = course
    student = ids(b)["ada"]
    done = prof.client.post("/instructor/regrade", data={"csrf": prof.csrf, "student": str(student),
                                                          "notebook": "01_rigid_motion"})
    assert done.status_code == 303 and done.headers["location"] == f"/instructor/students/{student}"
    assert "queued (1 in line)" in prof.client.get(done.headers["location"]).text
    with b.factory() as db:
        states = {s.student.login: s.state for s in db.query(Submission)}
    assert states == {"ada": "queued", "ben": "graded"}
    assert ada.hand_in(NB).status_code == 429  # a regrade is no new attempt
    assert b.grade_queued(score=4.0) == ["graded"]
    assert results_json(b, "ada", "01_rigid_motion")["score"] == 4.0
    assert results_json(b, "ben", "01_rigid_motion")["score"] == 3.0
    assert results_json(b, "ada", "01_rigid_motion")["attempt"] == "1"  # the same attempt's cases
    assert "4 / 4" in ada.client.get(f"/attempts/{sid}").text
    page = prof.client.get("/instructor/").text
    assert ">4 · 1 att.<" in page.replace("<td>", ">").replace("</td>", "<")
    with b.factory() as db:
        (event,) = db.query(AuditEvent).filter(AuditEvent.action == "regrade").all()
        assert event.actor == "prof" and json.loads(event.detail)["submissions"] == [sid]


def test_a_regrade_of_everything_changes_every_counted_score(course):
    b, _, _, prof, _ = course
    done = prof.client.post("/instructor/regrade", data={"csrf": prof.csrf})
    assert done.status_code == 303 and done.headers["location"] == "/instructor/"
    assert "2 hand-in(s) queued or being graded" in prof.client.get("/instructor/").text
    assert b.grade_queued(score=4.0) == ["graded", "graded"]
    scores = {r.student: r.score for r in latest_results(b.course.results)}
    assert scores == {"ada": 4.0, "ben": 4.0}
    again = prof.client.post("/instructor/regrade", data={"csrf": prof.csrf, "notebook": "01_rigid_motion"})
    assert again.status_code == 400  # a notebook without a student is not "everything"
    for student in ["999", str(ids(b)["prof"]), "x"]:
        assert prof.client.post("/instructor/regrade", data={"csrf": prof.csrf, "student": student}).status_code == 400
    with b.factory() as db:
        assert db.query(AuditEvent).filter(AuditEvent.action == "regrade").count() == 1


def test_the_exports_download_and_parse(course):
    b, _, _, prof, _ = course
    canvas = prof.client.get("/instructor/export/canvas")
    assert canvas.status_code == 200 and canvas.headers["content-type"].startswith("text/csv")
    assert canvas.headers["content-disposition"] == 'attachment; filename="export-canvas.csv"'
    rows = list(csv.reader(io.StringIO(canvas.text)))
    assert rows[0][:5] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
    assert rows[1][0].strip() == "Points Possible" and [r[3] for r in rows[2:]] == ["ada", "ben"]
    assert [r[5] for r in rows[2:]] == ["3", "3"]
    flat = list(csv.DictReader(io.StringIO(prof.client.get("/instructor/export/csv").text)))
    assert [(r["student"], r["notebook"], r["score"]) for r in flat] == [("ada", "01_rigid_motion", "3"),
                                                                         ("ben", "01_rigid_motion", "3")]
    lines = prof.client.get("/instructor/export/jsonl").text.splitlines()
    assert [json.loads(line)["student"] for line in lines] == ["ada", "ben"]
    assert prof.client.get("/instructor/export/xlsx").status_code == 404


def test_the_exports_and_the_class_page_work_before_anything_is_graded(bench):
    prof = sign_in_instructor(bench)
    assert "No students yet" in prof.client.get("/instructor/").text
    assert prof.client.get("/instructor/export/csv").text == "student,notebook,score,max_score,error\n"


def test_the_audit_log_shows_each_action_with_its_actor_newest_first_and_paged(course):
    b, _, _, prof, _ = course
    student = str(ids(b)["ada"])
    b.clock.advance(60)
    prof.client.post("/instructor/grants", data={"csrf": prof.csrf, "student": student,
                                                 "notebook": "01_rigid_motion", "attempts": "1"})
    b.clock.advance(60)
    prof.client.post("/instructor/regrade", data={"csrf": prof.csrf, "student": student})
    page = prof.client.get("/instructor/audit").text
    rows = re.findall(r"<tr><td>[^<]*</td><td>([^<]*)(?: <span[^>]*>\(instructor\)</span>)?</td><td>([^<]*)</td>", page)
    assert rows[:2] == [("prof", "regrade"), ("prof", "grant")]  # newest first
    assert 'prof <span class="muted">(instructor)</span>' in page and "ada <span" not in page
    for actor, action in [("prof", "sign_in"), ("ada", "sign_in"), ("ada", "hand_in"), ("service", "grade_graded"),
                          ("instructor", "student_added"), ("instructor", "instructor_added")]:
        assert (actor, action) in rows, (actor, action)
    with b.factory() as db, db.begin():
        for k in range(2 * instructor.AUDIT_PAGE):
            db.add(AuditEvent(at=b.clock() + 1 + k, actor="service", action="requeue", detail=f'{{"n": {k}}}'))
    first = prof.client.get("/instructor/audit").text
    assert "page 1 of 3" in first and '{&#34;n&#34;: 99}' in first and '{&#34;n&#34;: 49}' not in first
    assert 'href="/instructor/audit?page=2"' in first
    second = prof.client.get("/instructor/audit?page=2").text
    assert '{&#34;n&#34;: 49}' in second and '{&#34;n&#34;: 99}' not in second
    assert "page 1 of 3" in prof.client.get("/instructor/audit?page=-4").text


def test_any_students_attempts_and_feedback_are_the_instructors_to_read(course):
    b, _, ben, prof, sid = course
    page = prof.client.get(f"/instructor/students/{ids(b)['ada']}").text
    assert f'href="/instructor/attempts/{sid}/feedback"' in page and "3 / 4" in page
    feedback = prof.client.get(f"/instructor/attempts/{sid}/feedback")
    assert feedback.status_code == 200 and "Feedback for" in feedback.text and "entry (0, 1)" in feedback.text
    assert prof.client.get(f"/instructor/attempts/{sid + 1000}/feedback").status_code == 404
    assert prof.client.get("/instructor/students/999").status_code == 404
    prof_id = ids(b)["prof"]
    assert prof.client.get(f"/instructor/students/{prof_id}").status_code == 404  # an instructor is no student
    assert ben.client.get(f"/attempts/{sid}").status_code == 404  # a student's own pages are as they were


def test_a_student_name_with_markup_is_text_on_the_instructors_pages(course):
    b, _, _, prof, _ = course
    roster = b.course.folder / "roster.csv"
    roster.write_text('login,name\nmal,"<script>alert(1)</script>"\n')
    assert command.import_students(course=b.course.folder, roster=roster, stream=io.StringIO(), now=b.clock()) == 0
    page = prof.client.get(f"/instructor/students/{ids(b)['mal']}").text
    assert "<script>" not in page and "&lt;script&gt;" in page
