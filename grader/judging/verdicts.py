"""Verdicts: what the kernel sent for a case, decoded and compared in this process, and the task's mistake named.

``judge`` turns one raw result into a :class:`CaseResult` (a status, a message, the hypotheses
the wrong answer equals); ``judge_all`` does it for many, costly SymPy answers under a bound in a
child process; ``name_task`` names a mistake from all of a task's cases at once.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from exercises.checks import (case_record, compare, explain_raised, findings, matches_mistake, may_also_be_right,
                              name_mistake, ruled_out)
from exercises.spec import Task

from grader.judging import bounded, codec
from grader.judging.cases import PlannedCase, argument_names, hypotheses
from grader.options import Options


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


#: What a case of a function the student has not written yet says (its stub raises NotImplementedError).
NOT_IMPLEMENTED = "not implemented yet (it raises NotImplementedError)"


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
        return CaseResult(index, "raised", NOT_IMPLEMENTED)
    if status == "raised":  # what the exception's text and the case's arguments say, when they say anything
        said = explain_raised(message, planned.case.args, argument_names(task))
        return CaseResult(index, status, message, found=[list(said)] if said else [])
    if status in ("missing", "timeout", "kernel_died", "bad_output"):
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
    for name, _, wrong in hypotheses(task, planned):
        try:
            same = matches_mistake(task.compare, planned.expected, wrong, value, **knobs)
        except Exception:  # noqa: BLE001 - a value the comparison chokes on matches nothing
            same = False
        if same:
            matched.append(name)
    found = [[n, h] for n, h in findings(task.compare, planned.expected, value, planned.case.args, **knobs)]
    return CaseResult(index, "wrong", why, matched=matched, found=found)


def name_task(task: Task, planned: list[PlannedCase], results: list[CaseResult]) -> list[CaseResult]:
    """The task's results with its mistake named on every wrong case, when one name fits all its cases.

    A known mistake is named when the answer equals it on every failed case and passes every case
    where it would be right too, and no other known mistake fits as well; failing that, the
    generic diagnoses that fit every case (``checks.name_mistake``). Nothing is named when a case
    raised, timed out or could not be read, nor when no name fits every case.
    """
    by_index = {r.index: r for r in results}
    if len(by_index) == len(planned) and all(r.status == "passed" for r in results):
        return results  # nothing to name, and no known-wrong value needs working out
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
        records.append(case_record(status, _wrong_here(task, p, status), [g[0] for g in p.generic],
                                   r.matched if r is not None else [], found, ruled))
    named = name_mistake(records)
    if not named:  # no name for the task; a case that raised may still be explained on its own
        return [CaseResult(r.index, r.status, r.message, r.found[0][0], r.found[0][1], r.matched, r.found, True)
                if r.status == "raised" and r.found else r for r in results]
    is_generic = not (len(named) == 1 and named[0] not in generic)
    name = " / ".join(named)
    hint = "; equally, ".join(hints[n] for n in named) if is_generic else hints[named[0]]
    return [CaseResult(r.index, r.status, r.message, name, hint, r.matched, r.found, is_generic)
            if r.status in ("wrong", "raised") else r for r in results]


def _wrong_here(task: Task, planned: PlannedCase, status: str) -> list[str]:
    """The known mistakes a case's result speaks about: on a passed case, those that could not
    have passed it (a mistake with several values, some of them right here, is not ruled out by
    a pass); on any other, every mistake wrong here."""
    if status != "passed":
        return [name for name, _, _ in planned.mistakes]
    return [name for name, _, value in planned.mistakes
            if not may_also_be_right(task.compare, planned.expected, value, **task.compare_options)]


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
        for raw in costly:  # worked out here, once, and not on the child's clock
            items[raw["index"]].work_out()
        def work(raw):
            return asdict(judge(task, items[raw["index"]], raw))

        def overrun(raw, why):
            return asdict(CaseResult(raw["index"], "wrong", f"{why}; an answer of that size is not accepted"))

        for value in bounded.run_bounded(work, costly, seconds=options.judge_seconds,
                                         total_seconds=4 * options.judge_seconds, on_overrun=overrun):
            result = CaseResult(**value)
            out[result.index] = result
    return out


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
