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
import inspect
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import nbformat

from exercises.catalog import EXERCISES
from exercises.checks import case_record, compare, findings, generic_hypotheses, matches_mistake, name_mistake, ruled_out
from exercises.encode import encode
from exercises.spec import Case, Exercise, Task

from . import __version__, bounded, codec, untrusted, warm
from .kernel import KernelLost, Session
from .options import Options
from .seeds import rng_for, seed_label


@dataclass
class PlannedCase:
    case: Case
    expected: Any
    mistakes: list[tuple[str, str, Any]]  # (name, hint, wrong value) of the known mistakes wrong here
    wire: dict  # what is sent into the kernel
    #: Where a comparison draws its own test points (SymPy answers): from the student's seed,
    #: so that no one can know them in advance.
    seed: int = 0
    #: The generic wrong answers (transposed, negated, in the other frame...) wrong here, as
    #: ``(name, hint, value)``; none named like a known mistake.
    generic: list[tuple[str, str, Any]] = field(default_factory=list)


@dataclass
class CaseResult:
    index: int
    status: str
    message: str
    mistake: str | None = None
    hint: str | None = None
    #: The names of the hypotheses (known mistakes, then generic ones) the wrong answer equals.
    matched: list[str] = field(default_factory=list)
    #: What else the wrong answer shows (``checks.findings``), as ``[name, hint]`` pairs.
    found: list[list[str]] = field(default_factory=list)
    #: Whether the name (set for the task as a whole, ``name_task``) is a generic diagnosis.
    generic: bool = False


class SubmissionError(Exception):
    """The submission as a whole cannot be graded (unreadable, unrecognised)."""


def content_hash(path: Path, limit: int = Options.max_notebook_bytes) -> str:
    """SHA-256 of the bytes the grader would read; for a file it refuses, a digest of why (so an
    unchanged refusal is reused too, and reading stops at ``limit`` + 1 bytes)."""
    try:
        return hashlib.sha256(untrusted.read_bytes(Path(path), limit)).hexdigest()
    except untrusted.Refused as exc:
        return "refused-" + hashlib.sha256(str(exc).encode()).hexdigest()[:32]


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
    """The notebook in ``path``: a regular file (never a link followed), read up to the size limit.

    Every problem is a ``SubmissionError`` whose message names the file and the problem, and
    never quotes the file's content (it could be anything the grader can read).
    """
    path = Path(path)
    try:
        data = untrusted.read_bytes(path, options.max_notebook_bytes)
    except untrusted.Refused as exc:
        raise SubmissionError(f"{path.name}: {exc}") from None
    if not data.strip():
        raise SubmissionError(f"{path.name}: the file is empty")
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is no reason to fail
    except UnicodeDecodeError:
        raise SubmissionError(f"{path.name}: not a notebook (the file is not UTF-8 text)") from None
    try:
        nb = nbformat.reads(text, as_version=4)
    except Exception as exc:  # noqa: BLE001 - nbformat raises several kinds for broken files
        raise SubmissionError(f"{path.name}: not a readable notebook ({_why_unreadable(exc)})") from None
    if not isinstance(nb.get("cells"), list):
        raise SubmissionError(f"{path.name}: not a notebook (no list of cells)")
    return nb


def _why_unreadable(exc: Exception) -> str:
    """What was wrong with a broken notebook, in words that quote nothing of the file."""
    import json

    if isinstance(exc, json.JSONDecodeError) or "JSON" in type(exc).__name__:
        inner = exc.__cause__ or exc.__context__ or exc
        if isinstance(inner, json.JSONDecodeError):
            return f"not valid JSON: {inner.msg} at line {inner.lineno}, column {inner.colno}"
        return "not valid JSON"
    return f"{type(exc).__name__}: the file does not have a notebook's structure"


def plan(exercise: Exercise, secret: bytes, student: str, options: Options) -> dict[str, list[PlannedCase]]:
    """Draw every task's hidden cases and compute their expected and known-wrong values.

    The cases come from the student's seed (and the attempt, ``options.attempt``) and are put
    in an order drawn from it too: a case's position says nothing about its answer.
    """
    planned: dict[str, list[PlannedCase]] = {}
    for task in exercise.tasks:
        rng = rng_for(secret, student, exercise.name, task.name, options.attempt)
        k = options.cases.get(task.name, task.k)
        cases = task.hidden(rng, k)
        order = rng.permutation(len(cases))
        seeds = rng.integers(0, 2**62, size=len(cases))
        items = []
        for j, seed in zip(order, seeds):
            case = cases[int(j)]
            expected = task.expected(case)
            wrong = [(m.name, m.hint, value) for m, value in task.known_wrong(case, expected)]
            wire = {"args": encode(list(case.args)), "kwargs": encode(dict(case.kwargs))}
            items.append(PlannedCase(case, expected, wrong, wire, int(seed), _generic(task, case, expected)))
        planned[task.name] = items
    return planned


def judge(task: Task, planned: PlannedCase, raw: dict) -> CaseResult:
    """Turn what the kernel sent for one case into a status, in this process.

    A hidden case's message says where and how the answer is wrong, never the expected value
    (``reveal=False``): feedback must not teach the answers of cases a student could meet again.
    A wrong answer's result lists the known mistakes and generic hypotheses it equals
    (``matched``) and what else it shows (``found``); no name is given here, from one case:
    ``name_task`` names the mistake from all the task's cases.
    """
    index = raw["index"]
    status = raw.get("status")
    message = str(raw.get("message", ""))[:600]
    if status == "not_implemented":
        return CaseResult(index, "raised", "not implemented yet (it raises NotImplementedError)")
    if status in ("raised", "missing", "timeout", "kernel_died", "bad_output"):
        return CaseResult(index, status, message)
    if status != "returned":
        return CaseResult(index, "bad_output", "the harness sent an unexpected message")
    changed = raw.get("changed")
    if changed:
        names = ", ".join(str(c)[:40] for c in changed[:6]) if isinstance(changed, list) else "?"
        which = "argument" if isinstance(changed, list) and len(changed) == 1 else "arguments"
        return CaseResult(index, "wrong", f"your function changed its {which} {names} in place; a graded function "
                          "must leave the arrays it is given as they were (work on a copy)")
    try:
        value = codec.decode(raw.get("value"))
    except codec.DecodeError as exc:
        return CaseResult(index, "bad_output", f"the returned value cannot be read: {exc}")
    except Exception as exc:  # noqa: BLE001 - whatever a hostile value makes the decoder raise is a bad value
        return CaseResult(index, "bad_output", f"the returned value cannot be read ({type(exc).__name__})")
    if isinstance(value, codec.Unsupported) or _holds_unsupported(value):
        return CaseResult(index, "bad_output", f"returned a value of an unsupported type ({_unsupported_name(value)})")
    knobs = {**task.compare_options, "seed": planned.seed}
    try:
        ok, why = compare(task.compare, planned.expected, value, reveal=False, **knobs)
    except Exception as exc:  # noqa: BLE001 - a value the comparison chokes on is a wrong value
        ok, why = False, f"the returned value could not be compared ({type(exc).__name__})"
    if ok:
        return CaseResult(index, "passed", "")
    matched = []
    for name, _, wrong in _hypotheses(task, planned):
        try:
            same = matches_mistake(task.compare, planned.expected, wrong, value, **knobs)
        except Exception:  # noqa: BLE001 - a value the comparison chokes on matches nothing
            same = False
        if same:
            matched.append(name)
    found = [[n, h] for n, h in findings(task.compare, planned.expected, value, planned.case.args,
                                          **task.compare_options)]
    return CaseResult(index, "wrong", why, matched=matched, found=found)


def _generic(task: Task, case: Case, expected: Any) -> list[tuple[str, str, Any]]:
    """The generic wrong answers of a case that differ from ``expected``, none named like a known mistake."""
    try:
        names = list(inspect.signature(task.reference).parameters)
    except (TypeError, ValueError):
        names = None
    declared = {m.name for m in task.mistakes}
    return [g for g in generic_hypotheses(task.compare, expected, case.args, names, **task.compare_options)
            if g[0] not in declared]


def _hypotheses(task: Task, planned: PlannedCase) -> list[tuple[str, str, Any]]:
    declared = {name for name, _, _ in planned.mistakes}
    return list(planned.mistakes) + [g for g in planned.generic if g[0] not in declared]


def name_task(task: Task, planned: list[PlannedCase], results: list[CaseResult]) -> list[CaseResult]:
    """The task's results with its mistake named on every wrong case, when one name fits all its cases.

    A known mistake is named when the answer equals it on every failed case and passes every case
    where it would be right too, and no other known mistake fits as well; failing that, the
    generic diagnoses that fit every case (``checks.name_mistake``). Nothing is named when a case
    raised, timed out or could not be read, nor when no name fits every case.
    """
    by_index = {r.index: r for r in results}
    records, hints, generic = [], {}, set()
    for i, p in enumerate(planned):
        r = by_index.get(i)
        status = r.status if r is not None else "missing"
        for name, hint, _ in p.mistakes:
            hints.setdefault(name, hint)
        for name, hint, _ in p.generic:
            hints.setdefault(name, hint)
            generic.add(name)
        found = []
        if r is not None:
            for name, hint in r.found:
                hints.setdefault(name, hint)
                generic.add(name)
                found.append(name)
        ruled = ruled_out(task.compare, p.expected, p.case.args) if status == "passed" else []
        records.append(case_record(status, [m[0] for m in p.mistakes], [g[0] for g in p.generic],
                                   r.matched if r is not None else [], found, ruled))
    named = name_mistake(records)
    if not named:
        return results
    is_generic = not (len(named) == 1 and named[0] not in generic)
    name = " / ".join(named)
    hint = "; equally, ".join(hints[n] for n in named) if is_generic else hints[named[0]]
    return [CaseResult(r.index, r.status, r.message, name, hint, r.matched, r.found, is_generic)
            if r.status == "wrong" else r for r in results]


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
    if options.attempt:
        base["attempt"] = options.attempt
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
    base.update(notebook=exercise.name, max_score=exercise.max_score,
                seed=seed_label(secret, student, exercise.name, options.attempt))
    lapped = lap("load", started)
    warm.prepare(options)  # this process's warm parent imports the libraries while we plan
    # the cases and their expected values are computed here while the kernel starts and runs the
    # notebook (SymPy's work overlaps the kernel's); nothing of them enters the kernel before its calls
    planner = cf.ThreadPoolExecutor(1, thread_name_prefix="jgrade-plan")
    planning = planner.submit(_timed, plan, exercise, secret, student, options)
    planner.shutdown(wait=False)
    session = Session(nb, options)
    deadline = time.monotonic() + options.submission_seconds
    results: dict[str, dict[int, CaseResult]] = {task.name: {} for task in exercise.tasks}
    planned: dict[str, list[PlannedCase]] = {}
    try:
        try:
            session.start()
        except Exception as exc:  # noqa: BLE001 - no kernel at all is an infrastructure failure
            raise RuntimeError(f"could not start a kernel ({options.kernel_name}): {exc}") from exc
        lapped = lap("kernel_start", lapped)
        given_up = _run_with_restarts(session, options, deadline)
        lapped = lap("notebook_run", lapped)
        planned, clock["plan"] = planning.result()
        lapped = lap("plan_wait", lapped)
        broken = False  # the last task left the kernel dead or stuck
        for task in exercise.tasks:
            if broken and given_up is None:
                given_up = _restart(session, options, deadline)
            calls = _TaskCalls(session, task, planned[task.name], results[task.name], options, deadline, clock)
            given_up, broken = calls.run(given_up)
            lapped = time.perf_counter()
    finally:
        planning.cancel()
        session.close()
        lap("kernel_stop", lapped)
    tasks = [_task_result(t, planned[t.name], sorted(results[t.name].values(), key=lambda r: r.index))
             for t in exercise.tasks]
    base.update(tasks=tasks, score=round(sum(t["score"] for t in tasks), 6))
    base["run"] = {"cells_run": session.log.cells_run, "cells_raised": session.log.cells_raised,
                   "cells_timed_out": session.log.cells_timed_out,
                   "cells_that_killed_the_kernel": session.log.cells_killed_kernel,
                   "cells_skipped_over_budget": session.log.cells_over_budget,
                   "restarts": session.log.restarts,
                   "output_dropped": session.log.output_dropped,
                   "killed_for_memory": session.log.memory_killed,
                   "memory_guard": session.log.memory_guard,
                   "isolation": session.isolation.summary() if session.isolation else None,
                   "limits": limits(options)}
    return base  # no timings in the result: a regrade must be byte-identical


@dataclass(frozen=True)
class GivenUp:
    """Why cases were not tried: the status and message each of them gets."""

    status: str
    message: str


class _TaskCalls:
    """One task's calls: every case gets exactly one result, the first the kernel sent for it.

    A kernel lost on a case costs that case; the kernel is restarted (the notebook re-run) and
    the task goes on with its next case, at most ``max_restarts`` times per task. The task's
    remaining cases are then given up, and the next task starts in a fresh kernel.

    The cases go to the kernel in one call, and a kernel that dies takes with it the results it
    had not sent yet: which case killed it is then unknown. So the first death in a multi-case
    call costs no case, and from then on the task's cases go one per call, where a death is
    that case's for sure.
    """

    def __init__(self, session: Session, task: Task, items: list[PlannedCase], got: dict[int, CaseResult],
                 options: Options, deadline: float, clock: dict):
        self.session, self.task, self.items, self.got = session, task, items, got
        self.options, self.deadline, self.clock = options, deadline, clock

    def run(self, given_up: GivenUp | None) -> tuple[GivenUp | None, bool]:
        """Call and judge until every case has a result. Returns why the submission was given up
        (``None`` while it is not) and whether the kernel was left dead or stuck."""
        restarts = 0
        one_by_one = False  # after a death in a call of many cases: one case per call
        stopped: GivenUp | None = None  # why this task's remaining cases are not tried
        lost = None
        while given_up is None and stopped is None:
            pending = [i for i in range(len(self.items)) if i not in self.got]
            if not pending:
                break
            raws, lost = self._call(pending[0], alone=one_by_one)
            guessed = lost is not None and lost.reason == "kernel_died" and not one_by_one
            if guessed:  # the case blamed is only the first without a result: not judged, not counted
                raws = [r for r in raws if r.get("status") != "kernel_died"]
                one_by_one = True
            self._judge(raws)
            if lost is None:
                if one_by_one:
                    continue
                break
            if lost.reason == "timeout":  # it defeats the per-call alarm: do not spend a restart on each case
                stopped = GivenUp("timeout", "not run: an earlier case of this task hung and could not be stopped")
            elif restarts >= self.options.max_restarts:
                stopped = GivenUp("kernel_died", f"not run: the kernel was lost {restarts + 1} times on this "
                                  "task's cases; the rest of the task was given up")
            elif len(self.got) < len(self.items):
                restarts += not guessed
                given_up = _restart(self.session, self.options, self.deadline)
                lost = None
        for i in range(len(self.items)):
            if i not in self.got:
                why = given_up or stopped or GivenUp(
                    "bad_output", "no result came back for this case (the notebook may have removed or replaced "
                    "what the grader uses to call its functions)")
                self.got[i] = CaseResult(i, why.status, why.message)
        return given_up, lost is not None

    def _call(self, first: int, alone: bool = False) -> tuple[list[dict], KernelLost | None]:
        """The kernel's results for the cases from ``first`` on (only case ``first`` when ``alone``)."""
        start = time.perf_counter()
        wires = [self.items[first].wire] if alone else [p.wire for p in self.items]
        try:
            raws, lost = self.session.call(self.task.name, wires, 0 if alone else first), None
        except KernelLost as exc:
            raws, lost = getattr(exc, "results", []), exc
        except Exception:  # noqa: BLE001 - something the kernel sent broke the call: a kernel to replace
            raws, lost = [{"index": 0 if alone else first, "status": "bad_output",
                           "message": "the kernel sent something that cannot be read"}], KernelLost("bad_output")
        if alone:  # its one result, under the case's own index (any other index is forged)
            raws = [{**r, "index": first} for r in raws if isinstance(r, dict) and type(r.get("index")) is int
                    and r["index"] == 0][:1]
        self.clock["calls"] = self.clock.get("calls", 0.0) + time.perf_counter() - start
        return raws, lost

    def _judge(self, raws: list[dict]) -> None:
        """Judge the first result for each case not judged yet; ignore every other."""
        start = time.perf_counter()
        fresh: dict[int, dict] = {}
        for raw in raws:
            index = raw.get("index") if isinstance(raw, dict) else None
            if isinstance(index, int) and not isinstance(index, bool) and 0 <= index < len(self.items) \
                    and index not in self.got and index not in fresh:
                fresh[index] = raw
        self.got.update(judge_all(self.task, self.items, list(fresh.values()), self.options))
        self.clock["judging"] = self.clock.get("judging", 0.0) + time.perf_counter() - start


def judge_all(task: Task, items: list[PlannedCase], raws: list[dict], options: Options) -> dict[int, CaseResult]:
    """Judge each raw result (one per case index); costly SymPy answers under a bound, in a child process.

    A number array costs what its (capped) size costs; a SymPy answer can cost anything its
    author wants: one that is not cheap for sure (``codec.cheap_to_judge``) is decoded and
    compared in ``bounded.run_bounded``.
    """
    out: dict[int, CaseResult] = {}
    costly = []
    for r in raws:
        if codec.cheap_to_judge(r.get("value")):
            out[r["index"]] = judge(task, items[r["index"]], r)
        else:
            costly.append(r)
    if costly:
        def work(raw):
            return asdict(judge(task, items[raw["index"]], raw))

        def overrun(raw, why):
            return asdict(CaseResult(raw["index"], "wrong", f"{why}; an answer of that size is not accepted"))

        for value in bounded.run_bounded(work, costly, seconds=options.judge_seconds,
                                         total_seconds=4 * options.judge_seconds, on_overrun=overrun):
            result = CaseResult(**value)
            out[result.index] = result
    return out


def _restart(session: Session, options: Options, deadline: float) -> GivenUp | None:
    """A fresh kernel that has run the notebook; or why there is none."""
    if time.monotonic() >= deadline:
        return _out_of_time(options)
    session.restart()
    return _run_with_restarts(session, options, deadline)


def _out_of_time(options: Options) -> GivenUp:
    return GivenUp("timeout", f"not run: the submission used up its time budget ({options.submission_seconds:g} s, "
                   "restarts included)")


def _timed(f, *args):
    start = time.perf_counter()
    return f(*args), time.perf_counter() - start


def limits(options: Options) -> dict:
    """The limits a kernel ran under, reported with each result."""
    return {"cell_timeout_s": options.cell_timeout, "call_timeout_s": options.call_timeout,
            "memory_mib": options.memory_mib, "processes": options.max_processes, "file_mib": options.max_file_mib,
            "cpu_s": options.cpu_seconds, "output_bytes": options.max_output_bytes,
            "value_bytes": options.max_value_bytes, "restarts": options.max_restarts,
            "notebook_s": options.notebook_seconds, "submission_s": options.submission_seconds,
            "judge_s": options.judge_seconds}


def identify_by_name(path: Path) -> Exercise:
    """The exercise whose number (``03``) or name the file's name starts with."""
    stem = Path(path).stem
    for canonical, exercise in EXERCISES.items():
        if stem == canonical or stem.startswith(canonical[:3]):
            return exercise
    raise SubmissionError(stem)


def _run_with_restarts(session: Session, options: Options, deadline: float) -> GivenUp | None:
    """Run the notebook, restarting the kernel (without the offending cell) when it is lost."""
    restarts = 0
    while True:
        try:
            session.run_notebook()
            return None
        except KernelLost:
            if restarts >= options.max_restarts:
                return GivenUp("kernel_died", f"the kernel had to be restarted {restarts} times while running the "
                               "notebook; grading stopped")
            if time.monotonic() >= deadline:
                return _out_of_time(options)
            restarts += 1
            session.restart()


def _task_result(task: Task, planned: list[PlannedCase], results: list[CaseResult]) -> dict:
    results = name_task(task, planned, results)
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
            if first_bad.generic:
                feedback["first_failure"]["diagnosis"] = True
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
