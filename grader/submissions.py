"""Submissions: where they are, and reading one as the hostile input it may be.

A submission is a notebook file handed in by a student. ``discover`` finds them in the folders
an instructor names; ``load`` reads one (a regular file, never a link followed, up to the size
limit); ``identify`` says which of the course's notebooks it is.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import nbformat

from exercises.catalog import EXERCISES
from exercises.spec import Exercise

from grader import untrusted
from grader.options import Options


class UsageError(Exception):
    """The grader was asked for something it cannot do (bad paths, bad arguments)."""


@dataclass(frozen=True)
class Submission:
    student: str
    path: Path


def discover(paths: list[Path], student: str | None = None) -> tuple[list[Submission], list[str]]:
    """Submissions in ``paths``, and every student id seen (also those with no notebook at all).

    A path is a notebook (graded for ``student``, by default its folder's name), a folder of
    notebooks (one student's), or a folder of student folders (``<student>/<notebook>.ipynb``).
    Inside a folder no link is followed: a notebook, or a student's folder, that is a link (or a
    named pipe, a device, a folder named ``x.ipynb``) is still a submission, which ``load``
    refuses with the reason, so its student is told.
    """
    subs: list[Submission] = []
    students: list[str] = []
    for p in map(Path, paths):
        if not p.exists():
            raise UsageError(f"{p}: no such file or folder")
        if not p.is_dir():
            who = student or p.resolve().parent.name
            subs.append(Submission(who, p))
            students.append(who)
            continue
        children = sorted(c for c in p.iterdir() if not c.name.startswith("."))
        folders = [c for c in children if c.is_dir() and not c.name.endswith(".ipynb")]
        notebooks = [c for c in children if c.suffix == ".ipynb" and c not in folders]
        if folders:
            for folder in folders:
                students.append(folder.name)
                if folder.is_symlink():  # another student's folder, or anything else: not followed
                    subs.append(Submission(folder.name, folder))
                    continue
                files, others = untrusted.walk(folder)
                candidates = [f for f in files if f.suffix == ".ipynb"] + [o for o, _ in others if o.suffix == ".ipynb"]
                subs.extend(Submission(folder.name, nb) for nb in sorted(candidates))
        if notebooks and not folders:
            who = student or p.resolve().name
            students.append(who)
            subs.extend(Submission(who, nb) for nb in notebooks)
    return subs, students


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
    meta = nb.get("metadata", {}).get("jacobian", {})
    name = meta.get("exercise") if isinstance(meta, dict) else None
    if isinstance(name, str) and name in EXERCISES:
        return EXERCISES[name]
    try:
        return identify_by_name(path)
    except SubmissionError:
        raise SubmissionError(
            f"{Path(path).name}: not one of the course's notebooks (no exercise in its metadata, and its name "
            f"matches none of {', '.join(EXERCISES)})"
        ) from None


def load(path: Path, options: Options):
    """The notebook in ``path``: a regular file (never a link followed), read up to the size limit.

    Every problem is a ``SubmissionError`` whose message names the file and the problem, and
    never quotes the file's content (it could be anything the grader can read).
    """
    path = Path(path)
    try:
        data = untrusted.read_bytes(path, options.max_notebook_bytes)
    except untrusted.Refused as exc:
        raise SubmissionError(f"{path.name}: {exc}") from None
    if not data.strip():
        raise SubmissionError(f"{path.name}: the file is empty")
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is no reason to fail
    except UnicodeDecodeError:
        raise SubmissionError(f"{path.name}: not a notebook (the file is not UTF-8 text)") from None
    try:
        nb = nbformat.reads(text, as_version=4)
    except Exception as exc:  # noqa: BLE001 - nbformat raises several kinds for broken files
        raise SubmissionError(f"{path.name}: not a readable notebook ({_why_unreadable(exc)})") from None
    if not isinstance(nb.get("cells"), list):
        raise SubmissionError(f"{path.name}: not a notebook (no list of cells)")
    return nb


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
    stem = Path(path).stem
    for canonical, exercise in EXERCISES.items():
        if stem == canonical or stem.startswith(canonical[:3]):
            return exercise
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
