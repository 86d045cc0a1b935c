"""Submissions: where they are, and reading one as the hostile input it may be.

A submission is a notebook file handed in by a student. ``discover`` finds them in the folders
an instructor names; ``load`` reads one (a regular file, never a link followed, up to the size
limit); ``identify`` says which of the course's notebooks it is. ``load_cells`` reads one for its
cells only (``jgrade similarity``), with ``load``'s checks and refusals but not nbformat's schema
validation (which only ever logs); ``notebook_of`` names its notebook without importing the
exercises. This module imports neither nbformat nor the exercises until a function needs them.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from exercises.names import NOTEBOOKS

from grader import untrusted
from grader.options import Options

if TYPE_CHECKING:
    from exercises.spec import Exercise


class UsageError(Exception):
    """The grader was asked for something it cannot do (bad paths, bad arguments)."""


@dataclass(frozen=True)
class Submission:
    student: str
    path: Path


@dataclass(frozen=True)
class SetAside:
    """A file a student handed in that is graded nowhere, and why (for their feedback and the summary).

    ``why`` is in the grader's own words; the file names are the student's, and are quoted by
    whoever shows them (``sentence``).
    """

    student: str
    path: Path
    #: The course notebook the file is (or its stem, when it is none of them).
    notebook: str
    why: str
    #: The file graded in its place, when there is one.
    instead: Path | None = None

    def sentence(self, quote=repr) -> str:
        """What happened to the file, with the student's names put through ``quote``.

        >>> SetAside("ada", Path("01_rigid_motion (1).ipynb"), "01_rigid_motion", "it is not the newest",
        ...          Path("01_rigid_motion.ipynb")).sentence()
        "'01_rigid_motion (1).ipynb' is also 01_rigid_motion: '01_rigid_motion.ipynb' was graded instead (it is not the newest)"
        """
        if self.instead is not None:
            return (f"{quote(self.path.name)} is also {self.notebook}: {quote(self.instead.name)} was graded "
                    f"instead ({self.why})")
        return f"{quote(self.path.name)}: {self.why}"


#: How an LMS names a student's file in one flat folder: ``<login>_<the course's notebook>.ipynb``.
_LMS_NAME = re.compile(r"^(?P<login>.+?)_(?P<notebook>\d\d_\w+)$")
#: The start of each course notebook's name (``01_``): what a file named after one begins with.
_NUMBERS = frozenset(name[:3] for name in NOTEBOOKS)


def discover(paths: list[Path], student: str | None = None) -> tuple[list[Submission], list[str]]:
    """Submissions in ``paths``, and every student id seen (also those with no notebook at all).

    A path is a notebook (graded for ``student``, by default its folder's name), a folder of one
    student's notebooks, or a folder of student folders (``<student>/<notebook>.ipynb``).
    Inside a folder no link is followed: a notebook, or a student's folder, that is a link (or a
    named pipe, a device, a folder named ``x.ipynb``) is still a submission, which ``load``
    refuses with the reason, so its student is told.

    Students are never merged: a folder of notebooks named the way an LMS names them
    (``ssato_01_rigid_motion.ipynb``) is split by login; notebooks loose beside student
    folders, or a flat folder mixing several logins with plain names, is a ``UsageError`` that
    says how to lay the folder out.
    """
    subs: list[Submission] = []
    students: list[str] = []
    for p in map(Path, paths):
        if not p.exists() and not p.is_symlink():
            raise UsageError(f"{p}: no such file or folder")
        if not p.is_dir():
            who = student or p.resolve().parent.name
            subs.append(Submission(who, p))
            students.append(who)
            continue
        children = sorted(c for c in p.iterdir() if not c.name.startswith("."))
        folders = [c for c in children if c.is_dir() and not c.name.endswith(".ipynb")]
        notebooks = [c for c in children if c.suffix == ".ipynb" and c not in folders]
        if folders and notebooks:
            raise UsageError(_loose_notebooks(p, notebooks))
        for folder in folders:
            students.append(folder.name)
            if folder.is_symlink():  # another student's folder, or anything else: not followed
                subs.append(Submission(folder.name, folder))
                continue
            files, others = untrusted.walk(folder)
            candidates = [f for f in files if f.suffix == ".ipynb"] + [o for o, _ in others if o.suffix == ".ipynb"]
            subs.extend(Submission(folder.name, nb) for nb in sorted(candidates))
        if notebooks:
            for who, nbs in _flat_owners(p, notebooks, student).items():
                students.append(who)
                subs.extend(Submission(who, nb) for nb in nbs)
    return subs, students


def lms_login(path: Path) -> str | None:
    """The login an LMS put before the course's notebook name, or ``None`` for a plain name.

    Examples
    --------
    >>> lms_login(Path("ssato_01_rigid_motion.ipynb")), lms_login(Path("01_rigid_motion-Copy1.ipynb"))
    ('ssato', None)
    """
    stem = Path(path).stem
    if stem[:3] in _NUMBERS:
        return None
    match = _LMS_NAME.match(stem)
    if match is None or match["notebook"][:3] not in _NUMBERS:
        return None
    return match["login"]


def _flat_owners(folder: Path, notebooks: list[Path], student: str | None) -> dict[str, list[Path]]:
    """Whose each notebook of a flat folder is: the folder's student (or ``student``), or, when
    every notebook is named ``<login>_<notebook>``, each login's."""
    logins = {nb: lms_login(nb) for nb in notebooks}
    named = {login for login in logins.values() if login is not None}
    if not named:
        return {student or folder.resolve().name: notebooks}
    if not all(logins.values()):
        plain = [nb.name for nb, login in logins.items() if login is None]
        raise UsageError(
            f"{folder}: some notebooks are named after a student ({len(notebooks) - len(plain)}, e.g. "
            f"{next(nb.name for nb, login in logins.items() if login)!r}) and some are not ({len(plain)}, e.g. "
            f"{plain[0]!r}), so whose each one is cannot be told; {_LAYOUT}")
    if student is not None and len(named) == 1:
        return {student: notebooks}
    if student is not None:
        raise UsageError(f"{folder}: the notebooks are named after {len(named)} students, not only {student!r}; "
                         f"grade without --student to split them by login, or {_LAYOUT}")
    owners: dict[str, list[Path]] = {}
    for nb, login in logins.items():
        owners.setdefault(login, []).append(nb)
    return owners


_LAYOUT = ("lay the submissions out as <folder>/<student>/<notebook>.ipynb, one folder per student "
           "(named by their login), and grade <folder>")


def _loose_notebooks(folder: Path, notebooks: list[Path]) -> str:
    shown = ", ".join(repr(nb.name) for nb in notebooks[:3]) + (" ..." if len(notebooks) > 3 else "")
    return (f"{folder}: {len(notebooks)} notebook(s) lie beside the student folders ({shown}), where no student "
            f"is named; move each into its student's folder: {_LAYOUT}")


def choose(subs: list[Submission], names: dict[Submission, str]) -> tuple[list[Submission], list[SetAside]]:
    """One file per student and notebook, by a rule that gives the same choice every run.

    Where a student handed in several files that are the same notebook (``names`` says which
    each is: a Jupyter duplicate ``01_rigid_motion-Copy1.ipynb``, a download
    ``03_explicit_jacobian (1).ipynb``), the one named exactly as the notebook is graded; of
    several so named (in two folders), or of none, the newest (last modified); of files as new,
    the first by path. The others are set aside, each with
    why, for that student's feedback and the summary.

    Examples
    --------
    >>> a, b = Submission("ada", Path("ada/01_rigid_motion (1).ipynb")), Submission("ada", Path("ada/01_rigid_motion.ipynb"))
    >>> graded, aside = choose([a, b], {a: "01_rigid_motion", b: "01_rigid_motion"})
    >>> [s.path.name for s in graded], [x.path.name for x in aside]
    (['01_rigid_motion.ipynb'], ['01_rigid_motion (1).ipynb'])
    """
    groups: dict[tuple[str, str], list[Submission]] = {}
    for sub in subs:
        groups.setdefault((sub.student, names[sub]), []).append(sub)
    graded: list[Submission] = []
    aside: list[SetAside] = []
    for (who, name), same in groups.items():
        if len(same) == 1:
            graded.append(same[0])
            continue
        exact = [s for s in same if s.path.name == f"{name}.ipynb"]
        newest = min(exact or same, key=lambda s: (-_modified(s.path), str(s.path)))
        pick, rule = (newest, "its name is exactly the notebook's") if len(exact) == 1 else \
            (newest, "it is the newest of those named exactly as the notebook") if exact else \
            (newest, "it is the newest of them")
        graded.append(pick)
        for other in sorted((s for s in same if s is not pick), key=lambda s: s.path.name):
            aside.append(SetAside(who, other.path, name, f"{rule}; hand in one file per notebook", pick.path))
    order = {sub: i for i, sub in enumerate(subs)}
    return sorted(graded, key=order.__getitem__), aside


def _modified(path: Path) -> int:
    try:
        return os.lstat(path).st_mtime_ns
    except OSError:
        return -1


class SubmissionError(Exception):
    """The submission as a whole cannot be graded (unreadable, unrecognised)."""


def content_hash(path: Path, limit: int = Options.max_notebook_bytes) -> str:
    """SHA-256 of the bytes the grader would read; for a file it refuses, a digest of why (so an
    unchanged refusal is reused too, and reading stops at ``limit`` + 1 bytes)."""
    try:
        return hashlib.sha256(untrusted.read_bytes(Path(path), limit)).hexdigest()
    except untrusted.Refused as exc:
        return "refused-" + hashlib.sha256(str(exc).encode()).hexdigest()[:32]


def identify(nb, path: Path) -> Exercise:
    """Which exercise a notebook is: its metadata, else its file name, else an error."""
    from exercises.catalog import EXERCISES

    return EXERCISES[notebook_of(nb, path)]


def notebook_of(nb, path: Path) -> str:
    """Which course notebook ``nb`` is, by name (:func:`identify`'s answer, without importing
    the exercises): its metadata, else its file name, else an error."""
    meta = nb.get("metadata", {}).get("jacobian", {})
    name = meta.get("exercise") if isinstance(meta, dict) else None
    if isinstance(name, str) and name in NOTEBOOKS:
        return name
    try:
        return notebook_by_name(path)
    except SubmissionError:
        raise SubmissionError(
            f"{Path(path).name}: not one of the course's notebooks (no exercise in its metadata, and its name "
            f"matches none of {', '.join(NOTEBOOKS)})"
        ) from None


def load(path: Path, options: Options):
    """The notebook in ``path``: a regular file (never a link followed), read up to the size limit.

    Every problem is a ``SubmissionError`` whose message names the file and the problem, and
    never quotes the file's content (it could be anything the grader can read).
    """
    return _parse(_text(path, options), Path(path))


def load_cells(path: Path, options: Options) -> dict:
    """The notebook in ``path`` as :func:`load` reads it, for what its cells hold: the same file
    read the same way (a regular file, never a link followed, up to the size limit), refused for
    the same reasons with the same messages, its cells' sources joined into strings as nbformat
    joins them; but as plain ``dict`` and ``list``, and not put through nbformat's schema
    validation (which :func:`load` only logs) when the file is a plain version 4 notebook
    (:func:`_plain`). Any other file is read by nbformat, as :func:`load` reads it.

    Examples
    --------
    >>> import json, tempfile
    >>> p = Path(tempfile.mkdtemp()) / "01.ipynb"
    >>> _ = p.write_text(json.dumps({"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": [
    ...     {"cell_type": "code", "id": "a", "metadata": {}, "source": ["x = 1\\n", "y = 2"], "outputs": []}]}))
    >>> load_cells(p, Options())["cells"][0]["source"]
    'x = 1\\ny = 2'
    """
    text = _text(path, options)
    nb = _plain(text)
    return nb if nb is not None else _parse(text, Path(path))


def _text(path: Path, options: Options) -> str:
    path = Path(path)
    try:
        data = untrusted.read_bytes(path, options.max_notebook_bytes)
    except untrusted.Refused as exc:
        raise SubmissionError(f"{path.name}: {exc}") from None
    if not data.strip():
        raise SubmissionError(f"{path.name}: the file is empty")
    try:
        return data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is no reason to fail
    except UnicodeDecodeError:
        raise SubmissionError(f"{path.name}: not a notebook (the file is not UTF-8 text)") from None


def _parse(text: str, path: Path):
    import nbformat

    try:
        nb = nbformat.reads(text, as_version=4)
    except Exception as exc:  # noqa: BLE001 - nbformat raises several kinds for broken files
        raise SubmissionError(f"{path.name}: not a readable notebook ({_why_unreadable(exc)})") from None
    if not isinstance(nb.get("cells"), list):
        raise SubmissionError(f"{path.name}: not a notebook (no list of cells)")
    return nb


#: The deepest nesting of lists and objects :func:`_plain` reads itself (a notebook's is under
#: 10; nbformat's reading recurses, and refuses a file nested some hundreds deep).
_PLAIN_DEPTH = 64
#: The newest minor version of the notebook format 4 that nbformat knows.
_PLAIN_MINOR = 5


def _plain(text: str) -> dict | None:
    """``text`` read as JSON, when it is a plain notebook of format 4 that nbformat would read
    without an error into the same cells; its cells' sources joined as nbformat joins them.
    ``None`` for anything else (not JSON, another version, a shape nbformat refuses or that
    would make its validation raise rather than log): nbformat reads those (:func:`_parse`).

    Plain is: an object with ``nbformat`` 4 and ``nbformat_minor`` an integer nbformat knows,
    a ``metadata`` object, a list of ``cells``, each an object with a ``metadata`` object, a
    ``source`` that is text or a list of texts, an ``id`` that is not a list or an object, no
    ``attachments``, and (a code cell) ``outputs`` a list of objects whose ``output_type`` is
    text and whose split texts are lists of texts; nested at most ``_PLAIN_DEPTH`` deep.
    """
    try:
        nb = json.loads(text)
    except Exception:  # noqa: BLE001 - nbformat reads it again, and says what is wrong
        return None
    if not isinstance(nb, dict) or type(nb.get("nbformat")) is not int or nb["nbformat"] != 4:
        return None
    minor = nb.get("nbformat_minor", 0)
    if type(minor) is not int or not 0 <= minor <= _PLAIN_MINOR:
        return None
    if not isinstance(nb.get("metadata"), dict) or not isinstance(nb.get("cells"), list):
        return None
    for cell in nb["cells"]:
        if not isinstance(cell, dict) or not isinstance(cell.get("metadata"), dict) or "attachments" in cell:
            return None
        if isinstance(cell.get("id"), (list, dict)):
            return None
        source = cell.get("source")
        if isinstance(source, list):
            try:
                cell["source"] = "".join(source)
            except TypeError:  # a part that is not text: nbformat refuses the file
                return None
        if cell.get("cell_type") == "code" and not _plain_outputs(cell.get("outputs", [])):
            return None
    return nb if _depth_at_most(nb, _PLAIN_DEPTH) else None


def _plain_outputs(outputs) -> bool:
    """Whether a code cell's outputs are as nbformat rejoins them without an error."""
    if not isinstance(outputs, list):
        return False
    for output in outputs:
        if not isinstance(output, dict) or not isinstance(output.get("output_type", ""), str):
            return False
        kind = output.get("output_type", "")
        if kind in ("execute_result", "display_data"):
            if not isinstance(output.get("data", {}), dict):
                return False
        elif kind and isinstance(output.get("text", ""), list) and not all(isinstance(t, str) for t in output["text"]):
            return False
    return True


def _depth_at_most(value, limit: int) -> bool:
    """Whether lists and objects in ``value`` are nested at most ``limit`` deep (no recursion)."""
    level = [value]
    for _ in range(limit):
        level = [v for item in level for v in (item.values() if isinstance(item, dict) else item)
                 if isinstance(v, (dict, list))]
        if not level:
            return True
    return False


def _why_unreadable(exc: Exception) -> str:
    """What was wrong with a broken notebook, in words that quote nothing of the file."""
    if isinstance(exc, json.JSONDecodeError) or "JSON" in type(exc).__name__:
        inner = exc.__cause__ or exc.__context__ or exc
        if isinstance(inner, json.JSONDecodeError):
            return f"not valid JSON: {inner.msg} at line {inner.lineno}, column {inner.colno}"
        return "not valid JSON"
    return f"{type(exc).__name__}: the file does not have a notebook's structure"


def identify_by_name(path: Path) -> Exercise:
    """The exercise whose number (``03``) or name the file's name starts with."""
    from exercises.catalog import EXERCISES

    return EXERCISES[notebook_by_name(path)]


def notebook_by_name(path: Path) -> str:
    """The course notebook whose number (``03``) or name the file's name starts with."""
    stem = Path(path).stem
    for canonical in NOTEBOOKS:
        if stem == canonical or stem.startswith(canonical[:3]):
            return canonical
    raise SubmissionError(stem)


def name_for(path: Path) -> str:
    """The result's name: the canonical notebook when recognised, else the file's stem."""
    try:
        return identify(load(path, Options()), path).name
    except SubmissionError:
        try:
            return identify_by_name(path).name
        except SubmissionError:
            return Path(path).stem
    except Exception:  # noqa: BLE001
        return Path(path).stem


def max_for(path: Path) -> float:
    try:
        return identify_by_name(path).max_score
    except SubmissionError:
        return 0.0
