"""A submission's files and names are the student's too: read them as hostile input.

The grader runs as root and reads what students hand in. A notebook may be a symbolic link to
the secret, a FIFO that blocks forever, ``/dev/zero``, a folder named ``x.ipynb``; a student id
may be ``grades.csv``; a message may carry Markdown, HTML or a spreadsheet formula. Here:

* ``read_bytes`` opens only a regular file that is not a symbolic link (``O_NOFOLLOW``, checked
  with ``fstat`` on what was opened, so a file swapped in between cannot fool it), reads at most
  the limit plus one byte, and never quotes what it read;
* ``clashing_id`` names the student ids that would land on the grader's own output files;
* ``csv_cell`` neutralises a spreadsheet formula (OWASP's advice: a leading ``'``);
* ``one_line`` and ``code_span`` put student-derived text on one line, in a Markdown code span.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path


class Refused(Exception):
    """A file the grader will not read; the message says why, in words for the student."""


def describe(mode: int) -> str:
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_regular(path: Path) -> os.stat_result:
    """``lstat`` of ``path`` when it is a regular file (not a link); else ``Refused``."""
    try:
        st = os.lstat(path)
    except OSError as exc:
        raise Refused(f"cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        raise Refused(f"is {describe(st.st_mode)}, not a notebook file: only regular files are graded")
    return st


def read_bytes(path: Path, limit: int) -> bytes:
    """At most ``limit`` bytes of the regular file ``path``; ``Refused`` when it is anything else or larger.

    Examples
    --------
    >>> import tempfile, os
    >>> d = tempfile.mkdtemp(); p = Path(d) / "a.ipynb"; _ = p.write_bytes(b"{}")
    >>> read_bytes(p, 10)
    b'{}'
    >>> os.symlink(p, Path(d) / "b.ipynb"); read_bytes(Path(d) / "b.ipynb", 10)
    Traceback (most recent call last):
    ...
    grader.untrusted.Refused: is a symbolic link, not a notebook file: only regular files are graded
    """
    check_regular(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise Refused(f"cannot be read ({exc.strerror})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):  # swapped for something else since the lstat
            raise Refused(f"is {describe(st.st_mode)}, not a notebook file: only regular files are graded")
        if st.st_size > limit:
            raise Refused(f"{st.st_size} bytes, over the limit of {limit}")
        chunks, left = [], limit + 1
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > limit:
        raise Refused(f"over the limit of {limit} bytes")
    return data


def inside(path: Path, root: Path) -> bool:
    """Whether ``path``, with no link followed on the way, lies in ``root``."""
    try:
        Path(os.path.abspath(path)).relative_to(os.path.abspath(root))
    except ValueError:
        return False
    return ".." not in Path(path).parts


#: Names in a results folder that are the grader's own.
RESERVED = ("grades.csv", "gradebook.sqlite", "report", "figures")


def clashing_id(student: str) -> str | None:
    """Why ``student`` cannot name a folder in the results, or ``None`` when it can.

    >>> clashing_id("ada") is None, clashing_id("grades.csv") is not None, clashing_id("gradebook.sqlite-wal") is not None
    (True, True, True)
    """
    if not student or student in (".", "..") or "/" in student or "\\" in student or "\x00" in student:
        return "it cannot be a folder's name"
    if student.startswith("."):
        return "it starts with a dot, as the grader's temporary files do"
    if any(student == r or student.startswith(r + "-") or student.startswith(r + ".") for r in RESERVED) \
            or student.startswith("export-"):
        return "the grader writes a file or folder of that name in the results"
    return None


def csv_cell(value) -> str:
    """``value`` as a spreadsheet cannot run it: text starting with ``= + - @``, a tab or a carriage
    return gets a leading ``'`` (OWASP's CSV injection advice); numbers are left as they are.

    >>> csv_cell("=HYPERLINK(\\"http://x\\")"), csv_cell("ada"), csv_cell(3.5), csv_cell("-1")
    ('\\'=HYPERLINK("http://x")', 'ada', '3.5', "'-1")
    """
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return str(value)
    text = "" if value is None else str(value)
    return "'" + text if text[:1] in ("=", "+", "-", "@", "\t", "\r") else text


def one_line(text: str, limit: int = 600) -> str:
    """``text`` with its line breaks and control characters shown as spaces, at most ``limit`` long."""
    flat = "".join(" " if (ord(c) < 32 or ord(c) == 127 or c in "\u2028\u2029\x85") else c for c in str(text))
    return flat if len(flat) <= limit else flat[: limit - 1] + "…"


def code_span(text: str, limit: int = 600) -> str:
    """``text`` on one line in a Markdown code span that nothing in it can close.

    >>> code_span("a `b` c")
    '`` a `b` c ``'
    >>> code_span("line\\n# Score: 4 / 4")
    '`line # Score: 4 / 4`'
    """
    flat = one_line(text, limit)
    longest, run = 0, 0
    for c in flat:
        run = run + 1 if c == "`" else 0
        longest = max(longest, run)
    fence = "`" * (longest + 1)
    pad = " " if longest or flat.startswith("`") or flat.endswith("`") else ""
    return f"{fence}{pad}{flat}{pad}{fence}"


def walk(root: Path) -> tuple[list[Path], list[tuple[Path, str]]]:
    """Every regular file under ``root``, no link followed, hidden names (``.x``, ``__MACOSX``)
    skipped; and every other entry a student may have meant as a notebook, with what it is (``"a
    symbolic link"``, ``"a named pipe"``, ``"a folder"``). Sorted by path.
    """
    files: list[Path] = []
    others: list[tuple[Path, str]] = []
    for folder, dirs, names in os.walk(root, followlinks=False):
        here = Path(folder)
        keep = []
        for d in sorted(dirs):
            if d.startswith(".") or d == "__MACOSX":
                continue
            mode = os.lstat(here / d).st_mode
            if stat.S_ISLNK(mode) or d.endswith(".ipynb"):
                others.append((here / d, describe(mode)))
            if not stat.S_ISLNK(mode):
                keep.append(d)
        dirs[:] = keep
        for name in sorted(names):
            if name.startswith("."):
                continue
            try:
                mode = os.lstat(here / name).st_mode
            except OSError:
                continue
            if stat.S_ISREG(mode):
                files.append(here / name)
            else:
                others.append((here / name, describe(mode)))
    return sorted(files), sorted(others)
