"""The course's settings for ``jgrade serve``: ``DIR/course.toml``, every default in one place.

The file is optional; what it leaves out keeps the default of :data:`DEFAULT`. An example::

    [service]
    max_upload_mib = 4        # largest notebook accepted
    max_files = 6             # notebooks in one upload
    session_hours = 12        # a signed-in browser stays signed in this long
    link_days = 14            # a sign-in link works this long after it is issued

    [hub]                     # jgrade serve --hub only
    roster_only = false       # true: only students on the roster (and instructors) sign in through the Hub

    [attempts]                # every notebook, unless its own table says otherwise
    capacity = 5              # attempts a student can have saved up
    refill_minutes = 60       # one more attempt every hour, up to the capacity
    counts = "best"           # the attempt that is the grade: "best" or "last"

    [attempts.03_explicit_jacobian]
    capacity = 3
    deadline = 2027-02-01T23:59:00+01:00   # no hand-in after (with its zone: Z or +HH:MM)
    late_hours = 48                        # ...but for a late window this long after the deadline
    late_penalty = 0.2                     # a late attempt earns its score less a fifth

Without a ``deadline`` a notebook may be handed in all term. An instructor's grant of time
moves one student's deadline (and late window) later.

A key the service does not know, or a value of the wrong kind, is a :class:`SettingsError` that
names the key, so a typo never silently keeps a default.
"""

from __future__ import annotations

import datetime
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

from exercises.catalog import EXERCISES

Counts = Literal["last", "best"]


class SettingsError(Exception):
    """``course.toml`` cannot be used; the message names the file, the key and what is wrong."""


@dataclass(frozen=True)
class Policy:
    """How many attempts a student has at one notebook, and which one is the grade.

    Attempts are a token bucket: it starts full (``capacity`` attempts), each hand-in takes
    one, and one comes back every ``refill_seconds``, never more than ``capacity`` saved up.
    """

    capacity: int = 5
    refill_seconds: float = 3600.0
    counts: Counts = "best"
    #: No hand-in after this (seconds since the epoch) but in the late window; ``None``: no deadline.
    deadline: float | None = None
    #: How long after the deadline a late hand-in is still taken.
    late_seconds: float = 0.0
    #: The share of a late attempt's score taken off (0 to 1).
    late_penalty: float = 0.0


@dataclass(frozen=True)
class Settings:
    """Everything ``course.toml`` can set (see the module's example)."""

    attempts: Policy = field(default_factory=Policy)
    #: Notebook -> its own policy, where the file gives one.
    notebooks: dict[str, Policy] = field(default_factory=dict)
    max_upload_bytes: int = 4 * 1024 * 1024
    max_files: int = 6
    session_seconds: float = 12 * 3600.0
    link_seconds: float = 14 * 86400.0
    #: Under ``jgrade serve --hub``: only Hub users already on the roster (or instructors) may sign in;
    #: by default any Hub user the Hub lets use the service becomes a student on their first visit.
    hub_roster_only: bool = False

    def policy(self, notebook: str) -> Policy:
        """The attempts policy of ``notebook``."""
        return self.notebooks.get(notebook, self.attempts)

    def with_(self, **changes) -> Settings:
        return replace(self, **changes)


DEFAULT = Settings()

#: ``[service]`` key -> (Settings field, unit factor, type).
_SERVICE = {
    "max_upload_mib": ("max_upload_bytes", 1024 * 1024, "number"),
    "max_files": ("max_files", 1, "int"),
    "session_hours": ("session_seconds", 3600.0, "number"),
    "link_days": ("link_seconds", 86400.0, "number"),
}
_POLICY = {"capacity", "refill_minutes", "counts", "deadline", "late_hours", "late_penalty"}


def load(path: Path) -> Settings:
    """The settings in ``path`` (a TOML file), or :data:`DEFAULT` when there is no such file.

    Raises
    ------
    SettingsError
        For a file that is not TOML, an unknown key or notebook, or a value out of range.

    Examples
    --------
    >>> import tempfile
    >>> p = Path(tempfile.mkdtemp()) / "course.toml"
    >>> _ = p.write_text('[attempts]\\ncapacity = 2\\n[attempts.03_explicit_jacobian]\\ncounts = "last"\\n')
    >>> s = load(p)
    >>> s.policy("01_rigid_motion").capacity, s.policy("03_explicit_jacobian").counts
    (2, 'last')
    >>> _ = p.write_text('[attempts.06_singularities]\\ndeadline = 2027-02-01T12:00:00Z\\nlate_hours = 24\\n')
    >>> load(p).policy("06_singularities").deadline, load(p).policy("06_singularities").late_seconds
    (1801483200.0, 86400.0)
    >>> _ = p.write_text('[attempts]\\ncapacty = 2\\n')
    >>> load(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    grader.service.settings.SettingsError: ...course.toml: attempts.capacty: not a setting (known: capacity, ...)
    """
    path = Path(path)
    if not path.exists():
        return DEFAULT
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise SettingsError(f"{path}: not a TOML file ({exc})") from None
    return parse(raw, where=str(path))


def parse(raw: dict, *, where: str = "course.toml") -> Settings:
    """:func:`load`'s work on an already parsed TOML table."""
    def fail(key: str, why: str):
        raise SettingsError(f"{where}: {key}: {why}")

    for key in raw:
        if key not in ("service", "attempts", "hub"):
            fail(key, "not a section of the settings (known: [service], [attempts], [hub])")
    changes: dict = {}
    hub = raw.get("hub", {})
    if not isinstance(hub, dict):
        fail("hub", "expected a table")
    for key, value in hub.items():
        if key != "roster_only":
            fail(f"hub.{key}", "not a setting (known: roster_only)")
        if not isinstance(value, bool):
            fail(f"hub.{key}", f"expected true or false, got {value!r}")
        changes["hub_roster_only"] = value
    service = raw.get("service", {})
    if not isinstance(service, dict):
        fail("service", "expected a table")
    for key, value in service.items():
        if key not in _SERVICE:
            fail(f"service.{key}", f"not a setting (known: {', '.join(sorted(_SERVICE))})")
        name, factor, kind = _SERVICE[key]
        number = _positive(value, kind, lambda why: fail(f"service.{key}", why))
        changes[name] = int(number * factor) if name == "max_upload_bytes" else number * factor
    attempts = raw.get("attempts", {})
    if not isinstance(attempts, dict):
        fail("attempts", "expected a table")
    base = _policy(Policy(), {k: v for k, v in attempts.items() if not isinstance(v, dict)}, "attempts", fail)
    notebooks = {}
    for key, value in attempts.items():
        if not isinstance(value, dict):
            continue
        if key not in EXERCISES:
            fail(f"attempts.{key}", f"not one of the course's notebooks ({', '.join(EXERCISES)})")
        notebooks[key] = _policy(base, value, f"attempts.{key}", fail)
    return Settings(attempts=base, notebooks=notebooks, **changes)


def _policy(base: Policy, table: dict, prefix: str, fail) -> Policy:
    changes: dict = {}
    for key, value in table.items():
        if key not in _POLICY:
            fail(f"{prefix}.{key}", f"not a setting (known: {', '.join(sorted(_POLICY))}"
                                    f"{', or a notebook' + chr(39) + 's table' if prefix == 'attempts' else ''})")
        if key == "capacity":
            changes["capacity"] = _positive(value, "int", lambda why: fail(f"{prefix}.{key}", why))
        elif key == "refill_minutes":
            changes["refill_seconds"] = 60.0 * _positive(value, "number", lambda why: fail(f"{prefix}.{key}", why))
        elif key == "deadline":
            changes["deadline"] = _moment(value, lambda why: fail(f"{prefix}.{key}", why))
        elif key == "late_hours":
            changes["late_seconds"] = 3600.0 * _at_least_0(value, None, lambda why: fail(f"{prefix}.{key}", why))
        elif key == "late_penalty":
            changes["late_penalty"] = float(_at_least_0(value, 1, lambda why: fail(f"{prefix}.{key}", why)))
        elif value not in ("last", "best"):
            fail(f"{prefix}.{key}", f'expected "last" or "best", got {value!r}')
        else:
            changes["counts"] = value
    return replace(base, **changes)


def _moment(value, fail) -> float:
    """A TOML date-time with its zone, as seconds since the epoch."""
    if not isinstance(value, datetime.datetime):
        fail(f"expected a date and time such as 2027-02-01T23:59:00+01:00, got {value!r}")
    if value.tzinfo is None:
        fail(f"say the time zone: {value.isoformat()}Z for UTC, or {value.isoformat()}+01:00 and so on")
    return value.timestamp()


def _at_least_0(value, most, fail):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail(f"expected a number, got {value!r}")
    if not 0 <= value < float("inf") or (most is not None and value > most):
        fail(f"must be from 0 to {most}, got {value!r}" if most is not None else f"must be 0 or more, got {value!r}")
    return value


def _positive(value, kind: str, fail):
    if isinstance(value, bool) or not isinstance(value, int if kind == "int" else (int, float)):
        fail(f"expected a {'whole number' if kind == 'int' else 'number'}, got {value!r}")
    if not value > 0 or value == float("inf"):
        fail(f"must be more than 0, got {value!r}")
    return value
