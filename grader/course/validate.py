"""``jgrade validate``: prove the course before it is released.

* every solved notebook scores full marks on many students' hidden cases, and every released
  notebook scores zero (both run in real kernels);
* every known-wrong answer of every task loses on its own task and is named there; a student
  (seed) whose cases cannot tell a mistake from the right answer is reported;
* the public check data stored in the notebooks is what the reference gives today;
* the hidden-case generators cover what the curriculum promises, counted per category.

Exit status 0 only when all of this holds.
"""

from __future__ import annotations

import sys
import tempfile
from collections import Counter
from pathlib import Path

from exercises.catalog import EXERCISES

from grader.course import cells, release, solve
from grader.kernels.session import KernelLost, Session, call_in_process
from grader.options import Options
from grader.judging.cases import plan
from grader.judging.verdicts import judge, name_task
from grader.seeds import seed_label

SECRET = b"jgrade-validate-secret-not-for-grading"


def main(*, students: int = 20, stream=sys.stdout) -> int:
    problems: list[str] = []
    say = lambda text="": print(text, file=stream, flush=True)  # noqa: E731
    names = [f"student-{k:02d}" for k in range(1, students + 1)]
    say(f"validating the course on {students} students' hidden cases per task")
    plans = {ex.name: {s: plan(ex, SECRET, s, Options()) for s in names} for ex in EXERCISES.values()}

    say("\n1. solved notebooks score full marks; released notebooks score zero")
    with tempfile.TemporaryDirectory() as tmp:
        solve.main(out=Path(tmp) / "solved")
        release.main(out=Path(tmp) / "released")
        for ex in EXERCISES.values():
            for kind, want_full in (("solved", True), ("released", False)):
                nb = cells.read(Path(tmp) / kind / f"{ex.name}.ipynb")
                bad = _run_kernel(nb, ex, plans[ex.name], names if want_full else names[:1], want_full)
                line = f"   {ex.name} {kind}: " + ("ok" if not bad else f"{len(bad)} problem(s)")
                say(line)
                problems += [f"{ex.name} {kind}: {b}" for b in bad[:5]]

    say("\n2. every known-wrong answer loses on its own task and is named")
    for ex in EXERCISES.values():
        for task in ex.tasks:
            for mistake in task.mistakes:
                caught, named, unseen = 0, 0, []
                for s in names:
                    items = plans[ex.name][s][task.name]
                    sent = call_in_process({task.name: mistake.answer}, task.name, [p.wire for p in items],
                                           max_value_bytes=Options().max_value_bytes,
                                           call_timeout=Options().call_timeout)
                    verdicts = name_task(task, items, [judge(task, items[r["index"]], r) for r in sent])
                    lost = [v for v in verdicts if v.status != "passed"]
                    caught += bool(lost)
                    named += any(v.mistake == mistake.name for v in lost)
                    if not lost:
                        unseen.append(f"{s} ({seed_label(SECRET, s, ex.name)})")
                status = "ok" if caught == students and named == students else "WEAK"
                say(f"   {task.name}: '{mistake.name}' caught for {caught}/{students}, named for {named}/{students} [{status}]")
                if unseen:
                    problems.append(f"{task.name}: '{mistake.name}' passes every case of {', '.join(unseen[:3])}")
                elif named < students:
                    problems.append(f"{task.name}: '{mistake.name}' is caught but not always named")

    say("\n3. public check data in the notebooks matches the reference")
    for path, ex in cells.course_notebooks():
        committed = cells.read(path)
        fresh = cells.refresh(cells.read(path), ex)
        stale = sorted({cells.role(a) for a, b in zip(committed.cells, fresh.cells) if not cells.same_source(a, b)})
        unscaffolded = cells.scaffold(cells.read(path), ex)
        notes = ([f"stale {', '.join(stale)} cell(s)"] if stale else []) + (
            [f"no answer or check cell for {', '.join(unscaffolded)}"] if unscaffolded else [])
        say(f"   {path.name}: " + ("; ".join(notes) or "ok"))
        problems += [f"{path.name}: {note}; run `make notebooks`" for note in notes]

    say("\n4. the hidden cases cover what the curriculum promises")
    for line, problem in _coverage(plans, names):
        say(f"   {line}")
        if problem:
            problems.append(problem)

    say("")
    if problems:
        say(f"FAILED: {len(problems)} problem(s)")
        for p in problems:
            say(f" - {p}")
        return 1
    say("the course is valid")
    return 0


def _run_kernel(nb, ex, student_plans, names, want_full) -> list[str]:
    """Run ``nb`` once; call every task on the cases of ``names``; list what is not as wanted."""
    bad: list[str] = []
    session = Session(nb, Options())
    try:
        session.start()
        session.run_notebook()
        for task in ex.tasks:
            items = [p for s in names for p in student_plans[s][task.name]]
            owners = [s for s in names for _ in student_plans[s][task.name]]
            try:
                raws = session.call(task.name, [p.wire for p in items])
            except KernelLost as exc:
                bad.append(f"{task.name}: the kernel was lost ({exc.reason})")
                continue
            for r in raws:
                v = judge(task, items[r["index"]], r)
                if want_full and v.status != "passed":
                    bad.append(f"{task.name} fails for {owners[r['index']]} "
                               f"({seed_label(SECRET, owners[r['index']], ex.name)}), case "
                               f"'{items[r['index']].case.label}': {v.status} {v.message[:120]}")
                if not want_full and v.status == "passed":
                    bad.append(f"{task.name}: the unanswered notebook passes case '{items[r['index']].case.label}'")
            if len(raws) < len(items):
                bad.append(f"{task.name}: only {len(raws)} of {len(items)} cases came back")
    finally:
        session.close()
    return bad


#: What every robot task's hidden cases must draw, by tag (``exercises/cases.py``): each n, each
#: joint mix, each kind of configuration, with and without a tool.
ROBOT_TAGS = (*(f"n={n}" for n in range(2, 8)), "R", "P", "mixed", "random", "zero", "singular", "tool", "no-tool")

#: What the curriculum promises the hidden cases of a task draw: a category (``_category``)
#: starting with each of these.
PROMISED = {
    "E_position": ("cartesian", "cylindrical", "spherical"),
    "E_rotation": ("euler_zyz", "euler_zyx", "quaternion", "direction_cosines"),
    "representation_singular": ("euler_zyz at a representation singularity", "euler_zyx at a representation singularity"),
}


def _category(task: str, label: str) -> str:
    """The category of a case for the coverage counts: what its label says before the numbers
    (``"cylindrical at x_p = [...]"`` is ``"cylindrical"``), the whole label where the numbers
    are the point (``representation_singular``)."""
    if task == "representation_singular":
        return label
    return label.split(" at ")[0].split(",")[0]


def _coverage(plans, names):
    """What the hidden cases of ``names`` draw, counted per category, and what is missing.

    Yields ``(line, problem)``: a line to show, and ``None`` or the promise (``ROBOT_TAGS``,
    ``PROMISED``) that no case keeps.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from exercises.spec import Case
    >>> plans = {"05": {"s1": {"E_position": [SimpleNamespace(case=Case("cartesian at x_p = [1, 2, 3]", ()))]}}}
    >>> [problem for _, problem in _coverage(plans, ["s1"]) if problem][1]
    "E_position: no case of kind 'cylindrical', 'spherical'"
    """
    robot_tags: Counter = Counter()
    other: dict[str, Counter] = {}
    for by_student in plans.values():
        for s in names:
            for task, items in by_student[s].items():
                for p in items:
                    if any(t.startswith("n=") for t in p.case.tags):
                        robot_tags.update(p.case.tags)
                    else:
                        other.setdefault(task, Counter())[_category(task, p.case.label)] += 1
    line = "robot cases: " + ", ".join(f"{t} {robot_tags[t]}" for t in ROBOT_TAGS)
    missing = [t for t in ROBOT_TAGS if robot_tags[t] == 0]
    yield line, (f"robot cases never draw: {', '.join(missing)}" if missing else None)
    for task in sorted(set(other) | set(PROMISED)):
        counts = other.get(task, Counter())
        shown = ", ".join(f"{k} {v}" for k, v in counts.most_common(6))
        missing = [want for want in PROMISED.get(task, ()) if not any(k.startswith(want) for k in counts)]
        problem = f"{task}: no case of kind {', '.join(map(repr, missing))}" if missing else None
        yield f"{task}: {shown}" + (" ..." if len(counts) > 6 else ""), problem
