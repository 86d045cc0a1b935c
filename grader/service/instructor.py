"""The instructor's pages: the class live, any student's attempts, grants, regrades, the audit log, exports.

==========================================  =====  ===================================================
``/instructor/signin/{token}``              GET    an instructor's sign-in link: a button that signs in
``/instructor/signin``                      POST   sign in with an instructor's link: a session cookie
``/instructor/``                            GET    the class, live: ``report.class_report`` of ``DIR/results``
``/instructor/students/{id}``               GET    one student: every attempt, attempts left, grants
``/instructor/attempts/{id}/feedback``      GET    any attempt's feedback page (``feedback.to_html``)
``/instructor/grants``                      GET    every grant, with who gave it
``/instructor/grants``                      POST   grant one student more attempts of a notebook (CSRF)
``/instructor/regrade``                     POST   queue again one student's notebook, or everything (CSRF)
``/instructor/audit``                       GET    the audit log, newest first, ``AUDIT_PAGE`` lines a page
``/instructor/export/{format}``             GET    ``jgrade export``'s formats of ``DIR/results``, as downloads
==========================================  =====  ===================================================

An instructor is a person with a sign-in row (``students``) and the instructor's role
(``models.Instructor``, given by ``jgrade serve instructors add``). To a student and to nobody,
every instructor page but the sign-in ones answers exactly as a page that does not exist does
(404, Starlette's own "Not Found"): a 403 would say there is something here to get into; the
student side answers another student's attempt the same way. The sign-in pages take an
instructor's token only (a student's is "not found" there too). Every POST carries the
session's CSRF token; every grant and regrade, as every sign-in, is in the audit log under the
instructor's login. The numbers of the class page are ``jgrade report``'s, computed by the same
function from the same gradebook; the exports are ``jgrade export``'s functions.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from datetime import datetime, timezone

from sqlalchemy import func, select, update
from sqlalchemy.orm import sessionmaker
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import HTMLResponse, RedirectResponse, Response
from starlette.routing import Route

from exercises.catalog import EXERCISES

from grader.outputs import export
from grader.outputs.feedback import to_html
from grader.outputs.gradebook import latest_results
from grader.outputs.report import class_report
from grader.results import SubmissionResult
from grader.service import auth, deadlines, publish, queue, standing
from grader.service.course import Course
from grader.service.models import AuditEvent, Grant, Instructor, Student, Submission
from grader.untrusted import one_line

#: Lines of the audit log on one page.
AUDIT_PAGE = 50
#: The most attempts one grant may give (a typo of 100 is refused, not granted).
MAX_GRANT = 20
#: The most time one grant gives after a deadline (hours).
MAX_GRANT_HOURS = 24 * 60
#: The most common mistakes shown on the class page.
MISTAKES_SHOWN = 10
#: Each export's file name and media type.
DOWNLOADS = {"canvas": ("export-canvas.csv", "text/csv; charset=utf-8"),
             "csv": ("export-csv.csv", "text/csv; charset=utf-8"),
             "jsonl": ("export-jsonl.jsonl", "application/x-ndjson; charset=utf-8")}


def routes(course: Course, factory: sessionmaker, *, clock, secure_cookies: bool = False, prefix: str = "") -> list[Route]:
    """The instructor's routes, for ``app.create_app`` to serve beside the students'."""
    from grader.service.app import HEADERS, TEMPLATES, _when  # app imports this module: at call time

    def page(template: str, status: int = 200, who: auth.SignedIn | None = None, **context) -> HTMLResponse:
        text = TEMPLATES.get_template(template).render(who=who, when=_when, base=prefix, **context)
        return HTMLResponse(text, status_code=status, headers=HEADERS)

    def instructor(request: Request) -> auth.SignedIn:
        """The instructor signed in, or the very answer a missing page gets."""
        with factory() as db:
            who = auth.instructor_signed_in(db, request.cookies.get(auth.COOKIE), clock())
        if who is None:
            raise HTTPException(status_code=404)
        return who

    async def form_of(request: Request, who: auth.SignedIn):
        """A small form whose CSRF token is the instructor's session's; ``None`` otherwise."""
        length = request.headers.get("content-length")
        if length is None or not length.isdigit() or int(length) > 8192:
            return None
        try:
            form = await request.form(max_files=0, max_fields=8, max_part_size=2048)
        except HTTPException:
            return None
        return form if auth.csrf_ok(who, form.get("csrf")) else None

    def refused() -> Response:
        return page("message.html.j2", 403, title="Refused",
                    text="The form did not carry this page's security token (it may be from an old tab, or from "
                         "another site). Open the page again and use its form.")

    def no_link() -> Response:
        return page("message.html.j2", 404, title="This sign-in link does not work",
                    text="It has expired, was never issued, or is not an instructor's. Run jgrade serve "
                         "instructors add again for a new one.")

    def signin_page(request: Request) -> Response:
        token = request.path_params["token"]
        with factory() as db:
            person = auth.link_student(db, token, clock())
            if person is None or not auth.is_instructor(db, person.id):
                return no_link()
        return page("instructor_signin.html.j2", token=token, name=person.name or person.login)

    async def signin(request: Request) -> Response:
        length = request.headers.get("content-length")
        if length is None or not length.isdigit() or int(length) > 4096:
            return no_link()
        try:
            form = await request.form(max_files=0, max_fields=5, max_part_size=1024)
        except HTTPException:
            return no_link()
        token = form.get("token")
        if not isinstance(token, str):
            return no_link()

        def start() -> str | None:
            with factory() as db:
                person = auth.link_student(db, token, clock())
                if person is None or not auth.is_instructor(db, person.id):
                    return None
                return auth.start_session(db, person, clock(), course.settings.session_seconds)

        cookie = await run_in_threadpool(start)
        if cookie is None:
            return no_link()
        response = RedirectResponse(f"{prefix}/instructor/", status_code=303, headers=HEADERS)
        auth.set_session_cookie(response, cookie, seconds=course.settings.session_seconds,
                                secure=secure_cookies or request.url.scheme == "https", path=prefix + "/")
        return response

    def class_page(request: Request) -> Response:
        who = instructor(request)
        results = _results(course)
        with factory() as db:
            people = _students(db)
            used = Counter(db.execute(select(Submission.student_id, Submission.notebook).where(
                Submission.state != "failed")).all())
            waiting = db.scalar(select(func.count()).select_from(Submission).where(
                Submission.state.in_(("queued", "grading")))) or 0
        data = class_report(results, made_at=_when(clock()), source="results", roster=[p.login for p in people])
        ids = {p.login: p.id for p in people}
        attempts = {(p.login, name): used[(p.id, name)] for p in people for name in EXERCISES}
        return page("instructor_class.html.j2", who=who, data=data, ids=ids, attempts=attempts, waiting=waiting,
                    notebooks=list(EXERCISES), mistakes=data["mistakes"][:MISTAKES_SHOWN], formats=DOWNLOADS)

    def student_page(request: Request) -> Response:
        who = instructor(request)
        now = clock()
        with factory() as db:
            person = db.get(Student, request.path_params["id"])
            if person is None or auth.is_instructor(db, person.id):
                raise HTTPException(status_code=404)
            rows = standing.of_student(db, course.settings, person.id, now)
        return page("instructor_student.html.j2", who=who, person=person, notebooks=rows, now=now,
                    max_grant=MAX_GRANT, max_grant_hours=MAX_GRANT_HOURS)

    def feedback(request: Request) -> Response:
        instructor(request)
        with factory() as db:
            sub = db.get(Submission, request.path_params["id"])
            if sub is None or sub.state not in ("graded", "failed") or sub.result is None:
                raise HTTPException(status_code=404)
            login = sub.student.login
            win = deadlines.window_of(db, sub.student_id, sub.notebook, course.settings.policy(sub.notebook))
            result = deadlines.earned(SubmissionResult.from_json(json.loads(sub.result)), sub.received_at, win)
            links = [(f"{prefix}/instructor/students/{sub.student_id}", f"{login}'s attempts"),
                     (f"{prefix}/instructor/", "The class")]
        return HTMLResponse(to_html(login, [result], links=links), headers=HEADERS)

    def grants_page(request: Request) -> Response:
        who = instructor(request)
        with factory() as db:
            rows = db.execute(select(Grant, Student.login, Student.id).join(Student, Grant.student_id == Student.id)
                              .order_by(Grant.id.desc())).all()
            by = {}
            for event in db.scalars(select(AuditEvent).where(AuditEvent.action == "grant")):
                by[json.loads(event.detail or "{}").get("grant")] = event.actor
        return page("instructor_grants.html.j2", who=who, rows=[(g, login, sid, by.get(g.id, "?"))
                                                                 for g, login, sid in rows])

    async def grant(request: Request) -> Response:
        who = await run_in_threadpool(instructor, request)
        form = await form_of(request, who)
        if form is None:
            return refused()
        notebook, raw_student = form.get("notebook"), form.get("student")
        raw_n, raw_hours = form.get("attempts") or "0", form.get("hours") or "0"
        reason = one_line(str(form.get("reason") or "").strip(), 500)
        if notebook not in EXERCISES or not _whole(raw_student) or not _whole(raw_n) or not _whole(raw_hours) or \
                not 0 <= int(raw_n) <= MAX_GRANT or not 0 <= int(raw_hours) <= MAX_GRANT_HOURS or \
                int(raw_n) + int(raw_hours) == 0:
            return page("message.html.j2", 400, who, title="Nothing granted",
                        text=f"A grant is one student, one of the course's notebooks, and 1 to {MAX_GRANT} attempts "
                             f"or 1 to {MAX_GRANT_HOURS} hours after the deadline, or both.")
        hours = int(raw_hours)

        def give() -> int | None:
            now = clock()
            with factory() as db, db.begin():
                person = db.get(Student, int(raw_student))
                if person is None or db.get(Instructor, person.id) is not None:
                    return None
                row = Grant(student_id=person.id, notebook=notebook, attempts=int(raw_n), seconds=3600.0 * hours,
                            reason=reason, created_at=now)
                db.add(row)
                db.flush()
                db.add(AuditEvent(at=now, actor=who.login, action="grant", student_id=person.id, detail=json.dumps(
                    {"grant": row.id, "notebook": notebook, "attempts": int(raw_n), "hours": hours,
                     "reason": reason})))
                if hours:  # a late attempt may be on time now: written again, at the next start if not now
                    db.execute(update(Submission).where(Submission.student_id == person.id,
                                                        Submission.notebook == notebook,
                                                        Submission.state == "graded").values(published=False))
                return person.id

        sid = await run_in_threadpool(give)
        if sid is None:
            return page("message.html.j2", 400, who, title="Nothing granted", text="There is no such student.")
        if hours:
            await run_in_threadpool(publish.publish, factory, course.folder, course.secret, course.settings, sid,
                                    notebook)
        return RedirectResponse(f"{prefix}/instructor/students/{sid}", status_code=303, headers=HEADERS)

    async def regrade(request: Request) -> Response:
        who = await run_in_threadpool(instructor, request)
        form = await form_of(request, who)
        if form is None:
            return refused()
        raw_student, notebook = form.get("student") or None, form.get("notebook") or None
        if (raw_student is not None and not _whole(raw_student)) or \
                (notebook is not None and (notebook not in EXERCISES or raw_student is None)):
            return page("message.html.j2", 400, who, title="Nothing regraded",
                        text="A regrade is one student's notebook, one student's every notebook, or everything.")
        student_id = int(raw_student) if raw_student is not None else None

        def requeue() -> bool:
            if student_id is not None:
                with factory() as db:
                    if db.get(Student, student_id) is None or auth.is_instructor(db, student_id):
                        return False
            queue.regrade(factory, actor=who.login, now=clock(), student_id=student_id, notebook=notebook)
            return True

        if not await run_in_threadpool(requeue):
            return page("message.html.j2", 400, who, title="Nothing regraded", text="There is no such student.")
        # back to the page the form was on, which shows them queued (the audit log names each)
        back = f"{prefix}/instructor/students/{student_id}" if student_id is not None else f"{prefix}/instructor/"
        return RedirectResponse(back, status_code=303, headers=HEADERS)

    def audit(request: Request) -> Response:
        who = instructor(request)
        raw = request.query_params.get("page", "1")
        number = int(raw) if raw.isdigit() and 0 < int(raw) < 10**9 else 1
        with factory() as db:
            total = db.scalar(select(func.count()).select_from(AuditEvent)) or 0
            events = db.scalars(select(AuditEvent).order_by(AuditEvent.at.desc(), AuditEvent.id.desc())
                                .offset((number - 1) * AUDIT_PAGE).limit(AUDIT_PAGE)).all()
            logins = dict(db.execute(select(Student.id, Student.login)).all())
            staff = set(db.scalars(select(Student.login).join(Instructor, Instructor.student_id == Student.id)))
        pages = max(1, math.ceil(total / AUDIT_PAGE))
        return page("instructor_audit.html.j2", who=who, events=events, logins=logins, number=number, pages=pages,
                    total=total, stamp=_stamp, staff=staff)

    def download(request: Request) -> Response:
        instructor(request)
        fmt = request.path_params["format"]
        if fmt not in DOWNLOADS:
            raise HTTPException(status_code=404)
        text = {"canvas": export.canvas, "csv": export.flat_csv, "jsonl": export.jsonl}[fmt](_results(course))
        name, media = DOWNLOADS[fmt]
        return Response(text, media_type=media,
                        headers={**HEADERS, "Content-Disposition": f'attachment; filename="{name}"'})

    return [
        Route("/instructor/signin/{token}", signin_page, methods=["GET"]),
        Route("/instructor/signin", signin, methods=["POST"]),
        Route("/instructor/", class_page, methods=["GET"]),
        Route("/instructor/students/{id:int}", student_page, methods=["GET"]),
        Route("/instructor/attempts/{id:int}/feedback", feedback, methods=["GET"]),
        Route("/instructor/grants", grants_page, methods=["GET"]),
        Route("/instructor/grants", grant, methods=["POST"]),
        Route("/instructor/regrade", regrade, methods=["POST"]),
        Route("/instructor/audit", audit, methods=["GET"]),
        Route("/instructor/export/{format}", download, methods=["GET"]),
    ]


def _results(course: Course) -> list[SubmissionResult]:
    """The counted results, as ``jgrade report`` and ``export`` read them; none before the first grade."""
    try:
        return latest_results(course.results)
    except FileNotFoundError:
        return []


def _students(db) -> list[Student]:
    """The course's students: every sign-in row but the instructors'."""
    return list(db.scalars(select(Student).where(Student.id.not_in(select(Instructor.student_id)))
                           .order_by(Student.login)))


def _whole(raw: object) -> bool:
    """Whether a form's field is a whole number of a few digits.

    >>> _whole("12"), _whole("-1"), _whole("1e3"), _whole(None)
    (True, False, False, False)
    """
    return isinstance(raw, str) and raw.isascii() and raw.isdigit() and len(raw) <= 9


def _stamp(at: float) -> str:
    """A moment of the audit log, to the second.

    >>> _stamp(61.0)
    '1970-01-01 00:01:01 UTC'
    """
    return datetime.fromtimestamp(at, timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
