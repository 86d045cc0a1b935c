"""The only place that knows the order: load, plan, run, call, decode, judge, score.

Once per submission::

    load -> plan cases and expected values (here, in a thread, while the kernel starts and runs
            the notebook; no case enters the kernel before the calls)
         -> run the notebook in its own kernel -> call each graded function on its cases
         -> decode (whitelist) -> judge (in this process) -> score -> result
"""

from __future__ import annotations

import concurrent.futures as cf
import time
from dataclasses import dataclass
from pathlib import Path

from exercises.spec import Exercise, Task

from grader import __version__
from grader.judging.cases import PlannedCase, plan
from grader.judging.verdicts import CaseResult, judge_all, name_task
from grader.kernels import sandbox, versions, warm
from grader.kernels.session import KernelLost, Session
from grader.options import Options
from grader.results import FirstFailure, RunLog, SubmissionResult, TaskFeedback, TaskResult
from grader.seeds import seed_label
from grader.submissions import SubmissionError, identify, identify_by_name, load


def grade_notebook(path: Path, student: str, secret: bytes, options: Options,
                   timings: dict | None = None) -> SubmissionResult:
    """Grade one submitted notebook; always returns a result, with ``error`` set when it could not be graded.

    ``timings``, when given, receives the seconds spent per phase (for ``make bench``); they are
    kept out of the result so that a regrade is byte-identical.
    """
    path = Path(path)
    clock = _Clock(timings)
    try:
        nb = load(path, options)
        exercise = identify(nb, path)
    except SubmissionError as exc:
        return _refused(path, student, str(exc), options)
    clock.lap("load")
    warm.prepare(options)  # this process's warm parent imports the libraries while we plan
    # read from the kernel's environment before any student code runs (once per process), never asked of a kernel
    kernel_versions = versions.kernel_versions(sandbox.kernel_python(options))
    # the cases and their expected values are computed here while the kernel starts and runs the
    # notebook (SymPy's work overlaps the kernel's); nothing of them enters the kernel before its calls
    planner = cf.ThreadPoolExecutor(1, thread_name_prefix="jgrade-plan")
    planning = planner.submit(_timed, plan, exercise, secret, student, options)
    planner.shutdown(wait=False)
    results: dict[str, dict[int, CaseResult]] = {task.name: {} for task in exercise.tasks}
    try:
        with Session(nb, options) as session:  # KernelStartFailed when none starts: the grader's failure
            clock.lap("kernel_start")
            planned = _call_every_task(session, exercise, planning, results, options, clock)
    finally:
        planning.cancel()
        clock.lap("kernel_stop")
    tasks = [_task_result(t, planned[t.name], sorted(results[t.name].values(), key=lambda r: r.index))
             for t in exercise.tasks]
    run = _run_log(session, options, kernel_versions)  # no timings: a regrade is byte-identical
    return SubmissionResult(student, exercise.name, round(sum(t.score for t in tasks), 6), exercise.max_score,
                            tasks, None, seed_label(secret, student, exercise.name, options.attempt), __version__,
                            options.attempt, run)


def _call_every_task(session: Session, exercise: Exercise, planning: cf.Future, results: dict[str, dict],
                     options: Options, clock: _Clock) -> dict[str, list[PlannedCase]]:
    """Run the notebook, then call each task's function on its cases; ``results`` gets every case's
    result. Returns the planned cases (waited for once the notebook has run)."""
    deadline = time.monotonic() + options.submission_seconds
    given_up = _run_with_restarts(session, options, deadline)
    clock.lap("notebook_run")
    planned, clock.seconds["plan"] = planning.result()
    clock.lap("plan_wait")
    broken = False  # the last task left the kernel dead or stuck
    for task in exercise.tasks:
        if broken and given_up is None:
            given_up = _restart(session, options, deadline)
        calls = _TaskCalls(session, task, planned[task.name], results[task.name], options, deadline, clock.seconds)
        given_up, broken = calls.run(given_up)
        clock.restart()
    return planned


class _Clock:
    """Seconds per phase, added up into ``seconds`` (a caller's dict, or a private one)."""

    def __init__(self, seconds: dict | None):
        self.seconds = seconds if seconds is not None else {}
        self._since = time.perf_counter()

    def lap(self, phase: str) -> None:
        now = time.perf_counter()
        self.seconds[phase] = self.seconds.get(phase, 0.0) + now - self._since
        self._since = now

    def restart(self) -> None:
        self._since = time.perf_counter()


def _refused(path: Path, student: str, error: str, options: Options) -> SubmissionResult:
    """The result of a notebook that could not be read or recognised: scored against the notebook its
    file name names, when it names one."""
    try:
        by_name = identify_by_name(path)
        notebook, max_score = by_name.name, by_name.max_score
    except SubmissionError:
        notebook, max_score = path.stem, 0.0
    return SubmissionResult.refused(student, notebook, max_score, error, attempt=options.attempt)


def _run_log(session: Session, options: Options, kernel_versions: dict[str, str]) -> RunLog:
    log = session.log
    return RunLog(log.cells_run, log.cells_raised, log.cells_timed_out, log.cells_killed_kernel,
                  log.cells_over_budget, log.restarts, log.output_dropped, log.memory_killed, log.memory_guard,
                  session.isolation.summary() if session.isolation else None, limits(options),
                  kernel_versions=kernel_versions)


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


def _task_result(task: Task, planned: list[PlannedCase], results: list[CaseResult]) -> TaskResult:
    results = name_task(task, planned, results)
    total = len(planned)
    passed = sum(r.status == "passed" for r in results)
    score = round(task.points * passed / total, 6) if total else 0.0
    counts: dict[str, int] = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    first_bad = next((r for r in results if r.status != "passed"), None)
    first = None
    if first_bad is not None:
        case = planned[first_bad.index].case
        first = FirstFailure(first_bad.index + 1, case.label, _jsonable(case.shown), first_bad.status,
                             first_bad.message, first_bad.mistake, first_bad.hint if first_bad.mistake else None,
                             bool(first_bad.mistake and first_bad.generic))
    mistakes: dict[str, int] = {}
    for r in results:
        if r.mistake:
            mistakes[r.mistake] = mistakes.get(r.mistake, 0) + 1
    return TaskResult(task.name, score, float(task.points), passed, total, TaskFeedback(counts, first, mistakes))


def _jsonable(x):
    import json

    try:
        json.dumps(x, allow_nan=False)
        return x
    except (TypeError, ValueError):
        return json.loads(json.dumps(x, default=str, allow_nan=True).replace("NaN", "null"))
