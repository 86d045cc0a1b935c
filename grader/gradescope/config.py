"""The autograder's configuration (``jgrade-gradescope.json``) and secret: written by ``jgrade
gradescope`` into the zip, read back and checked inside it."""

from __future__ import annotations

import json
from pathlib import Path

from exercises.catalog import EXERCISES

from grader import __version__
from grader.options import DEFAULT, Options
from grader.seeds import check_secret

CONFIG_NAME = "jgrade-gradescope.json"
SECRET_NAME = "jgrade-secret.key"
#: Gradescope's visibility settings of a test, and how a student is told apart.
VISIBILITIES = ("visible", "after_due_date", "after_published", "hidden")
STUDENT_KEYS = ("email", "id")


class ConfigError(ValueError):
    """The autograder's configuration or secret is missing or malformed."""


def config_for(notebooks: list[str] | None = None, cases: dict[str, int] | None = None, *,
               visibility: str = "visible", student_key: str = "email", options: Options = DEFAULT) -> dict:
    """The autograder's configuration, checked: every name must be the course's.

    Examples
    --------
    >>> c = config_for(["01_rigid_motion"], {"skew": 5})
    >>> c["notebooks"], c["cases"], c["visibility"], c["student_key"]
    (['01_rigid_motion'], {'skew': 5}, 'visible', 'email')
    >>> config_for(["07_dynamics"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    grader.gradescope.config.ConfigError: notebooks: no notebook '07_dynamics'; the course has 01_rigid_motion, ...
    """
    chosen = list(notebooks) if notebooks else list(EXERCISES)
    for name in chosen:
        if name not in EXERCISES:
            raise ConfigError(f"notebooks: no notebook {name!r}; the course has {', '.join(EXERCISES)}")
    chosen = [n for n in EXERCISES if n in chosen]  # course order, each once
    tasks = {t.name for n in chosen for t in EXERCISES[n].tasks}
    cases = dict(cases or {})
    for task, k in cases.items():
        if task not in tasks:
            raise ConfigError(f"cases: no task {task!r} in {', '.join(chosen)}")
        if not isinstance(k, int) or isinstance(k, bool) or k < 1:
            raise ConfigError(f"cases.{task}: expected a positive integer, got {k!r}")
    if visibility not in VISIBILITIES:
        raise ConfigError(f"visibility: expected one of {', '.join(VISIBILITIES)}, got {visibility!r}")
    if student_key not in STUDENT_KEYS:
        raise ConfigError(f"student_key: expected one of {', '.join(STUDENT_KEYS)}, got {student_key!r}")
    return {"grader_version": __version__, "notebooks": chosen, "cases": cases, "visibility": visibility,
            "student_key": student_key, "cell_timeout": options.cell_timeout, "call_timeout": options.call_timeout}


def read_config(source: Path) -> tuple[dict, bytes]:
    """The configuration and the secret the autograder was built with, checked."""
    path = Path(source) / CONFIG_NAME
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{path}: cannot read the configuration ({exc})") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a JSON object, got {type(raw).__name__}")
    if not isinstance(raw.get("notebooks", []), list) or not isinstance(raw.get("cases", {}), dict):
        raise ConfigError(f"{path}: notebooks must be a list and cases an object, got {raw.get('notebooks')!r} "
                          f"and {raw.get('cases')!r}")
    config = config_for(raw.get("notebooks"), raw.get("cases"), visibility=raw.get("visibility", "visible"),
                        student_key=raw.get("student_key", "email"),
                        options=DEFAULT.with_(cell_timeout=float(raw.get("cell_timeout", DEFAULT.cell_timeout)),
                                              call_timeout=float(raw.get("call_timeout", DEFAULT.call_timeout))))
    secret_path = Path(source) / SECRET_NAME
    try:
        data = secret_path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{secret_path}: cannot read the secret ({exc.strerror})") from None
    try:
        secret = check_secret(data, secret_path)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    return config, secret
