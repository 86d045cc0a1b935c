"""Inside a Gradescope autograder: ``run`` grades one submission (``python -m grader.gradescope run``).

The zip (see :mod:`grader.gradescope.build`) holds, at its root, what Gradescope asks for — ``setup.sh`` (run once, as root, when the
image is built) and ``run_autograder`` (run once per submission) — next to the project's
grading code (``grader/``, ``exercises/``, ``reference/``, ``pyproject.toml``,
``kernel-requirements.txt``, ``tools/install-sandbox.sh``), the locks both environments are
installed from (``requirements/autograder.lock``, ``requirements/kernel.lock``), the instructor's secret
(``jgrade-secret.key``) and the configuration (``jgrade-gradescope.json``: which notebooks,
hidden cases per task, timeouts, visibility, how a student is identified). Gradescope unpacks it
into ``/autograder/source``; the scripts themselves are in ``grader/gradescope/files/``.

Per submission, ``run`` reads ``/autograder/submission`` (the student's files) and
``/autograder/submission_metadata.json`` (who submitted), grades each configured notebook
exactly as ``jgrade grade`` does — same pipeline, same seeds, same feedback — and writes
``/autograder/results/results.json`` in Gradescope's format: a test per task, named by the
notebook's title and the task, whose ``output`` is that task's part of ``feedback.md``. It
always writes one: a missing notebook, a stray file or a broken one is a message in it, and a
failure of the grader itself is a results file with score 0 that says so.

The student is the submitter's email, lowercased (``student_key="email"``), else their
Gradescope user id (``gradescope-user-<id>``); the seeds come from it, so each student gets
their own hidden robots and a resubmission the same ones, and ``jgrade grade --student EMAIL``
on the same notebook with the same secret gives the same grade. A group shares the draw of the
member who sorts first. Without metadata, the submission id is used (then a resubmission draws
anew; the results say so in ``extra_data``).

What a student sees is the tests' and the top-level ``output``: the feedback of
``feedback.md`` and messages about their files. The secret, the seeds and the reference never
appear; the seed's public label, the grader's version, the kernel's isolation and its Python,
numpy, SymPy and matplotlib versions (read from its environment, :mod:`grader.kernels.versions`)
are in ``extra_data`` (stored for the instructor) and in the run's stdout (shown to instructors only).
"""

from __future__ import annotations

import json
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from exercises.catalog import EXERCISES
from exercises.spec import Exercise

from grader import __version__, untrusted
from grader.gradescope.config import ConfigError, read_config
from grader.kernels import sandbox, versions
from grader.layout import ROOT as CHECKOUT
from grader.options import DEFAULT
from grader.outputs import feedback
from grader.outputs.gradebook import write_atomic
from grader.outputs.numbers import score_text as _num
from grader.pipeline import grade_notebook, limits
from grader.results import SubmissionResult, TaskResult
from grader.seeds import seed_label
from grader.submissions import SubmissionError, identify, identify_by_name, load

@dataclass(frozen=True)
class _Graded:
    """A notebook of the submission: its file (relative to the submission), and its result, or
    ``None`` when the grader failed on it."""

    file: str
    result: SubmissionResult | None


#: Gradescope's name for Markdown output ("Output String Formatting": text, simple_format, html, md, ansi).
MARKDOWN = "md"


def student_id(metadata: dict, key: str = "email") -> tuple[str, str]:
    """Who a submission is graded for, from Gradescope's ``submission_metadata.json``, and why.

    ``key="email"``: the submitter's email, lowercased, else their user id; ``key="id"``: the
    user id. A group is graded as its member who sorts first. Without users, the submission id.

    Examples
    --------
    >>> student_id({"id": 91, "users": [{"email": "Ada@Uni.EDU", "id": 7, "name": "Ada"}]})
    ('ada@uni.edu', 'email')
    >>> student_id({"id": 91, "users": [{"email": "", "id": 7}]})
    ('gradescope-user-7', 'user id')
    >>> student_id({"id": 91, "users": [{"email": "b@uni.edu", "id": 8}, {"email": "a@uni.edu", "id": 9}]})
    ('a@uni.edu', 'email')
    >>> student_id({"id": 91})
    ('gradescope-submission-91', 'submission id')
    """
    users = metadata.get("users") if isinstance(metadata, dict) else None
    found: list[tuple[str, str]] = []
    for user in users if isinstance(users, list) else []:
        if not isinstance(user, dict):
            continue
        email = user.get("email")
        uid = user.get("id")
        if key == "email" and isinstance(email, str) and email.strip():
            found.append((email.strip().lower(), "email"))
        elif isinstance(uid, (int, str)) and not isinstance(uid, bool) and str(uid).strip():
            found.append((f"gradescope-user-{str(uid).strip()}", "user id"))
    if found:
        return min(found)
    sid = metadata.get("id") if isinstance(metadata, dict) else None
    if isinstance(sid, (int, str)) and not isinstance(sid, bool) and str(sid).strip():
        return f"gradescope-submission-{str(sid).strip()}", "submission id"
    return "gradescope-unknown", "none"


def attempt_of(metadata: dict) -> str:
    """Which attempt a submission is: its Gradescope submission id, so that every submission draws
    hidden cases of its own while a regrade of the same submission draws the same ones.

    >>> attempt_of({"id": 123456, "users": []}), attempt_of({})
    ('123456', '')
    """
    value = metadata.get("id") if isinstance(metadata, dict) else None
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        return ""
    text = str(value).strip()
    return text if text.isascii() and text.isalnum() and len(text) <= 40 else ""


def title_of(exercise: Exercise, task: str) -> str:
    """The name a student sees for a task's test: the notebook's title and the function.

    >>> title_of(EXERCISES["01_rigid_motion"], "skew")
    'Skew matrices and rigid motion: skew'
    """
    return f"{exercise.title}: {task}"


def task_feedback(result: SubmissionResult, task: TaskResult) -> str:
    """One task's feedback, exactly as ``feedback.md`` words it: its row of the table and, when a
    case failed, its section (``### `task```)."""
    one = result.with_(score=task.score, max_score=task.max_score, tasks=[task])
    lines = feedback.markdown("", [one]).splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    return "\n".join(lines[start:]).strip() + "\n"


def notebook_error(result: SubmissionResult) -> str:
    """Why a notebook could not be graded, as ``feedback.md`` says it."""
    lines = feedback.markdown("", [result]).splitlines()
    return next(line for line in lines if line.startswith("**")) + "\n"


def run(*, root: Path = Path("/autograder"), kernel_python: Path | None = None, stream=sys.stdout) -> dict:
    """Grade ``root/submission`` into ``root/results/results.json`` and return what was written.

    Never raises for a submission or a grader failure: each ends as a results file that says
    what happened (score 0 when nothing could be graded). ``stream`` gets the instructor's log.
    """
    root = Path(root)
    started = time.monotonic()
    try:
        results = _grade(root, kernel_python, stream)
    except Exception as exc:  # noqa: BLE001 - the grader failed: still a results file, with score 0
        traceback.print_exc(file=stream)
        results = _grader_failed(exc)
    results["execution_time"] = int(round(time.monotonic() - started))
    try:
        text = json.dumps(results, indent=2, allow_nan=False) + "\n"
    except (TypeError, ValueError) as exc:
        traceback.print_exc(file=stream)
        results = {**_grader_failed(exc), "execution_time": results["execution_time"]}
        text = json.dumps(results, indent=2) + "\n"
    write_atomic(root / "results" / "results.json", text)
    print(f"score {_num(results.get('score', 0))}; results in {root / 'results' / 'results.json'}", file=stream)
    return results


def _grade(root: Path, kernel_python: Path | None, stream) -> dict:
    config, secret = read_config(root / "source")
    metadata, metadata_note = _read_metadata(root / "submission_metadata.json")
    student, student_from = student_id(metadata, config["student_key"])
    notes: list[str] = [n for n in (metadata_note,) if n]
    if student_from in ("submission id", "none"):
        notes.append(f"no submitter in the metadata: graded as {student!r}, so a resubmission draws new cases")
    if kernel_python is not None and not Path(kernel_python).exists():
        notes.append(f"the kernel's Python {kernel_python} does not exist; kernels use the default")
        kernel_python = None
    attempt = attempt_of(metadata)
    options = DEFAULT.with_(cases=dict(config["cases"]), cell_timeout=config["cell_timeout"],
                            call_timeout=config["call_timeout"], kernel_python=kernel_python, workers=1,
                            attempt=attempt)
    isolation = sandbox.probe(options)
    kernel_versions = versions.kernel_versions(sandbox.kernel_python(options))  # before any student code runs
    print(f"jgrade {__version__} (from {CHECKOUT}): grading for {student} ({student_from}), attempt "
          f"{attempt or '(none)'}; {', '.join(config['notebooks'])}", file=stream)
    print(isolation.describe(), file=stream)
    print(f"kernel: {_versions_text(kernel_versions)}", file=stream)
    for note in notes:
        print(f"NOTE: {note}", file=stream)

    chosen, messages = _assign(root / "submission", config["notebooks"])
    graded: dict[str, _Graded] = {}
    errors: list[str] = []
    for name in config["notebooks"]:
        path = chosen.get(name)
        if path is None:
            continue
        result: SubmissionResult | None
        try:
            result = grade_notebook(path, student, secret, options)
        except Exception as exc:  # noqa: BLE001 - no kernel, or a grader bug: this notebook is not the student's fault
            traceback.print_exc(file=stream)
            errors.append(f"{name}: {type(exc).__name__}: {exc}")
            result = None
        graded[name] = _Graded(path.relative_to(root / "submission").as_posix(), result)
        print(f"{name}: {graded[name].file}: " + (f"{_num(result.score)} / {_num(result.max_score)}"
                                                  if result is not None else "the grader failed"), file=stream)

    tests = []
    for name in config["notebooks"]:
        tests += _tests_for(EXERCISES[name], graded.get(name), config["visibility"], secret, student, attempt)
    score = round(sum(t["score"] for t in tests), 6)
    return {
        "score": score,
        "output": _summary(config["notebooks"], graded, messages, tests),
        "output_format": MARKDOWN,
        "test_output_format": MARKDOWN,
        "test_name_format": "text",
        "stdout_visibility": "hidden",
        "tests": tests,
        "extra_data": {
            "grader_version": __version__,
            "student": student,
            "student_from": student_from,
            "attempt": attempt,
            "seed_labels": {n: seed_label(secret, student, n, attempt) for n in config["notebooks"]},
            "files": {n: g.file for n, g in graded.items()},
            "isolation": {**isolation.summary(), "warnings": list(isolation.missing)},
            "kernel_versions": kernel_versions,
            "limits": limits(options),
            "notes": notes,
            "grader_errors": errors,
        },
    }


def _tests_for(exercise: Exercise, graded_as: _Graded | None, visibility: str, secret: bytes, student: str,
               attempt: str = "") -> list[dict]:
    number = int(exercise.name[:2])
    label = seed_label(secret, student, exercise.name, attempt)
    result = graded_as.result if graded_as is not None else None
    by_name = {t.name: t for t in result.tasks} if result is not None else {}
    if graded_as is None:
        why = (f"Your submission has no notebook for **{exercise.name}** ({exercise.title}), so this task scores 0. "
               f"Hand in `{exercise.name}.ipynb`.\n")
    elif result is None:
        why = ("**The autograder failed on this notebook** — a problem on the grader's side, not in your work. "
               "Please tell your instructor.\n")
    elif not result.graded:
        why = notebook_error(result)
    else:
        why = None
    tests = []
    for i, task in enumerate(exercise.tasks, start=1):
        t = by_name.get(task.name)
        graded = why is None and t is not None
        score = float(t.score) if graded else 0.0
        extra = {"notebook": exercise.name, "task": task.name, "seed_label": label}
        if graded:
            extra.update(passed=t.passed, total=t.total, statuses=dict(t.feedback.statuses))
        tests.append({
            "name": title_of(exercise, task.name),
            "name_format": "text",
            "number": f"{number}.{i}",
            "score": score,
            "max_score": float(task.points),
            "status": "passed" if graded and t.complete else "failed",
            "output": task_feedback(result, t) if graded else (why or "This task was not graded.\n"),
            "output_format": MARKDOWN,
            "visibility": visibility,
            "extra_data": extra,
        })
    return tests


def _assign(submission: Path, notebooks: list[str]) -> tuple[dict[str, Path], list[str]]:
    """Which submitted file is graded as which notebook, and a message for every other file."""
    files, others = untrusted.walk(submission) if submission.is_dir() and not submission.is_symlink() else ([], [])
    candidates: dict[str, list[Path]] = {}
    messages: list[str] = [f"{_code(path.relative_to(submission).as_posix())} is {what}, not a notebook file: "
                           "not graded." for path, what in others]
    for path in files:
        shown = _code(path.relative_to(submission).as_posix())
        if path.suffix != ".ipynb":
            messages.append(f"{shown} is not a notebook (`.ipynb`): not graded.")
            continue
        try:
            name = identify(load(path, DEFAULT), path).name
        except SubmissionError as exc:
            try:
                name = identify_by_name(path).name  # unreadable, but named as one of the notebooks: graded as it
            except SubmissionError:
                why = str(exc).removeprefix(f"{path.name}: ")
                messages.append(f"{shown} was not graded: {why}")
                continue
        if name not in notebooks:
            messages.append(f"{shown} is {name}, which this assignment does not grade.")
            continue
        candidates.setdefault(name, []).append(path)
    chosen: dict[str, Path] = {}
    for name, paths in candidates.items():
        paths.sort(key=lambda p: (p.name != f"{name}.ipynb", len(p.relative_to(submission).parts), p.as_posix()))
        chosen[name] = paths[0]
        for other in paths[1:]:
            messages.append(f"{_code(other.relative_to(submission).as_posix())} is another {name}: only "
                            f"{_code(paths[0].relative_to(submission).as_posix())} was graded.")
    return chosen, messages


def _summary(notebooks: list[str], graded: dict[str, _Graded], messages: list[str], tests: list[dict]) -> str:
    lines = ["Each task was tried on hidden cases drawn for you; its test below says how many passed and, "
             "when one did not, which case failed first and why.", "",
             "| notebook | your file | score |", "| --- | --- | --- |"]
    for name in notebooks:
        mine = [t for t in tests if t["extra_data"]["notebook"] == name]
        got, out_of = sum(t["score"] for t in mine), sum(t["max_score"] for t in mine)
        r = graded.get(name)
        shown = _code(r.file) if r else "not submitted"
        lines.append(f"| {name} — {EXERCISES[name].title} | {shown} | {_num(got)} / {_num(out_of)} |")
    total = sum(t["score"] for t in tests)
    lines += ["", f"Total: **{_num(total)} / {_num(sum(t['max_score'] for t in tests))}**"]
    if messages:
        lines += ["", "About your files:", ""] + [f"- {m}" for m in messages]
    if any(g.result is None for g in graded.values()):
        lines += ["", "**The autograder failed on part of your submission** (a problem on the grader's side, not in "
                  "your work): please tell your instructor."]
    return "\n".join(lines) + "\n"


def _grader_failed(exc: BaseException) -> dict:
    return {
        "score": 0.0,
        "output": ("**The autograder could not grade this submission** because of a problem on the grader's side, "
                   "not in your work. Please tell your instructor.\n"),
        "output_format": MARKDOWN,
        "stdout_visibility": "hidden",
        "tests": [],
        "extra_data": {"grader_version": __version__, "error": f"{type(exc).__name__}: {exc}"[:2000]},
    }


def _read_metadata(path: Path) -> tuple[dict, str | None]:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}, f"{path} is missing"
    except (OSError, ValueError) as exc:
        return {}, f"{path} cannot be read ({type(exc).__name__})"
    return (data, None) if isinstance(data, dict) else ({}, f"{path} is not a JSON object")


def check(*, root: Path = Path("/autograder"), kernel_python: Path | None = None, stream=sys.stdout) -> int:
    """The image's self-check (run by ``setup.sh``): configuration, secret, kernel and its isolation."""
    try:
        config, _ = read_config(Path(root) / "source")
    except ConfigError as exc:
        print(f"jgrade gradescope check: {exc}", file=sys.stderr)
        return 1
    options = DEFAULT.with_(kernel_python=kernel_python)
    isolation = sandbox.probe(options)
    python = sandbox.kernel_python(options)
    print(f"jgrade {__version__} autograder: {', '.join(config['notebooks'])}; kernel Python {python}", file=stream)
    print(isolation.describe(), file=stream)
    print(f"kernel: {_versions_text(versions.kernel_versions(python))}", file=stream)
    return 0


def _versions_text(found: dict[str, str]) -> str:
    """The kernel's versions on one line, for the instructor's log.

    >>> _versions_text({"python": "3.11.7", "numpy": "2.4.6"}), _versions_text({})
    ('python 3.11.7, numpy 2.4.6', 'versions unknown (its Python could not be asked)')
    """
    return ", ".join(f"{name} {v}" for name, v in found.items()) or "versions unknown (its Python could not be asked)"


def _code(text: str) -> str:
    return untrusted.code_span(text, 200)
