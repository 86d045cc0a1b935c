"""Seeds from a keyed hash: the instructor's secret and who and what is being graded.

A student never sees the secret, so cannot recompute the seed; a regrade with the same secret
draws the same cases; two students draw different robots.
"""

from __future__ import annotations

import hashlib
import os
import secrets
from pathlib import Path

import numpy as np

SECRET_BYTES = 32
#: The shortest secret accepted, in bytes (128 bits: far too many keys to try them all).
MIN_SECRET_BYTES = 16


def derive_seed(secret: bytes, *parts: str) -> int:
    """A 64-bit seed from ``secret`` and ``parts`` (student, notebook, task).

    Examples
    --------
    >>> derive_seed(b"k" * 32, "alice", "03_explicit_jacobian", "basic_jacobian") == derive_seed(
    ...     b"k" * 32, "alice", "03_explicit_jacobian", "basic_jacobian")
    True
    """
    h = hashlib.blake2b("\x1f".join(parts).encode(), key=secret, digest_size=8)
    return int.from_bytes(h.digest(), "big")


def rng_for(secret: bytes, student: str, notebook: str, task: str, attempt: str = "") -> np.random.Generator:
    """The generator of one task's hidden cases for one student (and attempt, when not ``""``).

    Each attempt draws cases of its own, so what feedback taught about one attempt's cases is
    of no use on the next; the first attempt (``""``) draws what every earlier version drew.
    """
    parts = (student, notebook, task) + ((f"attempt={attempt}",) if attempt else ())
    return np.random.default_rng(derive_seed(secret, *parts))


def seed_label(secret: bytes, student: str, notebook: str, attempt: str = "") -> str:
    """A short public label of the seed, for reports: it names the draw without revealing it."""
    tail = f"\x1fattempt={attempt}" if attempt else ""
    h = hashlib.blake2b(f"label\x1f{student}\x1f{notebook}{tail}".encode(), key=secret, digest_size=6)
    return "seed-" + h.hexdigest()


def check_secret(data: bytes, where: Path | str) -> bytes:
    """The secret held in ``data`` (surrounding whitespace dropped); ``ValueError`` naming ``where``
    when it is shorter than ``MIN_SECRET_BYTES``.

    Examples
    --------
    >>> check_secret(b"0123456789abcdef\\n", "k.key")
    b'0123456789abcdef'
    >>> check_secret(b"short\\n", "k.key")
    Traceback (most recent call last):
    ...
    ValueError: k.key: a secret must hold at least 16 bytes, found 5
    """
    data = data.strip()
    if len(data) < MIN_SECRET_BYTES:
        raise ValueError(f"{where}: a secret must hold at least {MIN_SECRET_BYTES} bytes, found {len(data)}")
    return data


def fingerprint(secret: bytes) -> str:
    """A public name of ``secret``, kept in the gradebook: it tells two secrets apart and reveals neither.

    Examples
    --------
    >>> fingerprint(b"k" * 32) == fingerprint(b"k" * 32), fingerprint(b"k" * 32) == fingerprint(b"j" * 32)
    (True, False)
    >>> fingerprint(b"k" * 32).startswith("secret-")
    True
    """
    return "secret-" + hashlib.blake2b(b"fingerprint", key=secret, digest_size=8).hexdigest()


def load_secret(path: Path | None, default_dir: Path, *, create: bool = False,
                create_default: bool = True) -> tuple[bytes, Path, bool]:
    """Read the instructor's secret from ``path``, else from ``default_dir``.

    The default file is created (readable by its owner only) when absent, unless
    ``create_default`` is false (results graded elsewhere are there: a new secret would draw
    other cases for them). A ``path`` named explicitly is never created unless ``create`` is
    set: a mistyped name must not start a new secret (``FileNotFoundError``).

    Returns ``(secret, path, created)``.
    """
    explicit = path is not None
    path = Path(path) if explicit else default_dir / "jgrade-secret.key"
    if path.exists():
        return check_secret(path.read_bytes(), path), path, False
    if explicit and not create:
        raise FileNotFoundError(f"{path}: no such secret file (give the file the results were graded with; "
                                "to start a new secret there, add --new-secret)")
    if not explicit and not (create_default or create):
        raise FileNotFoundError(f"{path}: no secret on this machine, and the results here were graded with one; "
                                "give it with --secret-file (or add --new-secret to regrade everyone on a new one)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(secrets.token_hex(SECRET_BYTES) + "\n")
    return path.read_bytes().strip(), path, True
