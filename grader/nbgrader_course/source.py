"""``jgrade nbgrader source``: the source notebooks from which ``nbgrader generate_assignment``
makes the student version, and the course's ``nbgrader_config.py``.

Each answer cell keeps its function's signature and docstring; its body holds the reference's
answer between nbgrader's solution markers (``### BEGIN SOLUTION`` / ``### END SOLUTION``).
nbgrader replaces what is between the markers by its code stub, so with the stub set in the
course's config (``raise NotImplementedError``) the released notebook is cell for cell the one
``jgrade release`` writes. Every notebook is an assignment of its own, named after it:
``source/01_rigid_motion/01_rigid_motion.ipynb``.

The config also holds what ``nbgrader release_assignment`` needs before it releases anything: the
course's id (``CourseDirectory.course_id``; without it nbgrader stops with "No course id
specified") and its exchange folder (``Exchange.root``; without it nbgrader creates and uses
``/usr/local/share/nbgrader/exchange``, which every course on the machine shares). The config is
written only when the course has none; otherwise the lines it lacks are printed, to add by hand.
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

from exercises.spec import Exercise

from grader.course import cells, solve

#: What nbgrader puts between an answer's signature and docstring and the next cell: the line
#: every released answer cell ends with.
CODE_STUB = "raise NotImplementedError"

#: The exchange folder's mode. Everyone reads, writes and enters it (nbgrader's
#: ``release_assignment`` asks for ``rwxrwxrwx``), and, as in ``/tmp``, only an entry's owner may
#: rename or remove it, so no student can move the course's folder aside and put one of their own
#: in its place (nbgrader compares only the ``rwx`` bits, and leaves this one as it is).
EXCHANGE_MODE = 0o1777

#: An id nbgrader can use as a folder's name in the exchange.
_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,127}")

BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"


def stub_line() -> str:
    return f"c.ClearSolutions.code_stub = {{'python': {CODE_STUB!r}}}"


def course_id_line(course_id: str) -> str:
    return f"c.CourseDirectory.course_id = {course_id!r}"


def exchange_line(exchange: Path) -> str:
    return f"c.Exchange.root = {str(exchange)!r}"


def config_text(course_id: str, exchange: Path) -> str:
    """The course's ``nbgrader_config.py``: the code stub, the course's id and its exchange folder."""
    return "\n".join([
        "# nbgrader settings for the Jacobian course (written by `jgrade nbgrader source`).",
        "c = get_config()  # noqa: F821 - nbgrader's config loader defines it",
        "",
        "# An answer cell keeps its function's signature and docstring: only the body between the solution",
        "# markers is replaced, by the line the course's released notebooks end each answer with.",
        stub_line(),
        "",
        "# What nbgrader release_assignment and collect, and the students' fetch and submit, need: the",
        "# course's id (its folder's name in the exchange) and the exchange folder. On a shared JupyterHub",
        "# the exchange is a folder every student's server reaches, named in the students' config too.",
        course_id_line(course_id),
        exchange_line(exchange),
        "",
    ])


def default_course_id(course: Path) -> str:
    """The course folder's name made into an nbgrader course id: letters, digits, ``_``, ``.`` and
    ``-``, starting with a letter or a digit (the id is a folder's name in the exchange).

    Examples
    --------
    >>> default_course_id(Path("/home/ada/Robotics 2026 (spring)"))
    'Robotics-2026-spring'
    >>> default_course_id(Path("/"))
    'course'
    """
    name = re.sub(r"[^A-Za-z0-9_.-]+", "-", Path(course).name).strip("-_.")[:128]
    return name if _ID.fullmatch(name) else "course"


def check_course_id(course_id: str) -> str:
    """``course_id`` when nbgrader can use it as a folder's name in the exchange; :class:`SourceError` if not."""
    if not _ID.fullmatch(course_id):
        raise SourceError(f"--course-id: expected letters, digits, '_', '.' or '-', starting with a letter or a "
                          f"digit, at most 128 characters; got {course_id!r}")
    return course_id


class SourceError(ValueError):
    """A course notebook cannot be turned into an nbgrader source notebook (an answer cell that
    does not end with the stub line), or a course id nbgrader cannot use."""


def source_notebook(nb, exercise: Exercise):
    """``nb`` refreshed as a release is, each answer cell's stub line replaced by the reference's
    answer between nbgrader's solution markers.

    Raises :class:`SourceError` when an answer cell does not end with ``    raise NotImplementedError``.
    """
    nb = cells.refresh(nb, exercise)
    defined = set(solve.GIVEN)
    for cell in nb.cells:
        if cells.role(cell) != "answer":
            continue
        name = cells.function_of(cell)
        lines = cell.source.rstrip().splitlines()
        if not lines or lines[-1] != f"    {CODE_STUB}":
            raise SourceError(f"{exercise.name}: the answer cell of {name} does not end with "
                              f"'    {CODE_STUB}', the line nbgrader's solution region takes the place of")
        region = solve.solution_region(name, defined | {name}).rstrip("\n")
        closing = END if "\n\n# What " in region else f"    {END}"  # after top-level helpers: at the margin
        cell.source = "\n".join([*lines[:-1], f"    {BEGIN}", region, closing])
        defined.add(name)
    return nb


def main(*, course: Path, source: Path = cells.NOTEBOOKS_DIR, course_id: str | None = None,
         exchange: Path | None = None, stream=sys.stdout) -> int:
    """Write ``course/source/<notebook>/<notebook>.ipynb`` for the six notebooks, and
    ``course/nbgrader_config.py`` when the course has none; otherwise print the lines it lacks.

    ``course_id`` defaults to the course folder's name made into an id (:func:`default_course_id`),
    ``exchange`` to ``course/exchange``. The exchange folder the config is to name is created
    with :data:`EXCHANGE_MODE` when it is not there. Exit status 0; 1 when that folder could not
    be created (everything else is written); 2 for a usage error.
    """
    course = Path(course)
    asked = {"CourseDirectory.course_id": course_id is not None, "Exchange.root": exchange is not None}
    try:
        course_id = default_course_id(course.resolve()) if course_id is None else check_course_id(course_id)
    except SourceError as exc:
        print(f"jgrade nbgrader source: {exc}", file=sys.stderr)
        return 2
    exchange = Path(exchange if exchange is not None else course / "exchange").expanduser().resolve()
    written = 0
    for path, exercise in cells.course_notebooks(source):
        try:
            nb = source_notebook(cells.read(path), exercise)
        except SourceError as exc:
            print(f"jgrade nbgrader source: {exc}", file=sys.stderr)
            return 2
        cells.write(nb, course / "source" / exercise.name / path.name)
        written += 1
    print(f"wrote {written} source notebooks to {course / 'source'} (one assignment per notebook)", file=stream)
    config = course / "nbgrader_config.py"
    if not config.exists():
        config.write_text(config_text(course_id, exchange), encoding="utf-8")
        print(f"wrote {config}: nbgrader's code stub for the answer cells, the course id {course_id!r} and the "
              f"exchange folder {exchange}", file=stream)
        return _make_exchange(exchange, stream)
    have = config.read_text(encoding="utf-8", errors="replace")
    lacking = [(line, why) for setting, line, why in [
        ("ClearSolutions.code_stub", stub_line(), "the released answer cells end as jgrade's do"),
        ("CourseDirectory.course_id", course_id_line(course_id), "nbgrader release_assignment needs the course's id"),
        ("Exchange.root", exchange_line(exchange), "the exchange folder, which every student's server reaches"),
    ] if setting not in have]
    for setting, option in (("CourseDirectory.course_id", "--course-id"), ("Exchange.root", "--exchange")):
        if asked[setting] and setting in have:
            print(f"{config} sets {setting} already; {option} changed nothing (edit the config to change it)",
                  file=stream)
    if not lacking:
        return 0
    print(f"{config} was left as it is; add these lines to it:", file=stream)
    for line, why in lacking:
        print(f"    {line}  # {why}", file=stream)
    return _make_exchange(exchange, stream) if "Exchange.root" not in have else 0


def _make_exchange(exchange: Path, stream) -> int:
    """Create the exchange folder when it is not there, with :data:`EXCHANGE_MODE`; 1 if it cannot be."""
    if exchange.is_dir():
        return 0
    try:
        exchange.mkdir(parents=True)
        os.chmod(exchange, EXCHANGE_MODE)  # after mkdir, whose mode the umask narrows
    except OSError as exc:
        print(f"jgrade nbgrader source: could not create the exchange folder {exchange} ({exc.strerror}); have it "
              f"made for the course: mkdir -p {exchange} && chmod {EXCHANGE_MODE:o} {exchange}", file=sys.stderr)
        return 1
    print(f"created the exchange folder {exchange} (mode {EXCHANGE_MODE:o}: every student writes into it, and only "
          "an entry's owner renames or removes it)", file=stream)
    return 0
