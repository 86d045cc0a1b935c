"""``jgrade grade``: grade submissions into a results folder, a gradebook and ``grades.csv``."""

from __future__ import annotations

import sys
from pathlib import Path

import platformdirs

from grader.batch import run as batch
from grader.batch.run import Summary
from grader.submissions import UsageError
from grader.kernels import sandbox, warm
from grader.options import Options
from grader.seeds import load_secret


def default_secret_dir() -> Path:
    """Where the instructor's secret lives by default: the user's config folder for ``jgrade``
    (``$XDG_CONFIG_HOME/jgrade``, else ``~/.config/jgrade`` on Linux; the platform's own elsewhere)."""
    return Path(platformdirs.user_config_dir("jgrade", appauthor=False))


def open_secret(secret_file: Path | None, *, command: str, stream=sys.stdout) -> bytes | None:
    """The instructor's secret (created on first use), saying which file it is; ``None`` after
    saying on stderr why it cannot be used."""
    try:
        secret, secret_path, created = load_secret(secret_file, default_secret_dir())
    except (OSError, ValueError) as exc:
        print(f"jgrade {command}: cannot use the secret: {exc}", file=sys.stderr)
        return None
    if created:
        print(f"created a new instructor secret in {secret_path} — keep it; the same secret gives the same grades",
              file=stream)
    else:
        print(f"using the instructor secret in {secret_path}", file=stream)
    return secret


def main(*, paths: list[Path], out: Path, secret_file: Path | None = None, student: str | None = None,
         options: Options = Options(), stream=sys.stdout) -> int:
    """Grade ``paths`` into ``out``. Exit status 0 when every submission has its result file."""
    secret = open_secret(secret_file, command="grade", stream=stream)
    if secret is None:
        return 2
    describe_kernels(options, command="grade", stream=stream)
    try:
        summary = batch.run(paths=paths, out=out, secret=secret, options=options, student=student)
    except UsageError as exc:
        print(f"jgrade grade: {exc}", file=sys.stderr)
        return 2
    print(format_summary(summary, out), file=stream)
    if summary.submissions and summary.infrastructure_failures == summary.graded_now and summary.graded_now:
        print("jgrade grade: no submission could be run by a kernel; is the Jupyter kernel installed?", file=sys.stderr)
        return 1
    return 0


def describe_kernels(options: Options, *, command: str, stream=sys.stdout) -> None:
    """Say how the kernels will be isolated and started, and warn on stderr of what is missing."""
    isolation = sandbox.probe(options)
    print(isolation.describe(), file=stream)
    cold = warm.available(options)
    print("kernels: forked from a warm parent per worker" if cold is None else f"kernels: started cold ({cold})",
          file=stream)
    for warning in isolation.missing:
        print(f"jgrade {command}: WARNING: {warning}", file=sys.stderr)


def format_summary(s: Summary, out: Path) -> str:
    lines = [
        f"graded {s.graded_now} submission(s), reused {s.reused} unchanged, "
        f"{s.failed_to_grade} could not be graded; {s.students} student(s) in {s.seconds} s",
    ]
    if s.mean_per_notebook:
        lines.append("mean score per notebook: " + ", ".join(f"{k} {v:.0%}" for k, v in s.mean_per_notebook.items()))
    if s.common_mistakes:
        lines.append("most common mistakes: " + "; ".join(f"{k} ({n})" for k, n in s.common_mistakes))
    for who, why in s.refused_ids:
        lines.append(f"NOT GRADED: the student folder {who!r} ({why}); rename it and grade again")
    lines.append(f"results in {out}/ (grades.csv, <student>/feedback.md, <student>/<notebook>.json)")
    return "\n".join(lines)
