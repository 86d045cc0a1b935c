"""The service under a path of its own (``/services/jgrade``, as a JupyterHub service is served):
every route, link, form, redirect and cookie is under it, for a student and for an instructor."""

from __future__ import annotations

import re

import pytest
from starlette.testclient import TestClient

from grader.service import command
from grader.service.app import create_app

from servicebench import Bench, csrf_of, notebook_bytes

PREFIX = "/services/jgrade"


@pytest.fixture()
def served(bench) -> Bench:
    return Bench(bench.course, bench.factory, bench.clock,
                 create_app(bench.course, bench.factory, clock=bench.clock, prefix=PREFIX + "/"))


def links(html: str) -> list[str]:
    return re.findall(r'(?:href|action)="([^"]+)"', html)


def all_under_prefix(html: str) -> None:
    found = links(html)
    assert found, html
    outside = [u for u in found if not u.startswith(PREFIX + "/")]
    assert not outside, outside


def test_a_student_signs_in_hands_in_and_reads_feedback_under_the_prefix(served):
    token = served.add_students("ada")["ada"]
    client = TestClient(served.app, base_url="http://testserver", follow_redirects=False)
    assert client.get(f"/signin/{token}").status_code == 404  # nothing is served outside the prefix
    page = client.get(f"{PREFIX}/signin/{token}")
    assert page.status_code == 200
    all_under_prefix(page.text)
    done = client.post(f"{PREFIX}/signin", data={"token": token})
    assert done.status_code == 303 and done.headers["location"] == PREFIX + "/"
    assert f"Path={PREFIX}/" in done.headers["set-cookie"]
    home = client.get(PREFIX + "/")
    assert home.status_code == 200 and "ada" in home.text
    all_under_prefix(home.text)
    handed = client.post(f"{PREFIX}/submit", data={"csrf": csrf_of(home.text)},
                         files=[("notebooks", ("01_rigid_motion.ipynb", notebook_bytes(), "application/x-ipynb+json"))])
    assert handed.status_code == 200, handed.text
    all_under_prefix(handed.text)
    served.grade_queued()
    attempt = next(u for u in links(handed.text) if "/attempts/" in u)
    shown = client.get(attempt)
    assert shown.status_code == 200 and "feedback" in shown.text
    all_under_prefix(shown.text)
    assert client.get(attempt + "/feedback").status_code == 200
    out = client.post(f"{PREFIX}/signout", data={"csrf": csrf_of(home.text)})
    assert out.status_code == 303 and out.headers["location"] == PREFIX + "/"


def test_an_instructor_is_sent_and_kept_under_the_prefix(served):
    import io

    out = io.StringIO()
    assert command.add_instructor(course=served.course.folder, login="prof", name="Prof",
                                  base_url="http://testserver" + PREFIX, stream=out, now=served.clock()) == 0
    link = re.search(r"http://\S+", out.getvalue()).group(0)
    assert link.startswith(f"http://testserver{PREFIX}/instructor/signin/")
    client = TestClient(served.app, base_url="http://testserver", follow_redirects=False)
    token = link.rsplit("/", 1)[1]
    done = client.post(f"{PREFIX}/instructor/signin", data={"token": token})
    assert done.status_code == 303 and done.headers["location"] == f"{PREFIX}/instructor/"
    page = client.get(f"{PREFIX}/instructor/")
    assert page.status_code == 200
    all_under_prefix(page.text)


@pytest.mark.parametrize("bad", ["services/jgrade", "/a b", "/x?y", '/x"'])
def test_a_prefix_that_is_not_a_plain_path_is_refused(bench, bad):
    with pytest.raises(ValueError, match="plain path"):
        create_app(bench.course, bench.factory, prefix=bad)
