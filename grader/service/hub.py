"""Sign-in through JupyterHub: ``jgrade serve --hub`` as a Hub service, a Hub user signed in by the Hub's OAuth.

=====================  =====  ==============================================================
``/hub-signin``        GET    start: a state in a short-lived cookie, then the Hub's authorize page
``/oauth_callback``    GET    back from the Hub: the state checked, the code exchanged for the Hub
                              user's name, and OUR session started (the same cookie a link sets)
=====================  =====  ==============================================================

The OAuth itself is JupyterHub's own client, :class:`jupyterhub.services.auth.HubOAuth`, made
from the environment the Hub gives a service it starts (:func:`from_env`): its ``login_url`` is
the authorize URL, ``token_for_code`` the exchange of the code, ``user_for_token`` the Hub user's
model, ``check_scopes`` whether the Hub lets that user use this service. Nothing of it is
re-implemented here; what is ours is the state, the PKCE verifier's keeping, and the session.

* **The state**: a fresh ``secrets`` token, in an HttpOnly, SameSite=Lax cookie of this service's
  path that lives ``HubOAuth.oauth_state_max_age`` seconds (10 min); the callback refuses, with a
  page that says what to do, a state that is not this browser's (a forged or replayed callback,
  another site's login, an old tab). The cookie is dropped at the callback whatever its outcome, so
  a state is used once. The PKCE verifier (``HubOAuth.generate_pkce_code_challenge``) rides in the
  same cookie: a code stolen on its way is no use without it. Nothing is kept in the server's
  memory, so a flood of starts costs nothing and a restart breaks only the sign-ins under way.
* **No Hub token is kept**: the exchange's token is used once, to ask the Hub who it is, and then
  dropped (not stored, not in a cookie, not in HubOAuth's cache: ``use_cache=False``). From then on
  the student has OUR session (``auth.start_session``), as after a sign-in link.
* **Who may sign in** is decided by the Hub: only a user the Hub gives the scope to access this
  service (``access:services!service=NAME``, by a role of ``jupyterhub_config.py``) gets a code at
  all, and the callback checks that scope again on the user's model. Such a user who is not a
  student yet becomes one, under their Hub name, unless ``roster_only``: then only the logins
  already imported (``jgrade serve students import``) or added as instructors sign in.
  A Hub name is a student id in the results, so it is checked as a roster's login is
  (``untrusted.clashing_id``); a name that cannot be one gets a page saying so.
* **Instructors**: a Hub user whose name was given the instructor's role
  (``jgrade serve instructors add NAME``) signs in as that instructor and lands on the
  instructor's pages. A Hub admin is not an instructor of the course by being one (a Hub serves
  many courses): add them by name, before their first visit (a name that has signed in as a
  student is a student's, and ``instructors add`` refuses it).
"""

from __future__ import annotations

import asyncio
import hmac
import json
import logging
import os
from collections.abc import Mapping
from dataclasses import dataclass
from urllib.parse import urlparse

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import sessionmaker
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import HTMLResponse, RedirectResponse, Response
from starlette.routing import Route

from grader.service import auth
from grader.service.course import Course
from grader.service.models import AuditEvent, Student
from grader.untrusted import clashing_id, one_line

log = logging.getLogger(__name__)

#: Where a signed-out visitor is sent to start, under the service's prefix.
SIGNIN_PATH = "/hub-signin"
#: The OAuth callback, under the service's prefix (the Hub's ``JUPYTERHUB_OAUTH_CALLBACK_URL``).
CALLBACK_PATH = "/oauth_callback"
#: The cookie that carries the state (and the PKCE verifier) from the start to the callback.
STATE_COOKIE = "jgrade_hub_state"
#: What ``jgrade serve --hub`` cannot start without (the Hub sets each for a service it starts).
REQUIRED_ENV = ("JUPYTERHUB_API_TOKEN", "JUPYTERHUB_API_URL", "JUPYTERHUB_CLIENT_ID",
                "JUPYTERHUB_SERVICE_PREFIX", "JUPYTERHUB_SERVICE_URL")
#: Seconds the Hub has to answer the exchange of a code and the question of who its token is.
HUB_SECONDS = 30
#: The longest ``code``, ``state`` or cookie value read (the Hub's are far shorter).
MAX_PARAM = 512


class HubSetupError(ValueError):
    """The environment is not a Hub service's: the message names what is missing or wrong."""


@dataclass(frozen=True)
class HubService:
    """What ``jgrade serve --hub`` takes from the Hub: its OAuth client, and where to serve.

    ``prefix`` is the path the Hub's proxy passes on (``/services/jgrade``, no slash at its end);
    ``host`` and ``port`` are those of ``JUPYTERHUB_SERVICE_URL``, where the proxy sends it.
    """

    oauth: object  # jupyterhub.services.auth.HubOAuth (imported only when the Hub is used)
    prefix: str
    host: str
    port: int
    roster_only: bool = False


def from_env(environ: Mapping[str, str] | None = None, *, roster_only: bool = False) -> HubService:
    """The Hub service that ``environ`` (by default this process's environment) describes.

    Every variable of :data:`REQUIRED_ENV` must be set (a missing one is a :class:`HubSetupError`
    naming it); the optional ones a Hub sets (``JUPYTERHUB_OAUTH_CALLBACK_URL``,
    ``JUPYTERHUB_BASE_URL``, ``JUPYTERHUB_HOST``, ``JUPYTERHUB_OAUTH_ACCESS_SCOPES``,
    ``JUPYTERHUB_SERVICE_NAME``) are read as ``HubOAuth`` reads them.

    >>> env = {"JUPYTERHUB_API_TOKEN": "t", "JUPYTERHUB_API_URL": "http://127.0.0.1:8081/hub/api",
    ...        "JUPYTERHUB_CLIENT_ID": "service-jgrade", "JUPYTERHUB_SERVICE_PREFIX": "/services/jgrade/",
    ...        "JUPYTERHUB_SERVICE_URL": "http://127.0.0.1:10101", "JUPYTERHUB_SERVICE_NAME": "jgrade"}
    >>> hub = from_env(env)
    >>> hub.prefix, hub.host, hub.port, hub.oauth.oauth_redirect_uri, sorted(hub.oauth.access_scopes)
    ('/services/jgrade', '127.0.0.1', 10101, '/services/jgrade/oauth_callback', ['access:services!service=jgrade'])
    >>> from_env({k: v for k, v in env.items() if k != "JUPYTERHUB_CLIENT_ID"})
    Traceback (most recent call last):
    ...
    grader.service.hub.HubSetupError: JUPYTERHUB_CLIENT_ID is not set: jgrade serve --hub runs as a service of
    JupyterHub, which sets it (README: jgrade serve --hub)
    """
    env = os.environ if environ is None else environ
    for name in REQUIRED_ENV:
        if not env.get(name):
            raise HubSetupError(f"{name} is not set: jgrade serve --hub runs as a service of JupyterHub, "
                                "which sets it (README: jgrade serve --hub)")
    url = urlparse(env["JUPYTERHUB_SERVICE_URL"])
    if url.scheme != "http" or not url.hostname:
        raise HubSetupError(f"JUPYTERHUB_SERVICE_URL must be an http:// address the Hub's proxy reaches this "
                            f"service at, got {env['JUPYTERHUB_SERVICE_URL']!r}")
    try:
        port = url.port or 80
    except ValueError:
        raise HubSetupError(f"JUPYTERHUB_SERVICE_URL has no valid port: {env['JUPYTERHUB_SERVICE_URL']!r}") from None
    prefix = "/" + env["JUPYTERHUB_SERVICE_PREFIX"].strip("/")
    from jupyterhub.services.auth import HubOAuth
    from jupyterhub.utils import url_path_join

    given = {"api_token": env["JUPYTERHUB_API_TOKEN"], "api_url": env["JUPYTERHUB_API_URL"],
             "oauth_client_id": env["JUPYTERHUB_CLIENT_ID"], "base_url": prefix + "/"}
    if env.get("JUPYTERHUB_OAUTH_CALLBACK_URL"):
        given["oauth_redirect_uri"] = env["JUPYTERHUB_OAUTH_CALLBACK_URL"]
    if env.get("JUPYTERHUB_BASE_URL"):
        given["hub_prefix"] = url_path_join(env["JUPYTERHUB_BASE_URL"], "hub") + "/"
    if env.get("JUPYTERHUB_HOST"):
        given["hub_host"] = env["JUPYTERHUB_HOST"]
    try:
        if env.get("JUPYTERHUB_OAUTH_ACCESS_SCOPES"):
            given["access_scopes"] = set(json.loads(env["JUPYTERHUB_OAUTH_ACCESS_SCOPES"]))
        elif env.get("JUPYTERHUB_SERVICE_NAME"):
            given["access_scopes"] = {f"access:services!service={env['JUPYTERHUB_SERVICE_NAME']}"}
    except (ValueError, TypeError):
        raise HubSetupError("JUPYTERHUB_OAUTH_ACCESS_SCOPES is not a JSON list of scopes") from None
    if not given.get("access_scopes"):
        raise HubSetupError("neither JUPYTERHUB_OAUTH_ACCESS_SCOPES nor JUPYTERHUB_SERVICE_NAME is set: without "
                            "them no Hub user could be let in")
    oauth = HubOAuth(**given)
    if urlparse(oauth.oauth_redirect_uri).path != prefix + CALLBACK_PATH:
        raise HubSetupError(f"the OAuth callback {oauth.oauth_redirect_uri!r} (JUPYTERHUB_OAUTH_CALLBACK_URL) is not "
                            f"{prefix + CALLBACK_PATH!r}, where this service receives it")
    return HubService(oauth, prefix, url.hostname, port, roster_only)


@dataclass(frozen=True)
class SignedInByHub:
    """A Hub user signed in: OUR session's cookie, and whether they are an instructor."""

    cookie: str
    instructor: bool


@dataclass(frozen=True)
class NotSignedIn:
    """Why a Hub user is not signed in: a page's title and text, and its status."""

    status: int
    title: str
    text: str


def sign_in_hub_user(factory: sessionmaker, name: object, now: float, lifetime: float, *,
                     roster_only: bool) -> SignedInByHub | NotSignedIn:
    """Sign in the Hub user ``name``: find the student (or instructor) of that login, or make one.

    >>> import tempfile
    >>> from grader.service import models
    >>> factory = models.open_database(f"sqlite:///{tempfile.mkdtemp()}/service.sqlite")
    >>> type(sign_in_hub_user(factory, "ada", 0.0, 60.0, roster_only=False)).__name__
    'SignedInByHub'
    >>> sign_in_hub_user(factory, "grades.csv", 0.0, 60.0, roster_only=False).status
    403
    >>> sign_in_hub_user(factory, "bob", 0.0, 60.0, roster_only=True).title
    'You are not on this course'
    """
    if not isinstance(name, str) or not name:
        return NotSignedIn(502, "JupyterHub did not say who you are",
                           "The sign-in did not finish. Open this service from JupyterHub again.")
    why = clashing_id(name) or ("longer than 200 characters" if len(name) > 200 else None)
    if why:
        return NotSignedIn(403, "Your JupyterHub name cannot be a student's here",
                           f"Your name on JupyterHub, {one_line(name, 200)!r}, cannot be a student's name in this "
                           f"course ({why}). Ask your instructor to sign you in with a sign-in link instead.")
    for _ in range(2):  # a second browser of the same new user may add them at the same moment
        with factory() as db:
            person = db.scalar(select(Student).where(Student.login == name))
            if person is None:
                if roster_only:
                    return NotSignedIn(403, "You are not on this course",
                                       f"JupyterHub signed you in as {name}, but {name} is not on this course's "
                                       "roster. If you take the course, ask your instructor to add you.")
                person = Student(login=name, name="", created_at=now)
                db.add(person)
                try:
                    db.flush()
                except IntegrityError:
                    db.rollback()
                    continue
                db.add(AuditEvent(at=now, actor="jupyterhub", action="student_added", student_id=person.id))
            cookie = auth.start_session(db, person, now, lifetime)  # commits the new student with the session
            return SignedInByHub(cookie, auth.is_instructor(db, person.id))
    return NotSignedIn(503, "Sign-in failed", "Try again in a moment.")


def routes(hub: HubService, course: Course, factory: sessionmaker, *, clock, secure_cookies: bool = False,
           prefix: str = "") -> list[Route]:
    """The Hub sign-in's routes, for ``app.create_app`` to serve beside the others."""
    from grader.service.app import HEADERS, TEMPLATES, _when  # app imports this module: at call time

    oauth = hub.oauth
    home_url = prefix + "/"
    if urlparse(oauth.oauth_redirect_uri).path != prefix + CALLBACK_PATH:
        raise ValueError(f"the Hub's OAuth callback {oauth.oauth_redirect_uri!r} is not under {prefix + CALLBACK_PATH!r}")
    max_age = int(oauth.oauth_state_max_age)

    def secure(request: Request) -> bool:
        return secure_cookies or request.url.scheme == "https"

    def page(request: Request, status: int, title: str, text: str) -> HTMLResponse:
        """A page that says why no one was signed in; the state is dropped (a state is used once)."""
        html = TEMPLATES.get_template("message.html.j2").render(who=None, when=_when, base=prefix, title=title,
                                                                 text=text)
        response = HTMLResponse(html, status_code=status, headers=HEADERS)
        response.delete_cookie(STATE_COOKIE, path=home_url, httponly=True, samesite="lax", secure=secure(request))
        return response

    def start(request: Request) -> Response:
        from tornado.httputil import url_concat

        state = auth.new_token()
        params = {"state": state}
        verifier = ""
        if oauth.pkce_enabled:
            verifier, challenge, method = oauth.generate_pkce_code_challenge()
            params.update(code_challenge=challenge, code_challenge_method=method)
        response = RedirectResponse(url_concat(oauth.login_url, params), status_code=303, headers=HEADERS)
        response.set_cookie(STATE_COOKIE, f"{state}.{verifier}", max_age=max_age, httponly=True, samesite="lax",
                            secure=secure(request), path=home_url)
        return response

    async def callback(request: Request) -> Response:
        query = request.query_params
        kept = request.cookies.get(STATE_COOKIE) or ""
        state, _, verifier = kept.partition(".")
        given = query.get("state") or ""
        if not state or not given or len(kept) > MAX_PARAM or \
                not hmac.compare_digest(given.encode(), state.encode()):
            return page(request, 403, "This sign-in was not started here",
                        "The answer from JupyterHub does not belong to a sign-in this browser started in the last "
                        f"{max_age // 60} minutes (an old tab, or a link from somewhere else). Nothing was signed "
                        "in. Open this service from JupyterHub again.")
        if query.get("error"):  # only now: no one else's link shows a text of theirs under this service
            return page(request, 403, "JupyterHub did not sign you in",
                        f"JupyterHub said: {one_line(query.get('error_description') or query['error'], 300)}. "
                        "Open this service from JupyterHub again.")
        code = query.get("code") or ""
        if not code or len(code) > MAX_PARAM:
            return page(request, 400, "JupyterHub did not sign you in",
                        "The answer from JupyterHub carried no sign-in code. Open this service from JupyterHub again.")
        try:
            token = await asyncio.wait_for(oauth.token_for_code(code, code_verifier=verifier or None, sync=False),
                                           HUB_SECONDS)
            model = await asyncio.wait_for(oauth.user_for_token(token, use_cache=False, sync=False), HUB_SECONDS)
        except Exception as exc:  # noqa: BLE001 - any failure of the exchange signs no one in, with a page
            log.warning("JupyterHub sign-in failed: %s: %s", type(exc).__name__, exc)
            return page(request, 502, "JupyterHub did not confirm the sign-in",
                        "JupyterHub did not confirm who you are (the code may have been used already, or the Hub "
                        "did not answer). Open this service from JupyterHub again.")
        del token  # never kept: OUR session is the sign-in from here on
        if not isinstance(model, dict) or model.get("kind", "user") != "user" or \
                not oauth.check_scopes(oauth.access_scopes, {"scopes": model.get("scopes") or []}):
            return page(request, 403, "JupyterHub does not let you use this service",
                        "Your JupyterHub account has no access to this service. Ask your instructor.")
        outcome = await run_in_threadpool(sign_in_hub_user, factory, model.get("name"), clock(),
                                          course.settings.session_seconds, roster_only=hub.roster_only)
        if isinstance(outcome, NotSignedIn):
            return page(request, outcome.status, outcome.title, outcome.text)
        target = f"{prefix}/instructor/" if outcome.instructor else home_url
        response = RedirectResponse(target, status_code=303, headers=HEADERS)
        response.delete_cookie(STATE_COOKIE, path=home_url, httponly=True, samesite="lax", secure=secure(request))
        auth.set_session_cookie(response, outcome.cookie, seconds=course.settings.session_seconds,
                                secure=secure(request), path=home_url)  # the very cookie a sign-in link sets
        return response

    return [Route(SIGNIN_PATH, start, methods=["GET"]), Route(CALLBACK_PATH, callback, methods=["GET"])]
