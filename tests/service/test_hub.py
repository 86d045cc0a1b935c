"""``jgrade serve --hub`` under a real JupyterHub: the Hub (the ``jupyterhub`` package), its own proxy
(npm's ``configurable-http-proxy``, pinned in ``tools/hub-proxy/``, installed by
``tools/install-hub-proxy.sh``) and its ``DummyAuthenticator``, with jgrade registered as a
Hub-managed service (``c.JupyterHub.services``: the Hub starts ``jgrade serve --hub``). A test
browser (httpx) signs in to the Hub with its login form, opens ``/services/jgrade/``, follows the
OAuth redirects and lands signed in on our page, with no token of ours anywhere; it hands in a
notebook through our form and sees it queued, then graded by the service's real grading worker.

Everything is on loopback, on free ports, in a temporary folder; the Hub and all it started (the
proxy, the service, its workers) are stopped at the end of the module, however it ends. The tests
that need the Hub are skipped, saying why, where the proxy is not installed; the last ones test
the Hub sign-in's own answers in this process (no Hub needed: a Hub that does not answer is a
closed port, not a mock).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import textwrap
from contextlib import closing
from pathlib import Path
from urllib.parse import parse_qs, urlencode, urlparse, urlunparse

import httpx
import psutil
import pytest

from grader.service import command

from servicebench import free_port, wait_for

REPO = Path(__file__).resolve().parents[2]
PROXY = REPO / ".venv" / "hub-proxy" / "node_modules" / ".bin" / "configurable-http-proxy"
PASSWORD = "a-password-for-the-dummy-authenticator"
PREFIX = "/services/jgrade"
NOTEBOOK = "01_rigid_motion"  # the quickest to grade
#: The Hub users given access to the service (the Hub's group ``course``); ``eve`` is not one of them.
COURSE_GROUP = ("ada", "bea", "prof", "grades.csv")
#: Seconds the Hub and the service have to start, and to stop.
START_SECONDS = 60
STOP_SECONDS = 15



class Hub:
    """A real JupyterHub on loopback with jgrade as its managed service; :meth:`stop` ends it all."""

    def __init__(self, folder: Path, course: Path):
        self.folder = folder
        self.port, hub_port, api_port, service_port = (free_port() for _ in range(4))
        self.url = f"http://127.0.0.1:{self.port}"
        config = folder / "jupyterhub_config.py"
        config.write_text(textwrap.dedent(f"""\
            c = get_config()  # noqa
            c.JupyterHub.ip = "127.0.0.1"
            c.JupyterHub.port = {self.port}
            c.JupyterHub.hub_ip = "127.0.0.1"
            c.JupyterHub.hub_port = {hub_port}
            c.ConfigurableHTTPProxy.api_url = "http://127.0.0.1:{api_port}"
            c.ConfigurableHTTPProxy.command = [{str(PROXY)!r}]
            c.JupyterHub.db_url = "sqlite:///{folder / 'jupyterhub.sqlite'}"
            c.JupyterHub.cookie_secret_file = {str(folder / 'jupyterhub_cookie_secret')!r}
            c.JupyterHub.pid_file = {str(folder / 'jupyterhub.pid')!r}
            # the dummy authenticator with a password (DummyAuthenticator.password's successor in JupyterHub 5.3+)
            c.JupyterHub.authenticator_class = "shared-password"
            c.SharedPasswordAuthenticator.user_password = {PASSWORD!r}
            c.Authenticator.allow_all = True
            # the course's group may use the service; any other Hub user may not
            c.JupyterHub.load_groups = {{"course": {{"users": {list(COURSE_GROUP)!r}}}}}
            c.JupyterHub.load_roles = [{{"name": "jgrade-users", "scopes": ["access:services!service=jgrade"],
                                        "groups": ["course"]}}]
            c.JupyterHub.services = [{{
                "name": "jgrade",
                "url": "http://127.0.0.1:{service_port}",
                "command": [{sys.executable!r}, "-m", "grader", "serve", "--hub", "--course", {str(course)!r}],
                "cwd": {str(REPO)!r},
                "oauth_no_confirm": True,
            }}]
            """))
        self.log = (folder / "jupyterhub.log").open("ab")
        self.process = subprocess.Popen([sys.executable, "-m", "jupyterhub", "-f", str(config)], cwd=folder,
                                        stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)
        self.family: dict[int, psutil.Process] = {}

    def note_family(self) -> None:
        """Remember every process the Hub started (the proxy, the service, its workers), to end them."""
        try:
            for p in psutil.Process(self.process.pid).children(recursive=True):
                self.family.setdefault(p.pid, p)
        except psutil.NoSuchProcess:
            pass

    def ready(self) -> None:
        def up():
            if self.process.poll() is not None:
                raise AssertionError(f"jupyterhub ended with {self.process.returncode}: {self.log_text()[-3000:]}")
            self.note_family()
            try:  # the service answers through the Hub's proxy: a signed-out visitor is sent to sign in
                answer = httpx.get(self.url + PREFIX + "/", timeout=2, trust_env=False)
            except httpx.TransportError:
                return None
            return True if answer.status_code == 303 else None
        wait_for(up, START_SECONDS, step=0.2)
        self.note_family()

    def log_text(self) -> str:
        return (self.folder / "jupyterhub.log").read_text(errors="replace")

    def stop(self) -> None:
        self.note_family()
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)  # the Hub stops its proxy and its services
            try:
                self.process.wait(timeout=STOP_SECONDS)
            except subprocess.TimeoutExpired:
                pass
        for pid in [self.process.pid, *self.family]:  # then whatever is left, each in its own session
            try:
                os.killpg(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        for p in self.family.values():
            try:
                p.kill()
            except psutil.NoSuchProcess:
                pass
        psutil.wait_procs(list(self.family.values()), timeout=STOP_SECONDS)
        self.process.wait(timeout=STOP_SECONDS)
        self.log.close()


@pytest.fixture(scope="module")
def hub(tmp_path_factory):
    if not PROXY.exists():
        pytest.skip(f"JupyterHub's proxy is not installed ({PROXY.relative_to(REPO)}; tools/install-hub-proxy.sh "
                    "installs it with npm, make test does)")
    folder = tmp_path_factory.mktemp("hub")
    course = folder / "course"
    import io

    out = io.StringIO()  # an instructor, by their Hub name, before their first visit
    assert command.add_instructor(course=course, login="prof", name="Prof", stream=out,
                                  base_url=f"http://127.0.0.1{PREFIX}") == 0
    started = Hub(folder, course)
    try:
        started.ready()
        yield started
    finally:
        started.stop()
    assert not [p.pid for p in started.family.values() if running(p)], "left running after the Hub stopped"


def running(p: psutil.Process) -> bool:
    try:
        return p.is_running() and p.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def browser(hub: Hub) -> httpx.Client:
    return httpx.Client(base_url=hub.url, timeout=30, trust_env=False, follow_redirects=False)


def follow(client: httpx.Client, response: httpx.Response, hops: int = 10) -> tuple[httpx.Response, list[str]]:
    """Follow redirects as a browser does, each on loopback; the last answer and every URL visited."""
    seen = [str(response.url)]
    while response.is_redirect and hops:
        target = response.url.join(response.headers["location"])
        assert target.host == "127.0.0.1", target  # nothing leaves loopback
        response = client.get(target)
        seen.append(str(response.url))
        hops -= 1
    return response, seen


def hub_login(client: httpx.Client, login_page: httpx.Response, name: str) -> httpx.Response:
    """Sign in to the Hub with its own login form (its ``_xsrf`` field); the answer to the form."""
    assert urlparse(str(login_page.url)).path == "/hub/login", login_page.url
    xsrf = re.search(r'name="_xsrf" value="([^"]+)"', login_page.text).group(1)
    return client.post(login_page.url, data={"username": name, "password": PASSWORD, "_xsrf": xsrf})


def signed_in_through_hub(hub: Hub, name: str) -> tuple[httpx.Client, httpx.Response, list[str]]:
    """A browser that opened the service, was sent to the Hub's login, signed in as ``name`` and
    followed the OAuth redirects back: the browser, where it landed, and the way there."""
    client = browser(hub)
    login_page, way = follow(client, client.get(PREFIX + "/"))
    landed, back = follow(client, hub_login(client, login_page, name))
    return client, landed, way + back


def csrf_of(html: str) -> str:
    return re.search(r'name="csrf" value="([^"]+)"', html).group(1)


def test_a_visitor_with_no_hub_login_is_sent_to_the_hubs_login_and_never_gets_our_page(hub):
    with browser(hub) as client:
        landed, way = follow(client, client.get(PREFIX + "/"))
        assert landed.status_code == 200 and urlparse(way[-1]).path == "/hub/login"
        assert [urlparse(u).path for u in way[:3]] == [f"{PREFIX}/", f"{PREFIX}/hub-signin", "/hub/api/oauth2/authorize"]
        assert 'name="password"' in landed.text and "Your notebooks" not in landed.text
        assert "jgrade_session" not in client.cookies
        for page in ("/", "/attempts/1", "/instructor/"):  # nothing of ours without a session
            answer = client.get(PREFIX + page)
            assert answer.status_code in (303, 401, 404) and "Your notebooks" not in answer.text
        assert "Sign in through JupyterHub" in client.get(PREFIX + "/attempts/1").text  # the way in, said


@pytest.mark.kernel  # the service's grading worker grades it for real, in a kernel
def test_a_hub_user_signs_in_with_no_token_of_ours_hands_in_and_is_graded(hub, tmp_path):
    from grader.course import solve

    solve.main(out=tmp_path / "solved")
    client, landed, way = signed_in_through_hub(hub, "ada")
    with closing(client):
        assert landed.status_code == 200 and "Your notebooks" in landed.text, landed.text[:2000]
        paths = [urlparse(u).path for u in way]
        assert f"{PREFIX}/oauth_callback" in paths and paths[-1] == f"{PREFIX}/"
        assert not any("token" in parse_qs(urlparse(u).query) for u in way)  # no token of ours, nor the Hub's
        assert client.cookies.get("jgrade_session", path=f"{PREFIX}/")
        assert "jgrade_hub_state" not in client.cookies  # the state is used once
        data = (tmp_path / "solved" / f"{NOTEBOOK}.ipynb").read_bytes()
        handed = client.post(PREFIX + "/submit", data={"csrf": csrf_of(landed.text)},
                             files=[("notebooks", (f"{NOTEBOOK}.ipynb", data, "application/x-ipynb+json"))])
        assert handed.status_code == 200 and "and queued" in handed.text, handed.text[:2000]
        attempt = re.search(rf'href="({PREFIX}/attempts/\d+)"', handed.text).group(1)

        def graded():
            page = client.get(attempt)
            assert page.status_code == 200
            return page if "Graded:" in page.text else None
        page = wait_for(graded, 120, step=0.5)
        assert "Graded: <strong>4 / 4</strong>" in page.text, page.text[:2000]
        assert "Feedback for" in client.get(attempt + "/feedback").text
    published = hub_course(hub) / "results" / "ada" / f"{NOTEBOOK}.json"  # published just after it is graded
    wait_for(lambda: published.exists() or None, 30)


def hub_course(hub: Hub) -> Path:
    return hub.folder / "course"


def test_a_forged_or_foreign_state_is_refused_and_signs_no_one_in(hub):
    client, landed, _ = signed_in_through_hub(hub, "bea")
    with closing(client):
        assert landed.status_code == 200
        client.cookies.delete("jgrade_session")
        # a new sign-in, stopped where the Hub sends the browser back with a code and the state
        start = client.get(PREFIX + "/hub-signin")
        assert start.status_code == 303 and "jgrade_hub_state" in client.cookies
        back = client.get(start.url.join(start.headers["location"]))
        assert back.is_redirect, back.text[:500]
        callback = urlparse(back.headers["location"])
        assert callback.path == f"{PREFIX}/oauth_callback"
        query = {k: v[0] for k, v in parse_qs(callback.query).items()}
        forged = urlunparse(callback._replace(query=urlencode({**query, "state": "forged" + query["state"][6:]})))
        refused = client.get(forged)
        assert refused.status_code == 403 and "not started here" in refused.text
        assert "jgrade_session" not in client.cookies
        # the genuine answer, in another browser (no state of its own: another site's login of its user)
        with browser(hub) as other:
            foreign = other.get(urlunparse(callback))
            assert foreign.status_code == 403 and "not started here" in foreign.text
            assert "jgrade_session" not in other.cookies
            assert "Your notebooks" not in other.get(PREFIX + "/").text


def test_an_instructor_signs_in_through_the_hub_to_the_instructors_pages(hub):
    client, landed, way = signed_in_through_hub(hub, "prof")
    with closing(client):
        assert urlparse(way[-1]).path == f"{PREFIX}/instructor/" and landed.status_code == 200, landed.text[:1000]


def test_a_hub_user_the_hub_gives_no_access_to_the_service_gets_no_code_and_no_session(hub):
    client, landed, way = signed_in_through_hub(hub, "eve")
    with closing(client):
        assert landed.status_code == 403 and urlparse(way[-1]).path == "/hub/api/oauth2/authorize"
        assert "permission" in landed.text
        assert f"{PREFIX}/oauth_callback" not in [urlparse(u).path for u in way]
        assert "Your notebooks" not in client.get(PREFIX + "/").text and "jgrade_session" not in client.cookies


def test_a_hub_name_that_cannot_be_a_student_id_gets_a_clear_page(hub):
    client, landed, _ = signed_in_through_hub(hub, "grades.csv")
    with closing(client):
        assert landed.status_code == 403 and "cannot be a student" in landed.text, landed.text[:1000]
        assert "jgrade_session" not in client.cookies


def test_sign_in_links_keep_working_beside_the_hub(hub):
    import io

    roster = hub.folder / "roster.csv"
    roster.write_text("login,name\ncat,Cat\n")
    out = io.StringIO()
    assert command.import_students(course=hub_course(hub), roster=roster, base_url=hub.url + PREFIX, stream=out) == 0
    link = out.getvalue().splitlines()[1].rsplit(",", 1)[1]
    with browser(hub) as client:
        page = client.get(link)
        assert page.status_code == 200, page.text[:500]
        token = re.search(r'name="token" value="([^"]+)"', page.text).group(1)
        assert client.post(PREFIX + "/signin", data={"token": token}).headers["location"] == PREFIX + "/"
        assert "Your notebooks" in client.get(PREFIX + "/").text


# --- the Hub sign-in in this process, where no Hub is needed -----------------------------------------

HUB_ENV = {"JUPYTERHUB_API_TOKEN": "service-token", "JUPYTERHUB_CLIENT_ID": "service-jgrade",
           "JUPYTERHUB_SERVICE_PREFIX": PREFIX + "/", "JUPYTERHUB_SERVICE_URL": "http://127.0.0.1:10101",
           "JUPYTERHUB_SERVICE_NAME": "jgrade"}


def app_under_hub(bench, api_port: int):
    from starlette.testclient import TestClient

    from grader.service import hub as hubsignin
    from grader.service.app import create_app

    service = hubsignin.from_env({**HUB_ENV, "JUPYTERHUB_API_URL": f"http://127.0.0.1:{api_port}/hub/api"})
    app = create_app(bench.course, bench.factory, clock=bench.clock, prefix=service.prefix, hub=service)
    return TestClient(app, base_url="http://testserver", follow_redirects=False)


def test_serve_hub_names_the_hub_variable_that_is_missing(tmp_path, capsys):
    env = {**HUB_ENV, "JUPYTERHUB_API_URL": "http://127.0.0.1:8081/hub/api"}
    for name in ("JUPYTERHUB_API_TOKEN", "JUPYTERHUB_API_URL", "JUPYTERHUB_SERVICE_URL"):
        assert command.main(course=tmp_path / "course", hub=True,
                            environ={k: v for k, v in env.items() if k != name}) == 2
        assert f"jgrade serve --hub: {name} is not set" in capsys.readouterr().err
    assert not (tmp_path / "course").exists()  # refused before the course folder is touched
    assert command.main(course=tmp_path / "course", hub=True,
                        environ={**env, "JUPYTERHUB_SERVICE_URL": "https://127.0.0.1:1"}) == 2
    assert "must be an http:// address" in capsys.readouterr().err


def test_serve_hub_takes_its_address_from_the_hub_only(monkeypatch):
    from grader.cli import main

    seen = {}
    monkeypatch.setattr(command, "main", lambda **kw: seen.update(kw) or 7)
    assert main(["serve", "--hub", "--course", "c", "--workers", "2"]) == 7
    assert seen["hub"] is True and seen["workers"] == 2
    with pytest.raises(SystemExit) as stopped:
        main(["serve", "--hub", "--course", "x", "--port", "9000"])
    assert stopped.value.code == 2


def test_the_hub_sign_in_starts_with_a_state_and_refuses_an_answer_without_it(bench):
    client = app_under_hub(bench, free_port())
    assert client.get(PREFIX + "/").headers["location"] == PREFIX + "/hub-signin"
    start = client.get(PREFIX + "/hub-signin")
    target = urlparse(start.headers["location"])
    query = parse_qs(target.query)
    assert start.status_code == 303 and target.path == "/hub/api/oauth2/authorize"
    assert query["client_id"] == ["service-jgrade"] and query["redirect_uri"] == [f"{PREFIX}/oauth_callback"]
    assert query["code_challenge_method"] == ["S256"] and len(query["state"][0]) >= 43
    cookie = start.headers["set-cookie"]
    assert "jgrade_hub_state=" in cookie and "HttpOnly" in cookie and f"Path={PREFIX}/" in cookie
    assert "Max-Age=600" in cookie and query["state"][0] in cookie and "samesite=lax" in cookie.lower()
    again = client.get(PREFIX + "/hub-signin")  # each start a new state
    assert parse_qs(urlparse(again.headers["location"]).query)["state"] != query["state"]
    stranger = app_under_hub(bench, free_port())  # no state cookie: another browser's, or a forged, answer
    refused = stranger.get(f"{PREFIX}/oauth_callback", params={"code": "c", "state": query["state"][0]})
    assert refused.status_code == 403 and "not started here" in refused.text
    said = {"error": "access_denied", "error_description": "<b>no</b>"}
    foreign = stranger.get(f"{PREFIX}/oauth_callback", params=said)  # another's text, shown only to its own sign-in
    assert foreign.status_code == 403 and "not started here" in foreign.text and "no</b>" not in foreign.text
    said_no = client.get(f"{PREFIX}/oauth_callback", params={**said, "state": again_state(again)})
    assert said_no.status_code == 403 and "&lt;b&gt;no&lt;/b&gt;" in said_no.text
    assert 'jgrade_hub_state=""' in said_no.headers["set-cookie"]  # the state is used up


def again_state(start) -> str:
    return parse_qs(urlparse(start.headers["location"]).query)["state"][0]


def test_a_hub_that_does_not_answer_the_exchange_signs_no_one_in(bench):
    client = app_under_hub(bench, free_port())  # nothing listens on the Hub's API port
    state = parse_qs(urlparse(client.get(PREFIX + "/hub-signin").headers["location"]).query)["state"][0]
    answer = client.get(f"{PREFIX}/oauth_callback", params={"code": "a-code", "state": state})
    assert answer.status_code == 502 and "did not confirm" in answer.text
    assert "jgrade_session" not in answer.headers.get("set-cookie", "")
    assert 'jgrade_hub_state=""' in answer.headers["set-cookie"]  # used once, even so


def test_roster_only_lets_in_the_roster_and_the_instructors_and_no_one_else(bench):
    import io

    from grader.service.hub import NotSignedIn, SignedInByHub, sign_in_hub_user

    bench.add_students("ada")
    assert command.add_instructor(course=bench.course.folder, login="prof", stream=io.StringIO(),
                                  now=bench.clock()) == 0
    now, life = bench.clock(), 3600.0
    ada = sign_in_hub_user(bench.factory, "ada", now, life, roster_only=True)
    prof = sign_in_hub_user(bench.factory, "prof", now, life, roster_only=True)
    assert isinstance(ada, SignedInByHub) and not ada.instructor
    assert isinstance(prof, SignedInByHub) and prof.instructor
    stranger = sign_in_hub_user(bench.factory, "zed", now, life, roster_only=True)
    assert isinstance(stranger, NotSignedIn) and stranger.status == 403 and "roster" in stranger.text
    assert isinstance(sign_in_hub_user(bench.factory, "zed", now, life, roster_only=False), SignedInByHub)
    from sqlalchemy import select

    from grader.service.models import AuditEvent, Student

    with bench.factory() as db:
        zed = db.scalar(select(Student).where(Student.login == "zed"))
        added = db.scalars(select(AuditEvent.actor).where(AuditEvent.student_id == zed.id,
                                                          AuditEvent.action == "student_added")).all()
    assert added == ["jupyterhub"]
