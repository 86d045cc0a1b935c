"""The service's database: students, sign-in links, sessions, the submissions (the queue), grants, audit.

SQLAlchemy 2.x ORM, and nothing but: no SQL text, no dialect's own types, so the same models
serve SQLite (the default, ``DIR/service.sqlite``) and PostgreSQL. Times are seconds since the
epoch (floats): the same on every database, and easy to drive from a test's clock. The schema
is made by Alembic (``migrations/``), never by ``create_all``; :func:`open_database` upgrades a
database to the newest revision before anything reads it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from sqlalchemy import Boolean, Float, ForeignKey, Integer, String, Text, UniqueConstraint, create_engine, event
from sqlalchemy.engine import Engine, make_url
from sqlalchemy.exc import ArgumentError
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship, sessionmaker

#: A submission's states: waiting, held by a worker, graded (``result`` set), or given up on
#: (the grader itself failed on it ``MAX_TRIES`` times; it costs the student no attempt).
State = Literal["queued", "grading", "graded", "failed"]
STATES = ("queued", "grading", "graded", "failed")


class Base(DeclarativeBase):
    pass


class Student(Base):
    __tablename__ = "students"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    #: The student's id everywhere the grader writes (results folder, seeds): checked by ``untrusted.clashing_id``.
    login: Mapped[str] = mapped_column(String(200), unique=True, nullable=False)
    name: Mapped[str] = mapped_column(String(200), nullable=False, default="")
    created_at: Mapped[float] = mapped_column(Float, nullable=False)

    submissions: Mapped[list[Submission]] = relationship(back_populates="student")


class SignInLink(Base):
    """A sign-in link's token, stored only as its SHA-256, until ``expires_at``."""

    __tablename__ = "sign_in_links"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    student_id: Mapped[int] = mapped_column(ForeignKey("students.id"), nullable=False, index=True)
    token_hash: Mapped[str] = mapped_column(String(64), unique=True, nullable=False)
    created_at: Mapped[float] = mapped_column(Float, nullable=False)
    expires_at: Mapped[float] = mapped_column(Float, nullable=False)


class WebSession(Base):
    """A signed-in browser: the cookie's token as its SHA-256, and the CSRF token of its forms."""

    __tablename__ = "sessions"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    student_id: Mapped[int] = mapped_column(ForeignKey("students.id"), nullable=False, index=True)
    token_hash: Mapped[str] = mapped_column(String(64), unique=True, nullable=False)
    csrf: Mapped[str] = mapped_column(String(64), nullable=False)
    created_at: Mapped[float] = mapped_column(Float, nullable=False)
    expires_at: Mapped[float] = mapped_column(Float, nullable=False)

    student: Mapped[Student] = relationship()


class Submission(Base):
    """One hand-in of one notebook: an attempt, and its place in the queue.

    The file is ``DIR/uploads/<folder>/<notebook>.ipynb``, both names made by the server
    (``folder`` a uuid); ``original_name`` is what the student's browser called it, kept only
    to show back to them.
    """

    __tablename__ = "submissions"
    __table_args__ = (UniqueConstraint("student_id", "notebook", "attempt"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    student_id: Mapped[int] = mapped_column(ForeignKey("students.id"), nullable=False, index=True)
    notebook: Mapped[str] = mapped_column(String(100), nullable=False)
    #: 1, 2, ... per student and notebook: the grader's ``Options.attempt`` (its own hidden cases).
    attempt: Mapped[int] = mapped_column(Integer, nullable=False)
    state: Mapped[str] = mapped_column(String(20), nullable=False, index=True, default="queued")
    folder: Mapped[str] = mapped_column(String(36), unique=True, nullable=False)
    original_name: Mapped[str] = mapped_column(String(300), nullable=False, default="")
    content_hash: Mapped[str] = mapped_column(String(64), nullable=False)
    size: Mapped[int] = mapped_column(Integer, nullable=False)
    received_at: Mapped[float] = mapped_column(Float, nullable=False)
    claimed_at: Mapped[float | None] = mapped_column(Float, nullable=True)
    graded_at: Mapped[float | None] = mapped_column(Float, nullable=True)
    worker: Mapped[str | None] = mapped_column(String(100), nullable=True)
    #: Times a worker took it up (a worker killed with the service, a grader failure).
    tries: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    score: Mapped[float | None] = mapped_column(Float, nullable=True)
    max_score: Mapped[float | None] = mapped_column(Float, nullable=True)
    #: ``SubmissionResult.to_json()``, as text; set in the same transaction as ``state = "graded"``.
    result: Mapped[str | None] = mapped_column(Text, nullable=True)
    #: Whether ``DIR/results`` shows what this hand-in now means (``publish``); redone at start when not.
    published: Mapped[bool] = mapped_column(Boolean, nullable=False, default=False)
    #: The random key of the form it came with (a fresh one each time the page is drawn): the same form
    #: sent again (a reload of the answer, Back then Forward) finds its hand-ins and hands nothing in again.
    form_key: Mapped[str | None] = mapped_column(String(64), nullable=True, index=True)

    student: Mapped[Student] = relationship(back_populates="submissions")


class Grant(Base):
    """Attempts an instructor gave one student on top of a notebook's bucket, or time after its
    deadline (``seconds``: the student's deadline and late window move that much later), or both."""

    __tablename__ = "grants"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    student_id: Mapped[int] = mapped_column(ForeignKey("students.id"), nullable=False, index=True)
    notebook: Mapped[str] = mapped_column(String(100), nullable=False)
    attempts: Mapped[int] = mapped_column(Integer, nullable=False)
    seconds: Mapped[float] = mapped_column(Float, nullable=False, default=0.0, server_default="0")
    reason: Mapped[str] = mapped_column(String(500), nullable=False, default="")
    created_at: Mapped[float] = mapped_column(Float, nullable=False)


class AuditEvent(Base):
    """One line of the audit log: a student added, a sign-in, a hand-in, a grade."""

    __tablename__ = "audit"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    at: Mapped[float] = mapped_column(Float, nullable=False, index=True)
    #: Who did it: a student's login, ``"instructor"`` or ``"service"``.
    actor: Mapped[str] = mapped_column(String(200), nullable=False)
    action: Mapped[str] = mapped_column(String(50), nullable=False)
    student_id: Mapped[int | None] = mapped_column(ForeignKey("students.id"), nullable=True)
    submission_id: Mapped[int | None] = mapped_column(ForeignKey("submissions.id"), nullable=True)
    detail: Mapped[str] = mapped_column(Text, nullable=False, default="")


def database_url(course: Path) -> str:
    """The default database of a course: ``DIR/service.sqlite``."""
    return f"sqlite:///{Path(course).resolve() / 'service.sqlite'}"


def database_for(course: Path, database: str | None) -> str:
    """The database ``jgrade serve --database`` names, else the course's own SQLite file.

    ``ValueError`` for a URL that is neither ``sqlite:///FILE`` nor ``postgresql://...``:

    >>> database_for(Path("/c"), "mysql://u@h/db")
    Traceback (most recent call last):
    ...
    ValueError: --database: expected postgresql://USER@HOST/DATABASE or sqlite:///FILE, got 'mysql://u@h/db'
    """
    if database is None:
        return database_url(course)
    try:
        backend = make_url(database).get_backend_name()
    except ArgumentError:
        backend = None
    if backend not in ("postgresql", "sqlite"):
        raise ValueError(f"--database: expected postgresql://USER@HOST/DATABASE or sqlite:///FILE, got "
                         f"{shown(database)!r}")
    return database


def shown(url: str) -> str:
    """``url`` with any password hidden, to print."""
    try:
        return make_url(url).render_as_string(hide_password=True)
    except ArgumentError:
        return url.split("@")[-1]


def engine_for(url: str) -> Engine:
    """An engine for ``url``; a SQLite one waits for the file's lock, in WAL mode, every commit on disk.

    ``postgresql://`` is driven by psycopg 3 (``postgresql+psycopg``, the ``service`` extra's driver),
    whichever driver this SQLAlchemy takes by default. The SQLite connection's settings are the
    only statements written here, and only for SQLite: everything else goes through the ORM, the
    same on PostgreSQL.
    """
    parsed = make_url(url)
    if parsed.get_backend_name() == "postgresql":
        if parsed.drivername == "postgresql":
            parsed = parsed.set(drivername="postgresql+psycopg")
        return create_engine(parsed, pool_pre_ping=True)
    if parsed.get_backend_name() != "sqlite":
        return create_engine(parsed, pool_pre_ping=True)
    engine = create_engine(url, connect_args={"timeout": 60, "check_same_thread": False})

    @event.listens_for(engine, "connect")
    def _sqlite_pragmas(dbapi_connection, _record):
        dbapi_connection.isolation_level = None  # SQLAlchemy begins each transaction itself, below
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute("PRAGMA synchronous=FULL")
        cursor.execute("PRAGMA foreign_keys=ON")
        cursor.close()

    @event.listens_for(engine, "begin")
    def _write_lock_first(connection):
        # SQLAlchemy's recipe for pysqlite: a transaction that reads and then writes (a claim, a
        # hand-in) takes the write lock at its start, so it waits its turn instead of failing
        # with "database is locked" when another process wrote since it read
        connection.exec_driver_sql("BEGIN IMMEDIATE")

    return engine


def open_database(url: str) -> sessionmaker:
    """Upgrade the database at ``url`` to the newest revision (a fresh one is created), and
    return a session factory for it."""
    from grader.service import migrations

    engine = engine_for(url)
    migrations.upgrade(engine)
    return sessionmaker(engine, expire_on_commit=False)


class Instructor(Base):
    """The instructor's role: a row of ``students`` (signed in with a link, as a student is) who may
    open the instructor's pages (``instructor.py``). Added by ``jgrade serve instructors add``."""

    __tablename__ = "instructors"

    student_id: Mapped[int] = mapped_column(ForeignKey("students.id"), primary_key=True)
    created_at: Mapped[float] = mapped_column(Float, nullable=False)
