"""A hand-in's file: bounded, read as the hostile input it is, on disk before anyone is told.

What a browser sends is the student's: the bytes, and the file's name. The bytes are read up to
the size limit (one byte more and the file is refused), written under a name the server makes
(``DIR/uploads/<uuid>/<notebook>.ipynb``: a fresh uuid, and the course's own name of the
notebook), fsynced with their folder, and only then read back through the grader's one door for
submissions (``submissions.load``, ``untrusted.read_bytes``) and identified. The student's file
name is never a path: it is only shown back to them (on one line, escaped by the page) and
lets ``identify`` recognise a notebook whose metadata was stripped.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import uuid
from dataclasses import dataclass
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import BinaryIO

from grader.options import Options
from grader.submissions import SubmissionError, identify, load
from grader.untrusted import one_line

#: The name an upload is written under while it is checked (inside its own fresh folder).
_CHECKING = "upload.ipynb"


@dataclass(frozen=True)
class Received:
    """A notebook on disk, checked, and recognised as one of the course's."""

    notebook: str
    folder: str
    original_name: str
    content_hash: str
    size: int


@dataclass(frozen=True)
class Rejected:
    """A file not taken, and why, in words for the student (nothing of its content quoted)."""

    original_name: str
    why: str


def shown_name(name: str | None) -> str:
    """The browser's name of a file as it is kept and shown: on one line, at most 200 characters.

    >>> shown_name("../../x.ipynb"), shown_name(None), shown_name("a\\nb.ipynb")
    ('../../x.ipynb', '(no name)', 'a b.ipynb')
    """
    return one_line(name, 200) if name else "(no name)"


def path_of(uploads: Path, folder: str, notebook: str) -> Path:
    """Where a received hand-in's file is (both names the server's)."""
    return Path(uploads) / folder / f"{notebook}.ipynb"


def receive(uploads: Path, name: str | None, stream: BinaryIO, *, max_bytes: int) -> Received | Rejected:
    """Check the upload ``stream`` (the browser called it ``name``) and keep it when it is a notebook.

    A kept file is written and fsynced, with its folder, before this returns: the caller may then
    record it and tell the student it was received. A rejected one leaves nothing behind.
    """
    original = shown_name(name)
    base = _base_name(name)
    if not base.lower().endswith(".ipynb"):
        return Rejected(original, "not a notebook: hand in the .ipynb file JupyterLab saves (File > Download)")
    data = stream.read(max_bytes + 1)
    if len(data) > max_bytes:
        return Rejected(original, f"larger than the limit of {_mib(max_bytes)}: clear the notebook's outputs "
                                  "(Edit > Clear Outputs of All Cells), save it, and hand it in again")
    folder = str(uuid.uuid4())
    where = Path(uploads) / folder
    where.mkdir(parents=True, exist_ok=False)
    try:
        checking = where / _CHECKING
        _write_durably(checking, data)
        try:
            nb = load(checking, Options(max_notebook_bytes=max_bytes))
            exercise = identify(nb, Path(base))
        except SubmissionError as exc:
            shutil.rmtree(where, ignore_errors=True)
            return Rejected(original, _without_name(str(exc)))
        os.replace(checking, path_of(uploads, folder, exercise.name))
        _fsync_folder(where)
        _fsync_folder(Path(uploads))  # the new folder's own entry
    except BaseException:
        shutil.rmtree(where, ignore_errors=True)
        raise
    return Received(exercise.name, folder, original, hashlib.sha256(data).hexdigest(), len(data))


def discard(uploads: Path, folder: str) -> None:
    """Remove a received file the queue did not take (no attempt was left)."""
    shutil.rmtree(Path(uploads) / folder, ignore_errors=True)


def _base_name(name: str | None) -> str:
    """The last part of a browser's file name (some send a whole Windows path), for its suffix
    and for ``identify``; never used to open anything."""
    if not name:
        return ""
    return PurePosixPath(PureWindowsPath(name).name).name


def _without_name(message: str) -> str:
    """A ``SubmissionError``'s message without the file name it starts with (the server's or the
    student's, shown beside it anyway)."""
    head, sep, rest = message.partition(": ")
    return rest if sep and "/" not in head and len(head) < 300 else message


def _write_durably(path: Path, data: bytes) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    _fsync_folder(path.parent)


def _fsync_folder(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _mib(n: int) -> str:
    return f"{n / (1024 * 1024):g} MiB"
