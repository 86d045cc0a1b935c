"""The service's web pages: Starlette routes, one function a route, Jinja2 templates.

=======================  =====  ==========================================================
``/``                    GET    signed out: how to sign in; signed in: every notebook, its
                                attempts left, when the next comes, and every attempt
``/signin/{token}``      GET    the page of a sign-in link: a button that signs in
``/signin``              POST   sign in with a link's token: a session cookie
``/signout``             POST   sign out (CSRF)
``/submit``              POST   hand in one notebook or several (CSRF; bounded)
``/attempts/{id}``       GET    one attempt: queued (with its place), grading, or graded
``/attempts/{id}/feedback``  GET  the attempt's feedback page (``feedback.to_html``)
=======================  =====  ==========================================================

A student sees only their own attempts: another student's attempt is "not found", exactly as
one that does not exist. Every POST but the sign-in (whose token is its own proof) must carry
the session's CSRF token. Pages are sent with a Content-Security-Policy that allows no script
and no outside resource, and are never cached; no page links outside, and none sends a
referrer, so a sign-in link's token never leaves in a header.
"""

from __future__ import annotations

import json
import re
import secrets
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Literal

import jinja2
from sqlalchemy.orm import sessionmaker
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.datastructures import UploadFile
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import HTMLResponse, RedirectResponse, Response
from starlette.routing import Mount, Route

from exercises.catalog import EXERCISES

from grader.outputs.feedback import to_html
from grader.outputs.numbers import score_text
from grader.results import SubmissionResult
from grader.service import auth, deadlines, instructor, queue, standing, uploads
from grader.service import hub as hubsignin
from grader.service.course import Course
from grader.service.models import Submission

TEMPLATES = jinja2.Environment(loader=jinja2.FileSystemLoader(Path(__file__).resolve().parent / "templates"),
                               autoescape=True, undefined=jinja2.StrictUndefined, trim_blocks=True,
                               lstrip_blocks=True)
TEMPLATES.filters.update(score=lambda x: "–" if x is None else score_text(x), minutes=lambda s: _duration(s),
                         ordinal=lambda n: _ordinal(n))

HEADERS = {
    "Content-Security-Policy": "default-src 'none'; style-src 'unsafe-inline'; form-action 'self'; "
                               "frame-ancestors 'none'; base-uri 'none'",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
    "X-Frame-Options": "DENY",
}
#: A hand-in form's key, as ``secrets.token_urlsafe(24)`` makes it; anything else is no key.
FORM_KEY = re.compile(r"[A-Za-z0-9_-]{16,64}")
#: The largest sign-in or sign-out form (a token or two).
SMALL_FORM_BYTES = 4096
#: Room for a form's fields and the multipart framing, on top of the notebooks themselves.
FORM_SLACK_BYTES = 64 * 1024


def create_app(course: Course, factory: sessionmaker, *, clock=time.time, secure_cookies: bool = False,
               prefix: str = "", hub: "hubsignin.HubService | None" = None) -> Starlette:
    """The service's ASGI app for ``course``, on the database of ``factory``.

    ``prefix`` is the path the service is served under (``/services/jgrade`` as a JupyterHub
    service, whose proxy passes the whole path on): every route, link, redirect and cookie is
    under it. By default the service is at ``/``. With ``hub`` (``jgrade serve --hub``), a signed-out
    visitor of ``/`` is sent to sign in through JupyterHub (``hub.py``); sign-in links work beside it.

    ``clock`` gives the time (seconds since the epoch): tests pass their own. The session cookie
    is Secure when the request came over HTTPS (uvicorn takes the scheme from an HTTPS proxy on
    this machine: ``X-Forwarded-Proto`` from 127.0.0.1 only), or always with ``secure_cookies``.
    """
    busy: set[int] = set()  # students whose hand-in is being received: one at a time each
    prefix = _prefix(prefix)
    home_url = prefix + "/"

    def page(template: str, status: int = 200, who: auth.SignedIn | None = None, **context) -> HTMLResponse:
        text = TEMPLATES.get_template(template).render(who=who, when=_when, base=prefix, hub=hub is not None, **context)
        return HTMLResponse(text, status_code=status, headers=HEADERS)

    def signed_in(request: Request) -> auth.SignedIn | None:
        with factory() as db:
            return auth.signed_in(db, request.cookies.get(auth.COOKIE), clock())

    def home(request: Request) -> Response:
        who = signed_in(request)
        if who is None:
            if hub is not None:  # a Hub service: sign in through the Hub
                return RedirectResponse(prefix + hubsignin.SIGNIN_PATH, status_code=303, headers=HEADERS)
            return page("signed_out.html.j2")
        notebooks = _notebooks(factory, course, who, clock())
        waiting = any(s.state in ("queued", "grading") for nb in notebooks for s, _ in nb.attempts)
        return page("home.html.j2", who=who, notebooks=notebooks, waiting=waiting, form_key=secrets.token_urlsafe(24))

    def signin_page(request: Request) -> Response:
        token = request.path_params["token"]
        with factory() as db:
            student = auth.link_student(db, token, clock())
        if student is None:
            return page("message.html.j2", 404, title="This sign-in link does not work",
                        text="It has expired or was never issued. Ask your instructor for a new one.")
        return page("signin.html.j2", token=token, name=student.name or student.login)

    async def small_form(request: Request):
        """A form of a few short fields (sign-in, sign-out), or ``None`` for a larger body."""
        length = request.headers.get("content-length")
        if length is None or not length.isdigit() or int(length) > SMALL_FORM_BYTES:
            return None
        try:
            return await request.form(max_files=0, max_fields=5, max_part_size=1024)
        except HTTPException:
            return None

    async def signin(request: Request) -> Response:
        form = await small_form(request)
        if form is None:
            return page("message.html.j2", 400, title="Sign-in failed", text="The form was not the sign-in form.")
        token = form.get("token")
        if not isinstance(token, str):
            return page("message.html.j2", 400, title="Sign-in failed", text="The form carried no sign-in token.")

        def start() -> str | None:
            with factory() as db:
                student = auth.link_student(db, token, clock())
                if student is None:
                    return None
                return auth.start_session(db, student, clock(), course.settings.session_seconds)

        cookie = await run_in_threadpool(start)
        if cookie is None:
            return page("message.html.j2", 404, title="This sign-in link does not work",
                        text="It has expired or was never issued. Ask your instructor for a new one.")
        response = RedirectResponse(home_url, status_code=303, headers=HEADERS)
        auth.set_session_cookie(response, cookie, seconds=course.settings.session_seconds,
                                secure=secure_cookies or request.url.scheme == "https", path=home_url)
        return response

    async def signout(request: Request) -> Response:
        who = await run_in_threadpool(signed_in, request)
        if who is None:
            return page("signed_out.html.j2", 401)
        form = await small_form(request)
        if form is None or not auth.csrf_ok(who, form.get("csrf")):
            return _csrf_refused(page)
        await run_in_threadpool(lambda: _end(factory, who, clock()))
        response = RedirectResponse(home_url, status_code=303, headers=HEADERS)
        response.delete_cookie(auth.COOKIE, path=home_url, httponly=True, samesite="lax", secure=secure_cookies)
        return response

    def teaches(who: auth.SignedIn) -> bool:
        with factory() as db:
            return auth.is_instructor(db, who.student_id)

    async def submit(request: Request) -> Response:
        who = await run_in_threadpool(signed_in, request)
        if who is None:
            return page("signed_out.html.j2", 401)
        if await run_in_threadpool(teaches, who):  # an instructor's hand-in would be a student's grade
            return page("message.html.j2", 403, who, title="Nothing handed in",
                        text="Instructors do not hand in: sign in with a student's link to try the course as a student.")
        settings = course.settings
        limit = settings.max_files * settings.max_upload_bytes + FORM_SLACK_BYTES
        length = request.headers.get("content-length")
        if length is None or not length.isdigit():
            return page("message.html.j2", 411, who, title="Nothing handed in",
                        text="The browser did not say how large the upload is; hand in from the form on your page.")
        if int(length) > limit:
            return page("message.html.j2", 413, who, title="Nothing handed in",
                        text=f"The upload is larger than {settings.max_files} notebook(s) of at most "
                             f"{settings.max_upload_bytes / 2**20:g} MiB each. Clear the notebooks' outputs "
                             "(Edit > Clear Outputs of All Cells), save, and hand them in again.")
        if who.student_id in busy:  # a flood from one student waits for no one's turn but their own
            return page("message.html.j2", 429, who, title="Nothing handed in",
                        text="Another hand-in of yours is still being received. Wait for it, then try again.")
        busy.add(who.student_id)
        try:
            try:
                form = await request.form(max_files=settings.max_files, max_fields=5, max_part_size=1024)
            except HTTPException as exc:
                return page("message.html.j2", 400, who, title="Nothing handed in",
                            text=f"The upload could not be read ({exc.detail}). Hand in at most "
                                 f"{settings.max_files} notebook(s) at once.")
            try:
                if not auth.csrf_ok(who, form.get("csrf")):
                    return _csrf_refused(page)
                files = [f for f in form.getlist("notebooks") if isinstance(f, UploadFile)]
                if not files:
                    return page("message.html.j2", 400, who, title="Nothing handed in",
                                text="Choose a notebook file first.")
                key = form.get("form_key")
                key = key if isinstance(key, str) and FORM_KEY.fullmatch(key) else None
                outcomes = await run_in_threadpool(_hand_in, factory, course, who, files, clock(), key)
            finally:
                await form.close()  # the parser's temporary files
        finally:
            busy.discard(who.student_id)
        kinds = {o.kind for o in outcomes}
        status = 200 if kinds & {"queued", "sent_again"} else 429 if "no_attempts" in kinds else \
            403 if "closed" in kinds else 400
        return page("handed_in.html.j2", status, who, outcomes=outcomes)

    def attempt(request: Request) -> Response:
        who = signed_in(request)
        if who is None:
            return page("signed_out.html.j2", 401)
        with factory() as db:
            sub = _own_attempt(db, who, request.path_params["id"])
            if sub is None:
                return _not_found(page, who)
            place = queue.position(db, sub)
            result = _earned(db, course, sub)
        return page("attempt.html.j2", who=who, sub=sub, place=place, result=result,
                    title=EXERCISES[sub.notebook].title if sub.notebook in EXERCISES else sub.notebook)

    def feedback(request: Request) -> Response:
        who = signed_in(request)
        if who is None:
            return page("signed_out.html.j2", 401)
        with factory() as db:
            sub = _own_attempt(db, who, request.path_params["id"])
            if sub is None or sub.state not in ("graded", "failed") or sub.result is None:
                return _not_found(page, who)
            result = _earned(db, course, sub)
            links = [(f"{prefix}/attempts/{sub.id}", f"{sub.notebook}, attempt {sub.attempt}"),
                     (f"{prefix}/", "Back to your page")]
        return HTMLResponse(to_html(who.login, [result], links=links), headers=HEADERS)

    routes = [
        Route("/", home, methods=["GET"]),
        Route("/signin/{token}", signin_page, methods=["GET"]),
        Route("/signin", signin, methods=["POST"]),
        Route("/signout", signout, methods=["POST"]),
        Route("/submit", submit, methods=["POST"]),
        Route("/attempts/{id:int}", attempt, methods=["GET"]),
        Route("/attempts/{id:int}/feedback", feedback, methods=["GET"]),
        *instructor.routes(course, factory, clock=clock, secure_cookies=secure_cookies, prefix=prefix),
        *(hubsignin.routes(hub, course, factory, clock=clock, secure_cookies=secure_cookies, prefix=prefix)
          if hub is not None else []),
    ]
    return Starlette(routes=[Mount(prefix, routes=routes)] if prefix else routes)


def _prefix(prefix: str) -> str:
    """``prefix`` as a path with no slash at its end (``""`` for the root), or ``ValueError``.

    >>> _prefix("/services/jgrade/"), _prefix("/"), _prefix("")
    ('/services/jgrade', '', '')
    """
    prefix = prefix.rstrip("/")
    if prefix and (not prefix.startswith("/") or any(c in prefix for c in '?#"<>\\ ')):
        raise ValueError(f"the service's path must start with / and be a plain path, got {prefix!r}")
    return prefix


@dataclass(frozen=True)
class Outcome:
    """What became of one file of a hand-in."""

    #: The file's name as the browser sent it (shown back, escaped; never a path).
    name: str
    #: ``queued``; ``sent_again`` (the form was sent before: nothing new was handed in); or why it
    #: was not handed in: ``refused`` (not one of the course's notebooks), ``closed`` (past its
    #: deadline and late window), ``no_attempts``.
    kind: Literal["queued", "sent_again", "refused", "closed", "no_attempts"]
    notebook: str | None = None
    #: The attempt's id and number, when it is one.
    id: int | None = None
    attempt: int | None = None
    #: Why not, in a sentence for the student.
    why: str = ""
    #: The share its score loses, when it was handed in late.
    late_penalty: float | None = None


def _hand_in(factory: sessionmaker, course: Course, who: auth.SignedIn, files: list[UploadFile],
             now: float, form_key: str | None = None) -> list[dict]:
    """Receive each file, then queue it if an attempt of its notebook is left: one outcome a file.

    A form sent again (a reload of the answer page, Back then Forward, or a browser sending
    again a form that got no answer) hands in again none of the notebooks it handed in before
    under its ``form_key``: their outcomes are the hand-ins it made. One it had not handed in yet
    (the service stopped halfway through the form) is handed in now.
    """
    outcomes = []
    for f in files:
        got = uploads.receive(course.uploads, f.filename, f.file, max_bytes=course.settings.max_upload_bytes)
        if isinstance(got, uploads.Rejected):
            outcomes.append(Outcome(got.original_name, "refused", why=got.why))
            continue
        with factory() as db:
            earlier = queue.sent_with(db, who.student_id, got.notebook, form_key) if form_key is not None else None
            win = deadlines.window_of(db, who.student_id, got.notebook, course.settings.policy(got.notebook))
        if earlier is not None:  # before its deadline is looked at: it was handed in when it was sent first
            outcomes.append(_sent_again(course, got, queue.SentAgain(earlier.id, earlier.attempt)))
            continue
        if win.standing(now) == "closed":  # the same ``now`` the hand-in would be received at
            uploads.discard(course.uploads, got.folder)
            outcomes.append(Outcome(got.original_name, "closed", notebook=got.notebook,
                                    why=f"{got.notebook} is closed: its deadline was {_when(win.deadline)}" +
                                        (f" and its late window ended {_when(win.late_until)}"
                                         if win.late_until != win.deadline else "") +
                                        ". Ask your instructor if you need more time."))
            continue
        queued = queue.enqueue(factory, student_id=who.student_id, login=who.login, notebook=got.notebook,
                               policy=course.settings.policy(got.notebook), now=now, folder=got.folder,
                               original_name=got.original_name, content_hash=got.content_hash, size=got.size,
                               form_key=form_key)
        if isinstance(queued, queue.SentAgain):  # the same form, sent twice at once
            outcomes.append(_sent_again(course, got, queued))
            continue
        if isinstance(queued, queue.NoAttemptsLeft):
            uploads.discard(course.uploads, got.folder)
            nxt = queued.allowance.next_at
            outcomes.append(Outcome(got.original_name, "no_attempts", notebook=got.notebook,
                                    why=f"no attempt of {got.notebook} is left" +
                                        (f"; the next comes {_when(nxt, now)}" if nxt is not None else "")))
            continue
        outcomes.append(Outcome(got.original_name, "queued", notebook=got.notebook, id=queued.id, attempt=queued.attempt,
                                late_penalty=win.penalty if win.standing(now) == "late" else None))
    return outcomes


def _sent_again(course: Course, got: uploads.Received, earlier: queue.SentAgain) -> Outcome:
    """The outcome of a file its form handed in before: the copy just received is not kept."""
    uploads.discard(course.uploads, got.folder)
    return Outcome(got.original_name, "sent_again", notebook=got.notebook, id=earlier.id, attempt=earlier.attempt)


def _notebooks(factory: sessionmaker, course: Course, who: auth.SignedIn,
               now: float) -> list[standing.NotebookStanding]:
    """The signed-in student's page: per notebook its allowance, its attempts, which one counts."""
    with factory() as db:
        return standing.of_student(db, course.settings, who.student_id, now)


def _own_attempt(db, who: auth.SignedIn, raw_id) -> Submission | None:
    """The attempt ``raw_id`` when it is the signed-in student's; ``None`` otherwise, whether
    it is someone else's or none at all (so the answer tells nothing of other students)."""
    sub = db.get(Submission, int(raw_id))
    if sub is None or sub.student_id != who.student_id:
        return None
    return sub


def _result(sub: Submission) -> SubmissionResult | None:
    return SubmissionResult.from_json(json.loads(sub.result)) if sub.result else None


def _earned(db, course: Course, sub: Submission) -> SubmissionResult | None:
    """The attempt's result as it counts now: its late penalty, if any, taken off."""
    result = _result(sub)
    if result is None:
        return None
    win = deadlines.window_of(db, sub.student_id, sub.notebook, course.settings.policy(sub.notebook))
    return deadlines.earned(result, sub.received_at, win)


def _end(factory: sessionmaker, who: auth.SignedIn, now: float) -> None:
    with factory() as db:
        auth.end_session(db, who, now)


def _csrf_refused(page) -> Response:
    return page("message.html.j2", 403, title="Refused",
                text="The form did not carry this page's security token (it may be from an old tab, or from "
                     "another site). Open your page again and use its form.")


def _not_found(page, who) -> Response:
    return page("message.html.j2", 404, who, title="Not found", text="There is no such attempt of yours.")


def _when(at: float | None, now: float | None = None) -> str:
    """A moment for a student: the UTC time, and how far away when ``now`` is given.

    >>> _when(0.0), _when(600.0, 0.0)
    ('1970-01-01 00:00 UTC', '1970-01-01 00:10 UTC (in 10 min)')
    """
    if at is None:
        return "–"
    text = datetime.fromtimestamp(at, timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    if now is None:
        return text
    minutes = max(0, round((at - now) / 60))
    away = f"in {minutes} min" if minutes < 120 else f"in {minutes / 60:.1f} h"
    return f"{text} ({away})"


def _ordinal(n: int) -> str:
    """A place in the queue in words.

    >>> [_ordinal(n) for n in (1, 2, 3, 4, 11, 12, 13, 21, 22, 23, 101, 111)]
    ['1st', '2nd', '3rd', '4th', '11th', '12th', '13th', '21st', '22nd', '23rd', '101st', '111th']
    """
    suffix = "th" if n % 100 in (11, 12, 13) else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def _duration(seconds: float) -> str:
    """A refill period in words.

    >>> _duration(1800), _duration(3600), _duration(5400), _duration(86400)
    ('30 min', '1 h', '1.5 h', '24 h')
    """
    if seconds < 3600:
        return f"{seconds / 60:g} min"
    return f"{seconds / 3600:g} h"
