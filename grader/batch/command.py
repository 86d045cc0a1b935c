"""``jgrade grade``: grade submissions into a results folder, a gradebook and ``grades.csv``."""

from __future__ import annotations

import sys
from pathlib import Path

import platformdirs

from grader.batch import run as batch
from grader.batch.run import Summary
from grader.submissions import UsageError, discover
from grader.untrusted import one_line
from grader.kernels import sandbox, warm
from grader.options import Options
from grader.seeds import load_secret


def default_secret_dir() -> Path:
    """Where the instructor's secret lives by default: the user's config folder for ``jgrade``
    (``$XDG_CONFIG_HOME/jgrade``, else ``~/.config/jgrade`` on Linux; the platform's own elsewhere)."""
    return Path(platformdirs.user_config_dir("jgrade", appauthor=False))


def open_secret(secret_file: Path | None, *, command: str, stream=sys.stdout, create: bool = False,
                graded: Path | None = None) -> bytes | None:
    """The instructor's secret, saying which file it is; ``None`` after saying on stderr why it
    cannot be used. The default file is created on first use, unless the gradebook ``graded``
    already holds results (another machine's secret drew them); a file named by ``secret_file``
    only when ``create`` (``--new-secret``)."""
    try:
        secret, secret_path, created = load_secret(secret_file, default_secret_dir(), create=create,
                                                   create_default=graded is None or not graded.exists())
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
         options: Options = Options(), new_secret: bool = False, stream=sys.stdout) -> int:
    """Grade ``paths`` into ``out``. Exit status 0 when every submission has its result file.

    What can be refused is refused first, before a kernel starts or the results folder is
    made: paths that are not there or not laid out by student, a secret that is not the one
    the results in ``out`` were drawn with (unless ``new_secret``).
    """
    try:
        found = discover(paths, student)
    except UsageError as exc:
        print(f"jgrade grade: {exc}", file=sys.stderr)
        return 2
    secret = open_secret(secret_file, command="grade", stream=stream, create=new_secret,
                         graded=batch.gradebook_path(out, options))
    if secret is None:
        return 2
    try:
        batch.check_secret(out, secret, options, new_secret=new_secret)
    except UsageError as exc:
        print(f"jgrade grade: {exc}", file=sys.stderr)
        return 2
    describe_kernels(options, command="grade", stream=stream)
    try:
        summary = batch.run(paths=paths, out=out, secret=secret, options=options, found=found,
                            new_secret=new_secret)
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
    for r in sorted(s.not_graded, key=lambda r: (r.student, r.notebook)):
        cause = "the grader failed on it; run again" if r.infrastructure else one_line(r.error or "", 200)
        lines.append(f"NOT GRADED: {_who(r.student)}/{one_line(r.notebook, 80)} ({cause})")
    for x in s.set_aside:
        lines.append(f"set aside: {_who(x.student)}: {one_line(x.sentence(), 300)}")
    if s.empty:
        lines.append(f"no notebook at all from {len(s.empty)} student(s): {', '.join(map(_who, s.empty))}")
    for who, notebooks in s.missing.items():
        lines.append(f"missing: {_who(who)} has no {', '.join(notebooks)}")
    for change, n in s.kernel_changes.items():
        lines.append(f"NOTE: {n} submission(s) {change}; a grade may differ for that reason alone")
    lines.append(f"results in {out}/ (grades.csv, <student>/feedback.md, <student>/<notebook>.json)")
    return "\n".join(lines)


def _who(student: str) -> str:
    """A student id (a folder's name: anything) on one line of the summary."""
    return one_line(student, 80)
