"""Every route, as its owner, as another student and as nobody; CSRF on every POST; what never leaves."""

from __future__ import annotations

import pytest
from starlette.testclient import TestClient

from grader.service import auth
from grader.service.models import SignInLink, Submission, WebSession

from servicebench import csrf_of, notebook_bytes


@pytest.fixture()
def graded(bench):
    """ada's attempt, graded; ben signed in beside her."""
    ada = bench.sign_in("ada")
    assert ada.hand_in(("01_rigid_motion.ipynb", notebook_bytes())).status_code == 200
    assert bench.grade_queued(score=3.0) == ["graded"]
    ben = bench.sign_in("ben")
    with bench.factory() as db:
        (sub,) = db.query(Submission).all()
    return ada, ben, sub.id


def test_the_owner_sees_the_attempt_and_its_feedback(graded):
    ada, _, sid = graded
    home = ada.client.get("/")
    assert home.status_code == 200 and f"/attempts/{sid}" in home.text and "3 / 4" in home.text
    page = ada.client.get(f"/attempts/{sid}")
    assert page.status_code == 200 and "Graded" in page.text
    feedback = ada.client.get(f"/attempts/{sid}/feedback")
    assert feedback.status_code == 200 and "Feedback for" in feedback.text and "entry (0, 1)" in feedback.text


@pytest.mark.parametrize("path", ["/attempts/{sid}", "/attempts/{sid}/feedback"])
def test_another_student_finds_nothing_not_even_that_it_exists(graded, path):
    _, ben, sid = graded
    theirs = ben.client.get(path.format(sid=sid))
    missing = ben.client.get(path.format(sid=sid + 1000))
    assert theirs.status_code == missing.status_code == 404
    assert theirs.text == missing.text  # the same page: nothing tells an attempt of ada's from none
    assert "ada" not in theirs.text.replace("ben", "") and "3 / 4" not in theirs.text


def test_another_students_page_shows_only_their_own(graded):
    _, ben, sid = graded
    home = ben.client.get("/")
    assert home.status_code == 200 and f"/attempts/{sid}" not in home.text and "Ada" not in home.text
    assert "Nothing handed in yet" in home.text


@pytest.mark.parametrize("method,path", [("GET", "/attempts/{sid}"), ("GET", "/attempts/{sid}/feedback"),
                                         ("POST", "/submit"), ("POST", "/signout")])
def test_nobody_gets_nothing(bench, graded, method, path):
    nobody = bench.client()
    response = nobody.request(method, path.format(sid=graded[2]), data={"csrf": graded[0].csrf})
    assert response.status_code == 401
    assert "Sign in" in response.text and "3 / 4" not in response.text and "ada" not in response.text


def test_nobody_sees_the_sign_in_help_only(bench, graded):
    home = bench.client().get("/")
    assert home.status_code == 200 and "not signed in" in home.text and "/attempts/" not in home.text


def test_a_forged_or_expired_cookie_is_nobody(bench, graded):
    ada = graded[0]
    forged = bench.client()
    forged.cookies.set(auth.COOKIE, "x" * 43)
    assert forged.get(f"/attempts/{graded[2]}").status_code == 401
    bench.clock.advance(bench.course.settings.session_seconds + 1)
    assert ada.client.get(f"/attempts/{graded[2]}").status_code == 401


@pytest.mark.parametrize("csrf", [None, "", "wrong", "ben"])
def test_a_post_without_the_sessions_csrf_token_is_refused(bench, graded, csrf):
    ada, ben, _ = graded
    token = {None: None, "": "", "wrong": "x" * 43, "ben": ben.csrf}[csrf]
    data = {} if token is None else {"csrf": token}
    hand_in = ada.client.post("/submit", data=data,
                              files=[("notebooks", ("01_rigid_motion.ipynb", notebook_bytes(), "application/json"))])
    assert hand_in.status_code == 403 and "security token" in hand_in.text
    sign_out = ada.client.post("/signout", data=data)
    assert sign_out.status_code == 403
    with bench.factory() as db:
        assert db.query(Submission).count() == 1  # nothing was handed in
    assert ada.client.get("/").status_code == 200 and "Sign out" in ada.client.get("/").text  # still signed in


def test_sign_out_ends_the_session_for_good(bench, graded):
    ada = graded[0]
    cookie = ada.client.cookies.get(auth.COOKIE)
    out = ada.client.post("/signout", data={"csrf": ada.csrf})
    assert out.status_code == 303
    again = bench.client()
    again.cookies.set(auth.COOKIE, cookie)
    assert again.get(f"/attempts/{graded[2]}").status_code == 401


def test_the_cookie_is_httponly_and_samesite_lax_and_tokens_are_stored_hashed(bench):
    token = bench.add_students("cleo")["cleo"]
    client = bench.client()
    done = client.post("/signin", data={"token": token})
    header = done.headers["set-cookie"].lower()
    assert "httponly" in header and "samesite=lax" in header and "path=/" in header
    cookie = client.cookies.get(auth.COOKIE)
    with bench.factory() as db:
        links = [link.token_hash for link in db.query(SignInLink).all()]
        sessions = [s.token_hash for s in db.query(WebSession).all()]
    assert auth.digest(token) in links and token not in links
    assert auth.digest(cookie) in sessions and cookie not in sessions
    database = (bench.course.folder / "service.sqlite").read_bytes()
    assert token.encode() not in database and cookie.encode() not in database


def test_a_sign_in_link_expires_and_an_unknown_one_never_works(bench):
    token = bench.add_students("dev")["dev"]
    assert bench.client().get("/signin/" + "y" * 43).status_code == 404
    assert bench.client().post("/signin", data={"token": "y" * 43}).status_code == 404
    bench.clock.advance(bench.course.settings.link_seconds + 1)
    assert bench.client().get(f"/signin/{token}").status_code == 404
    assert bench.client().post("/signin", data={"token": token}).status_code == 404


def test_the_sign_in_page_does_not_sign_in_by_itself(bench):
    """A mail scanner that opens the link gets a page with a button, not a session."""
    token = bench.add_students("eve")["eve"]
    client = bench.client()
    page = client.get(f"/signin/{token}")
    assert page.status_code == 200 and "set-cookie" not in page.headers
    assert client.get("/").text.count("Sign out") == 0


def test_every_page_forbids_scripts_framing_and_referrers(bench, graded):
    ada, _, sid = graded
    for path in ["/", f"/attempts/{sid}", f"/attempts/{sid}/feedback"]:
        headers = ada.client.get(path).headers
        assert "default-src 'none'" in headers["content-security-policy"]
        assert headers["referrer-policy"] == "no-referrer" and headers["cache-control"] == "no-store"


def test_the_secret_the_files_and_the_reference_are_not_served(bench, graded):
    ada, _, sid = graded
    secret = bench.course.secret.decode()
    for path in ["/secret.key", "/course.toml", "/service.sqlite", "/results/grades.csv", "/uploads/",
                 "/reference/jacobians.py", "/../secret.key", "/attempts/../secret.key"]:
        assert ada.client.get(path).status_code in (404, 405), path
    for path in ["/", f"/attempts/{sid}", f"/attempts/{sid}/feedback"]:
        text = ada.client.get(path).text
        assert secret not in text and "seed-" not in text


def test_a_student_name_with_markup_is_shown_as_text(bench):
    roster = bench.course.folder / "roster.csv"
    roster.write_text('login,name\nmal,"<script>alert(1)</script>"\n')
    import io

    from grader.service import command

    out = io.StringIO()
    assert command.import_students(course=bench.course.folder, roster=roster, base_url="http://testserver",
                                   stream=out, now=bench.clock()) == 0
    token = out.getvalue().splitlines()[1].rsplit("/", 1)[1]
    client = bench.client()
    page = client.get(f"/signin/{token}")
    assert "<script>" not in page.text and "&lt;script&gt;" in page.text
    client.post("/signin", data={"token": token})
    home = client.get("/")
    assert "<script>" not in home.text and csrf_of(home.text)


def test_the_cookie_is_secure_over_https(bench):
    token = bench.add_students("fay")["fay"]
    client = TestClient(bench.app, base_url="https://testserver", follow_redirects=False)
    assert "secure" in client.post("/signin", data={"token": token}).headers["set-cookie"].lower()
    plain = bench.client().post("/signin", data={"token": token}).headers["set-cookie"].lower()
    assert "secure" not in plain  # on loopback without TLS (a browser would drop a Secure cookie there)


#: Every route, and the test above that reads it as nobody and as another student: a new route
#: fails here until its access is tested.
COVERED = {
    ("/", "GET"): "test_another_students_page_shows_only_their_own, test_nobody_sees_the_sign_in_help_only",
    ("/signin/{token}", "GET"): "test_a_sign_in_link_expires_and_an_unknown_one_never_works (the link is the identity)",
    ("/signin", "POST"): "test_a_sign_in_link_expires_and_an_unknown_one_never_works",
    ("/signout", "POST"): "test_nobody_gets_nothing, test_a_post_without_the_sessions_csrf_token_is_refused",
    ("/submit", "POST"): "test_nobody_gets_nothing, test_a_post_without_the_sessions_csrf_token_is_refused",
    ("/attempts/{id:int}", "GET"): "test_another_student_finds_nothing_not_even_that_it_exists, "
                                   "test_nobody_gets_nothing",
    ("/attempts/{id:int}/feedback", "GET"): "test_another_student_finds_nothing_not_even_that_it_exists, "
                                            "test_nobody_gets_nothing",
    # the instructor's, in test_instructor.py: test_every_instructor_page_opens_for_an_instructor and
    # test_a_student_and_nobody_get_what_a_missing_page_gets (its ``routes``), or as named
    ("/instructor/signin/{token}", "GET"): "test_a_students_link_does_not_sign_in_as_an_instructor",
    ("/instructor/signin", "POST"): "test_a_students_link_does_not_sign_in_as_an_instructor",
    **{(path, method): "test_instructor.routes" for method, path in [
        ("GET", "/instructor/"), ("GET", "/instructor/students/{id:int}"),
        ("GET", "/instructor/attempts/{id:int}/feedback"), ("GET", "/instructor/grants"),
        ("POST", "/instructor/grants"), ("POST", "/instructor/regrade"), ("GET", "/instructor/audit"),
        ("GET", "/instructor/export/{format}")]},
}


def test_every_route_has_its_access_tested(bench):
    routes = {(route.path, method) for route in bench.app.routes for method in route.methods if method != "HEAD"}
    assert routes == set(COVERED)
