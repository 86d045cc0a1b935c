"""The only place that knows the order: load, plan, run, call, decode, judge, score.

Once per submission::

    load -> plan cases and expected values (here, in a thread, while the kernel starts and runs
            the notebook; no case enters the kernel before the calls)
         -> run the notebook in its own kernel -> call each graded function on its cases
         -> decode (whitelist) -> judge (in this process) -> score -> result
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import nbformat

from exercises.catalog import EXERCISES
from exercises.checks import compare, matches_mistake
from exercises.encode import encode
from exercises.spec import Case, Exercise, Task

from . import __version__, codec, warm
from .kernel import KernelLost, Session
from .options import Options
from .seeds import rng_for, seed_label


@dataclass
class PlannedCase:
    case: Case
    expected: Any
    mistakes: list[tuple[str, str, Any]]  # (name, hint, wrong value)
    wire: dict  # what is sent into the kernel


@dataclass
class CaseResult:
    index: int
    status: str
    message: str
    mistake: str | None = None
    hint: str | None = None


class SubmissionError(Exception):
    """The submission as a whole cannot be graded (unreadable, unrecognised)."""


def content_hash(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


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
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise SubmissionError(f"{path.name}: cannot read ({exc.strerror})") from None
    if size == 0:
        raise SubmissionError(f"{path.name}: the file is empty")
    if size > options.max_notebook_bytes:
        raise SubmissionError(f"{path.name}: {size} bytes, over the limit of {options.max_notebook_bytes}")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise SubmissionError(f"{path.name}: not a notebook (the file is not UTF-8 text)") from None
    try:
        nb = nbformat.reads(text, as_version=4)
    except Exception as exc:  # noqa: BLE001 - nbformat raises several kinds for broken files
        raise SubmissionError(f"{path.name}: not a readable notebook ({type(exc).__name__}: {str(exc)[:200]})") from None
    if not isinstance(nb.get("cells"), list):
        raise SubmissionError(f"{path.name}: not a notebook (no list of cells)")
    return nb


def plan(exercise: Exercise, secret: bytes, student: str, options: Options) -> dict[str, list[PlannedCase]]:
    """Draw every task's hidden cases and compute their expected and known-wrong values."""
    planned: dict[str, list[PlannedCase]] = {}
    for task in exercise.tasks:
        rng = rng_for(secret, student, exercise.name, task.name)
        k = options.cases.get(task.name, task.k)
        items = []
        for case in task.hidden(rng, k):
            expected = task.expected(case)
            wrong = [(m.name, m.hint, value) for m, value in task.known_wrong(case, expected)]
            wire = {"args": encode(list(case.args)), "kwargs": encode(dict(case.kwargs))}
            items.append(PlannedCase(case, expected, wrong, wire))
        planned[task.name] = items
    return planned


def judge(task: Task, planned: PlannedCase, raw: dict) -> CaseResult:
    """Turn what the kernel sent for one case into a status, in this process."""
    index = raw["index"]
    status = raw.get("status")
    message = str(raw.get("message", ""))[:600]
    if status == "not_implemented":
        return CaseResult(index, "raised", "not implemented yet (it raises NotImplementedError)")
    if status in ("raised", "missing", "timeout", "kernel_died", "bad_output"):
        return CaseResult(index, status, message)
    if status != "returned":
        return CaseResult(index, "bad_output", "the harness sent an unexpected message")
    try:
        value = codec.decode(raw.get("value"))
    except codec.DecodeError as exc:
        return CaseResult(index, "bad_output", f"the returned value cannot be read: {exc}")
    if isinstance(value, codec.Unsupported) or _holds_unsupported(value):
        return CaseResult(index, "bad_output", f"returned a value of an unsupported type ({_unsupported_name(value)})")
    try:
        ok, why = compare(task.compare, planned.expected, value, **task.compare_options)
    except Exception as exc:  # noqa: BLE001 - a value the comparison chokes on is a wrong value
        ok, why = False, f"the returned value could not be compared ({type(exc).__name__})"
    if ok:
        return CaseResult(index, "passed", "")
    for name, hint, wrong in planned.mistakes:
        try:
            same = matches_mistake(task.compare, planned.expected, wrong, value, **task.compare_options)
        except Exception:  # noqa: BLE001
            same = False
        if same:
            return CaseResult(index, "wrong", why, mistake=name, hint=hint)
    return CaseResult(index, "wrong", why)


def grade_notebook(path: Path, student: str, secret: bytes, options: Options, timings: dict | None = None) -> dict:
    """Grade one submitted notebook; always returns a result, with ``error`` set when it could not be graded.

    ``timings``, when given, receives the seconds spent per phase (for ``make bench``); they are
    kept out of the result so that a regrade is byte-identical.
    """
    path = Path(path)
    started = time.perf_counter()
    clock = timings if timings is not None else {}

    def lap(phase: str, since: float) -> float:
        now = time.perf_counter()
        clock[phase] = clock.get(phase, 0.0) + now - since
        return now
    base = {"student": student, "notebook": path.stem, "score": 0.0, "max_score": 0.0, "tasks": [],
            "error": None, "seed": None, "grader_version": __version__, "file": path.name}
    try:
        nb = load(path, options)
        exercise = identify(nb, path)
    except SubmissionError as exc:
        base["error"] = str(exc)
        try:
            by_name = identify_by_name(path)
            base.update(notebook=by_name.name, max_score=by_name.max_score)
        except SubmissionError:
            pass
        return base
    base.update(notebook=exercise.name, max_score=exercise.max_score, seed=seed_label(secret, student, exercise.name))
    t = lap("load", started)
    warm.prepare(options)  # this process's warm parent imports the libraries while we plan
    # the cases and their expected values are computed here while the kernel starts and runs the
    # notebook (SymPy's work overlaps the kernel's); nothing of them enters the kernel before its calls
    planner = cf.ThreadPoolExecutor(1, thread_name_prefix="jgrade-plan")
    planning = planner.submit(_timed, plan, exercise, secret, student, options)
    planner.shutdown(wait=False)
    session = Session(nb, options)
    results: dict[str, list[CaseResult]] = {t.name: [] for t in exercise.tasks}
    out_of_restarts = None
    try:
        try:
            session.start()
        except Exception as exc:  # noqa: BLE001 - no kernel at all is an infrastructure failure
            raise RuntimeError(f"could not start a kernel ({options.kernel_name}): {exc}") from exc
        t = lap("kernel_start", t)
        out_of_restarts = _run_with_restarts(session, options)
        t = lap("notebook_run", t)
        planned, clock["plan"] = planning.result()
        t = lap("plan_wait", t)
        for task in exercise.tasks:
            items = planned[task.name]
            wire = [p.wire for p in items]
            first = 0
            unstoppable = False
            while first < len(items) and out_of_restarts is None:
                try:
                    raws = session.call(task.name, wire, first)
                    lost = None
                except KernelLost as exc:
                    raws = getattr(exc, "results", [])
                    lost = exc
                t = lap("calls", t)
                for raw in raws:
                    if first <= raw["index"] < len(items):
                        results[task.name].append(judge(task, items[raw["index"]], raw))
                t = lap("judging", t)
                first = first + len(raws)
                if lost is None:
                    break
                if lost.reason == "timeout":
                    unstoppable = True  # it defeats the per-call alarm: do not spend a restart on each case
                if session.log.restarts >= options.max_restarts:
                    out_of_restarts = f"the kernel had to be restarted {session.log.restarts} times; grading stopped"
                    break
                session.restart()
                out_of_restarts = _run_with_restarts(session, options)
                if unstoppable:
                    break
            done = {r.index for r in results[task.name]}
            for i in range(len(items)):
                if i in done:
                    continue
                if out_of_restarts:
                    results[task.name].append(CaseResult(i, "kernel_died", out_of_restarts))
                elif unstoppable:
                    results[task.name].append(CaseResult(
                        i, "timeout", "not run: an earlier case of this task hung and could not be stopped"))
                else:
                    results[task.name].append(CaseResult(
                        i, "bad_output", "no result came back for this case (the notebook may have removed or "
                        "replaced what the grader uses to call its functions)"))
            results[task.name].sort(key=lambda r: r.index)
    finally:
        planning.cancel()
        session.close()
        t = lap("kernel_stop", t)
    tasks = [_task_result(t, planned[t.name], results[t.name]) for t in exercise.tasks]
    base.update(tasks=tasks, score=round(sum(t["score"] for t in tasks), 6))
    base["run"] = {"cells_run": session.log.cells_run, "cells_raised": session.log.cells_raised,
                   "cells_timed_out": session.log.cells_timed_out,
                   "cells_that_killed_the_kernel": session.log.cells_killed_kernel,
                   "restarts": session.log.restarts,
                   "output_dropped": session.log.output_dropped,
                   "isolation": session.isolation.summary() if session.isolation else None,
                   "limits": limits(options)}
    return base  # no timings in the result: a regrade must be byte-identical


def _timed(f, *args):
    start = time.perf_counter()
    return f(*args), time.perf_counter() - start


def limits(options: Options) -> dict:
    """The limits a kernel ran under, reported with each result."""
    return {"cell_timeout_s": options.cell_timeout, "call_timeout_s": options.call_timeout,
            "memory_mib": options.memory_mib, "processes": options.max_processes, "file_mib": options.max_file_mib,
            "cpu_s": options.cpu_seconds, "output_bytes": options.max_output_bytes,
            "value_bytes": options.max_value_bytes, "restarts": options.max_restarts}


def identify_by_name(path: Path) -> Exercise:
    """The exercise whose number (``03``) or name the file's name starts with."""
    stem = Path(path).stem
    for canonical, exercise in EXERCISES.items():
        if stem == canonical or stem.startswith(canonical[:3]):
            return exercise
    raise SubmissionError(stem)


def _run_with_restarts(session: Session, options: Options) -> str | None:
    """Run the notebook, restarting the kernel (without the offending cell) when it is lost."""
    while True:
        try:
            session.run_notebook()
            return None
        except KernelLost:
            if session.log.restarts >= options.max_restarts:
                return f"the kernel had to be restarted {session.log.restarts} times while running the notebook; grading stopped"
            session.restart()


def _task_result(task: Task, planned: list[PlannedCase], results: list[CaseResult]) -> dict:
    total = len(planned)
    passed = sum(r.status == "passed" for r in results)
    score = round(task.points * passed / total, 6) if total else 0.0
    counts: dict[str, int] = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    first_bad = next((r for r in results if r.status != "passed"), None)
    feedback: dict[str, Any] = {"statuses": counts}
    if first_bad is not None:
        case = planned[first_bad.index].case
        feedback["first_failure"] = {
            "case": first_bad.index + 1,
            "label": case.label,
            "inputs": _jsonable(case.shown),
            "status": first_bad.status,
            "message": first_bad.message,
        }
        if first_bad.mistake:
            feedback["first_failure"]["mistake"] = first_bad.mistake
            feedback["first_failure"]["hint"] = first_bad.hint
    mistakes: dict[str, int] = {}
    for r in results:
        if r.mistake:
            mistakes[r.mistake] = mistakes.get(r.mistake, 0) + 1
    if mistakes:
        feedback["mistakes"] = mistakes
    return {"name": task.name, "score": score, "max_score": float(task.points), "passed": passed, "total": total,
            "feedback": feedback}


def _holds_unsupported(value) -> bool:
    if isinstance(value, codec.Unsupported):
        return True
    if isinstance(value, (list, tuple)):
        return any(_holds_unsupported(v) for v in value)
    return False


def _unsupported_name(value) -> str:
    if isinstance(value, codec.Unsupported):
        return value.type_name
    for v in value:
        if _holds_unsupported(v):
            return _unsupported_name(v)
    return "?"


def _jsonable(x):
    import json

    try:
        json.dumps(x, allow_nan=False)
        return x
    except (TypeError, ValueError):
        return json.loads(json.dumps(x, default=str, allow_nan=True).replace("NaN", "null"))
