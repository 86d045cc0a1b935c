"""``jgrade gradescope``: the autograder zip, byte-identical for the same checkout, secret and config.

The zip holds, at its root, what Gradescope asks for — ``setup.sh`` (run once, as root, when the
image is built) and ``run_autograder`` (run once per submission), both in ``files/`` beside this
module — next to the project's grading code (``grader/``, ``exercises/``, ``reference/``,
``pyproject.toml``, ``kernel-requirements.txt``, ``tools/install-sandbox.sh``) and the locks
``setup.sh`` installs from (``requirements/autograder.lock`` for the grader,
``requirements/kernel.lock`` for students' kernels: the instructor's pins, with hashes), the instructor's
secret (``jgrade-secret.key``) and the configuration (``jgrade-gradescope.json``: which
notebooks, hidden cases per task, timeouts, visibility, how a student is identified). Gradescope
unpacks it into ``/autograder/source``, where :mod:`grader.gradescope.autograder` grades.
"""

from __future__ import annotations

import io
import json
import os
import sys
import zipfile
from pathlib import Path

from exercises.catalog import EXERCISES

from grader.gradescope.config import CONFIG_NAME, SECRET_NAME, ConfigError, config_for
from grader.layout import ROOT as CHECKOUT
from grader.outputs.numbers import score_text as _num

FILES = Path(__file__).resolve().parent / "files"
#: What of the checkout the autograder carries: what grades, and what installs it.
BUNDLED = ("grader", "exercises", "reference", "pyproject.toml", "README.md", "kernel-requirements.txt",
           "requirements/autograder.lock", "requirements/kernel.lock", "tools/install-sandbox.sh")
_SKIP_SUFFIXES = (".pyc", ".pyo", ".so", ".key")
_FIXED_TIME = (1980, 1, 1, 0, 0, 0)


def bundle_files(checkout: Path = CHECKOUT) -> list[tuple[str, Path]]:
    """``(name in the zip, file)`` for the project's part of the autograder, in a fixed order.

    Source only: no tests, virtual environments, caches, build outputs, hidden files or keys.
    """
    found: list[tuple[str, Path]] = []
    for entry in BUNDLED:
        path = checkout / entry
        if not path.exists():
            raise FileNotFoundError(f"{path}: not found; `jgrade gradescope` must run from a checkout of the course")
        paths = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        for p in paths:
            rel = p.relative_to(checkout)
            if any(part.startswith(".") or part == "__pycache__" or part.endswith(".egg-info") for part in rel.parts):
                continue
            if p.suffix in _SKIP_SUFFIXES:
                continue
            found.append((rel.as_posix(), p))
    return found


def build(*, out: Path, secret: bytes, config: dict, checkout: Path = CHECKOUT) -> Path:
    """Write the autograder zip to ``out``: byte-identical for the same checkout, secret and config."""
    entries: list[tuple[str, bytes, int]] = [
        ("setup.sh", (FILES / "setup.sh").read_bytes(), 0o755),
        ("run_autograder", (FILES / "run_autograder").read_bytes(), 0o755),
        (CONFIG_NAME, (json.dumps(config, indent=2) + "\n").encode(), 0o644),
        (SECRET_NAME, secret + b"\n", 0o600),
    ]
    entries += [(name, path.read_bytes(), 0o755 if os.access(path, os.X_OK) else 0o644)
                for name, path in bundle_files(checkout)]
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data, mode in entries:
            info = zipfile.ZipInfo(name, date_time=_FIXED_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o100000 | mode) << 16
            info.create_system = 3  # unix, so the modes are honoured
            zf.writestr(info, data)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)  # it holds the secret: its owner's only
    with os.fdopen(fd, "wb") as f:
        f.write(buf.getvalue())
    os.replace(tmp, out)
    return out


def main(*, out: Path, secret_file: Path | None = None, notebooks: list[str] | None = None,
         cases: dict[str, int] | None = None, visibility: str = "visible", student_key: str = "email",
         new_secret: bool = False, stream=sys.stdout) -> int:
    """``jgrade gradescope``: build the autograder zip. The secret is found as ``jgrade grade`` finds it."""
    from grader.batch.command import open_secret

    try:
        config = config_for(notebooks, cases, visibility=visibility, student_key=student_key)
    except ConfigError as exc:
        print(f"jgrade gradescope: {exc}", file=sys.stderr)
        return 2
    secret = open_secret(secret_file, command="gradescope", stream=stream, create=new_secret)
    if secret is None:
        return 2
    try:
        path = build(out=out, secret=secret, config=config)
    except (OSError, FileNotFoundError) as exc:
        print(f"jgrade gradescope: {exc}", file=sys.stderr)
        return 2
    points = sum(EXERCISES[n].max_score for n in config["notebooks"])
    print(f"wrote {path} ({path.stat().st_size // 1024} KiB): {', '.join(config['notebooks'])}; "
          f"{_num(points)} points in all", file=stream)
    print("upload it as the assignment's autograder (Configure Autograder → Zip file upload); it holds the secret "
          "and the reference: share it with no one", file=stream)
    return 0
