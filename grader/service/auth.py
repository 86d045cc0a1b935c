"""Who is asking: sign-in links, sessions, and the CSRF token of a session's forms.

Every token is ``secrets.token_urlsafe`` (256 bits) and the database keeps only its SHA-256, so
a copy of the database signs no one in. A sign-in link works until it expires (a student may
sign in from a second machine with it); a session lasts ``Settings.session_seconds``. The cookie
is HttpOnly (no script reads it) and SameSite=Lax (no other site's form sends it); each session
has a CSRF token of its own, which every form carries and every POST must give back.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
from dataclasses import dataclass

from sqlalchemy import delete, select
from sqlalchemy.orm import Session

from grader.service.models import AuditEvent, Instructor, SignInLink, Student, WebSession

COOKIE = "jgrade_session"


def new_token() -> str:
    """A fresh random token (43 URL-safe characters)."""
    return secrets.token_urlsafe(32)


def digest(token: str) -> str:
    """What the database keeps of ``token``: its SHA-256, in hex.

    >>> len(digest("x")), digest("x") == digest("x")
    (64, True)
    """
    return hashlib.sha256(token.encode("utf-8", "surrogatepass")).hexdigest()


@dataclass(frozen=True)
class SignedIn:
    """The student a request comes from, and the CSRF token their forms carry."""

    student_id: int
    login: str
    name: str
    csrf: str
    session_id: int


def issue_link(db: Session, student: Student, now: float, lifetime: float) -> str:
    """A new sign-in token for ``student``, valid for ``lifetime`` seconds (the caller commits)."""
    token = new_token()
    db.add(SignInLink(student_id=student.id, token_hash=digest(token), created_at=now, expires_at=now + lifetime))
    return token


def link_student(db: Session, token: str, now: float) -> Student | None:
    """The student a sign-in token is for, or ``None`` for an unknown or expired one."""
    link = db.scalar(select(SignInLink).where(SignInLink.token_hash == digest(token)))
    if link is None or link.expires_at <= now:
        return None
    return db.get(Student, link.student_id)


def start_session(db: Session, student: Student, now: float, lifetime: float) -> str:
    """Sign ``student`` in: a new session, committed; returns the cookie's token."""
    token = new_token()
    db.execute(delete(WebSession).where(WebSession.expires_at <= now))  # the expired ones of everyone
    db.add(WebSession(student_id=student.id, token_hash=digest(token), csrf=new_token(), created_at=now,
                      expires_at=now + lifetime))
    db.add(AuditEvent(at=now, actor=student.login, action="sign_in", student_id=student.id))
    db.commit()
    return token


def set_session_cookie(response, cookie: str, *, seconds: float, secure: bool, path: str) -> None:
    """Put the session ``cookie`` on ``response``: the one cookie every sign-in sets (a link's, an
    instructor's, the Hub's), HttpOnly, SameSite=Lax, under the service's ``path``, Secure over HTTPS."""
    response.set_cookie(COOKIE, cookie, max_age=int(seconds), httponly=True, samesite="lax", secure=secure, path=path)


def signed_in(db: Session, cookie: str | None, now: float) -> SignedIn | None:
    """Who holds the session cookie ``cookie``, or ``None`` (no cookie, unknown, expired)."""
    if not cookie or len(cookie) > 200:
        return None
    row = db.scalar(select(WebSession).where(WebSession.token_hash == digest(cookie)))
    if row is None or row.expires_at <= now:
        return None
    return SignedIn(row.student_id, row.student.login, row.student.name, row.csrf, row.id)


def end_session(db: Session, who: SignedIn, now: float) -> None:
    """Sign out: the session is deleted (its cookie signs no one in again), committed."""
    db.execute(delete(WebSession).where(WebSession.id == who.session_id))
    db.add(AuditEvent(at=now, actor=who.login, action="sign_out", student_id=who.student_id))
    db.commit()


def csrf_ok(who: SignedIn, given: object) -> bool:
    """Whether a form's ``given`` CSRF token is the session's (compared in constant time)."""
    return isinstance(given, str) and hmac.compare_digest(given.encode(), who.csrf.encode())


def is_instructor(db: Session, student_id: int) -> bool:
    """Whether the person ``student_id`` has the instructor's role (``jgrade serve instructors add``)."""
    return db.get(Instructor, student_id) is not None


def instructor_signed_in(db: Session, cookie: str | None, now: float) -> SignedIn | None:
    """The instructor who holds the session cookie ``cookie``; ``None`` for a student, and for nobody."""
    who = signed_in(db, cookie, now)
    return who if who is not None and is_instructor(db, who.student_id) else None
