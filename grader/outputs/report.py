"""``jgrade report DIR``: the class report, one HTML page for the instructor.

The page is computed from the gradebook's latest results (as ``jgrade export`` reads them) and
shows, in order: a header (students, submissions, grader versions, when it was made), the
students by total, lowest first (each with every notebook's score, blank, not handed in or not
graded, and a link to the student's feedback), the score distribution of every notebook (blank
and missing notebooks counted apart from scores), the pass rate of every task, every recognised
mistake with the students who made it, the submissions that could not be graded and why, and the
runs whose kernel had trouble (cells that raised, timed out or killed the kernel, restarts,
dropped output, missing isolation).

Layout, by default ``DIR/report/`` (``--out`` chooses another folder)::

    report.html              the page: no script, no outside resource
    figures/scores.png       a histogram panel per notebook
    figures/pass-rates.png   every task's pass rate and mean fraction of cases passed

The page refers to its figures by relative path, so the folder can be moved or zipped whole.
Every string that comes from a submission (student ids are folder names, error messages,
mistake and notebook names) is escaped: the page is a Jinja2 template with autoescaping on
(``templates/report.html.j2``).

:func:`class_report` computes what the page shows (pure, no files); :func:`write_figures` and
:func:`render_html` draw it.
"""

from __future__ import annotations

import datetime as _dt
import io
import os
from collections import Counter, defaultdict
from pathlib import Path
from urllib.parse import quote

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from exercises.catalog import EXERCISES

from grader.outputs import templates
from grader.outputs.gradebook import latest_results, write_atomic
from grader.judging.verdicts import NOT_IMPLEMENTED
from grader.outputs.numbers import score_text
from grader.results import SubmissionResult, TaskFeedback, TaskResult

#: Case statuses that mean the kernel, not the answer, was in trouble.
KERNEL_STATUSES = ("timeout", "kernel_died")
#: Figures, by key, and where they go under the report folder.
FIGURES = {"scores": "figures/scores.png", "pass_rates": "figures/pass-rates.png"}
HIST_BINS = 10
_TOL = 1e-9


def main(*, results_dir: Path, out: Path | None = None, gradebook: Path | None = None,
         similarity: bool = False) -> int:
    """Write the class report of ``results_dir`` into ``out`` (default ``results_dir/report``);
    with ``similarity``, a section with what ``jgrade similarity`` last found in the gradebook.

    Raises
    ------
    FileNotFoundError
        When there is no gradebook (nothing was graded into ``results_dir``), or, with
        ``similarity``, when ``jgrade similarity`` has not kept anything in it.
    """
    results = latest_results(results_dir, gradebook)
    roster = _roster(Path(gradebook or Path(results_dir) / "gradebook.sqlite"))
    found = _similarity(Path(gradebook or Path(results_dir) / "gradebook.sqlite"), results_dir) if similarity else None
    made_at = _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z").strip()
    data = class_report(results, made_at=made_at, source=str(results_dir), roster=roster)
    folder = Path(out) if out else Path(results_dir) / "report"
    figures = write_figures(data, folder)  # before the page, so the page never points at a missing figure
    page = folder / "report.html"
    link = os.path.relpath(Path(results_dir) / found["page"], folder) if found else ""
    feedback = os.path.relpath(Path(results_dir), folder)  # each student's feedback is <results>/<student>/
    write_atomic(page, render_html(data, figures, similarity=found, similarity_page=link, feedback_folder=feedback))
    print(f"wrote the class report of {data['students']} student(s), {data['submissions']} submission(s) to {page}")
    return 0


def _roster(book: Path) -> list[str]:
    """Every student a batch has seen (those with nothing handed in too)."""
    from grader.outputs.gradebook import Gradebook

    gradebook = Gradebook(book)
    try:
        return gradebook.students()
    finally:
        gradebook.close()


def class_report(results: list[SubmissionResult], *, made_at: str = "", source: str = "",
                 roster: list[str] = ()) -> dict:
    """What the class report shows, computed from results as the gradebook stores them.

    Parameters
    ----------
    results : list of dict
        One result per (student, notebook), as ``Gradebook.latest()`` returns them.
    made_at, source : str
        When the report is made and from which results folder; only shown.
    roster : list of str
        Every student the batches saw (``Gradebook.students()``), those who handed in nothing too.

    Returns
    -------
    dict
        ``students``, ``submissions``, ``graded``, ``made_at``, ``source``;
        ``grader_versions`` ({version: submissions});
        ``notebooks``: per course notebook with any result, in catalog order: ``name``, ``title``,
        ``max_score``, ``scores`` (graded submissions only), ``ungraded``, ``mean``, ``median``,
        ``bins`` and ``counts`` (the histogram: ``HIST_BINS`` equal bins over ``[0, max_score]``);
        ``tasks``: per task, in catalog order: ``notebook``, ``task``, ``submissions`` (graded
        ones of its notebook), ``full_marks`` (how many scored the task's full points),
        ``pass_rate`` (``full_marks / submissions``), ``mean_cases_passed`` (mean of
        ``passed / total``);
        ``mistakes``: per recognised mistake, most students first: ``notebook``, ``task``,
        ``mistake``, ``students`` (how many made it), ``who`` (their ids, sorted), ``cases``
        (on how many cases in all);
        ``ranking``: per student, lowest total first: ``student``, ``total`` (over the course's
        notebooks; blank, missing and ungraded ones count 0), ``notebooks`` ({notebook: a score,
        or ``"blank"``, ``"not handed in"``, ``"not graded"``});
        per notebook also ``blank`` (handed in with no task answered: every case of every task
        not implemented or missing; counted apart, not among ``scores``) and ``not_handed_in``
        (students of the class without a result for it);
        ``ungraded``: ``student``, ``notebook``, ``error`` of each submission that could not be graded;
        ``kernel_problems``: per submission whose run had trouble: ``student``, ``notebook`` and
        ``problems`` (a list of phrases);
        ``isolation_missing``: {isolation feature: submissions that ran without it};
        ``empty``: the students of ``roster`` with no result at all; ``missing``: ``student`` and
        ``notebooks`` (the course's notebooks without a result) of the others missing any.

    Examples
    --------
    >>> task = TaskResult("skew", 1.0, 1.0, 20, 20, TaskFeedback({"passed": 20}))
    >>> ada = SubmissionResult("ada", "01_rigid_motion", 1.0, 4.0, [task], grader_version="0.1.0")
    >>> data = class_report([ada])
    >>> data["students"], data["notebooks"][0]["mean"], data["tasks"][0]["pass_rate"]
    (1, 1.0, 1.0)
    """
    students = {r.student for r in results} | set(roster)
    graded = [r for r in results if r.graded]
    held: dict[str, set[str]] = defaultdict(set)
    for r in results:
        held[r.student].add(r.notebook)
    empty = sorted(s for s in students if not held[s])
    missing = [{"student": s, "notebooks": [n for n in EXERCISES if n not in held[s]]} for s in sorted(students)
               if held[s] and any(n not in held[s] for n in EXERCISES)]
    order = {name: i for i, name in enumerate(EXERCISES)}

    notebooks = []
    for name, exercise in EXERCISES.items():
        mine = [r for r in results if r.notebook == name]
        if not mine:
            continue
        scores = sorted(float(r.score) for r in mine if r.graded and not is_blank(r))
        max_score = float(exercise.max_score)
        counts, bins = np.histogram(scores, bins=HIST_BINS, range=(0.0, max_score or 1.0))
        notebooks.append({
            "name": name, "title": exercise.title, "max_score": max_score, "scores": scores,
            "ungraded": sum(1 for r in mine if not r.graded), "blank": sum(1 for r in mine if is_blank(r)),
            "not_handed_in": len(students) - len({r.student for r in mine}),
            "mean": float(np.mean(scores)) if scores else None,
            "median": float(np.median(scores)) if scores else None,
            "bins": [float(b) for b in bins], "counts": [int(c) for c in counts],
        })

    per_task: dict[tuple[str, str], list[TaskResult]] = defaultdict(list)
    for r in graded:
        for t in r.tasks:
            per_task[(r.notebook, t.name)].append(t)

    def task_order(key: tuple[str, str]) -> tuple:
        notebook, task = key
        names = [t.name for t in EXERCISES[notebook].tasks] if notebook in EXERCISES else []
        return (order.get(notebook, len(order)), notebook, names.index(task) if task in names else len(names), task)

    tasks = []
    for key in sorted(per_task, key=task_order):
        ts = per_task[key]
        full = sum(1 for t in ts if t.score >= t.max_score - _TOL)
        tasks.append({
            "notebook": key[0], "task": key[1], "submissions": len(ts), "full_marks": full,
            "pass_rate": full / len(ts),
            "mean_cases_passed": sum(t.passed / t.total if t.total else 0.0 for t in ts) / len(ts),
        })

    made: dict[tuple[str, str, str], set] = defaultdict(set)
    cases: Counter = Counter()
    for r in graded:
        for t in r.tasks:
            for mistake, count in t.feedback.mistakes.items():
                made[(r.notebook, t.name, mistake)].add(r.student)
                cases[(r.notebook, t.name, mistake)] += int(count)
    mistakes = [{"notebook": k[0], "task": k[1], "mistake": k[2], "students": len(made[k]), "who": sorted(made[k]),
                 "cases": cases[k]}
                for k in sorted(made, key=lambda k: (-len(made[k]), -cases[k], *task_order(k[:2]), k[2]))]

    ranking = []
    held_by = {(r.student, r.notebook): r for r in results}
    for who in students:
        cells, total = {}, 0.0
        for name in EXERCISES:
            r = held_by.get((who, name))
            if r is None:
                cells[name] = "not handed in"
            elif not r.graded:
                cells[name] = "not graded"
            elif is_blank(r):
                cells[name] = "blank"
            else:
                cells[name], total = score_text(r.score), total + float(r.score)
        ranking.append({"student": who, "total": total, "notebooks": cells})
    ranking.sort(key=lambda row: (row["total"], row["student"]))

    ungraded = [{"student": r.student, "notebook": r.notebook, "error": str(r.error)}
                for r in sorted(results, key=lambda r: (r.student, order.get(r.notebook, len(order)), r.notebook))
                if not r.graded]

    kernel_problems = []
    isolation_missing: Counter = Counter()
    for r in sorted(results, key=lambda r: (r.student, order.get(r.notebook, len(order)), r.notebook)):
        problems = _run_problems(r)
        if problems:
            kernel_problems.append({"student": r.student, "notebook": r.notebook, "problems": problems})
        for feature, present in ((r.run.isolation if r.run else None) or {}).items():
            if not present:
                isolation_missing[feature] += 1

    return {
        "made_at": made_at, "source": source,
        "students": len(students), "submissions": len(results), "graded": len(graded),
        "grader_versions": dict(sorted(Counter(str(r.grader_version or "?") for r in results).items())),
        "notebooks": notebooks, "tasks": tasks, "mistakes": mistakes, "ungraded": ungraded,
        "kernel_problems": kernel_problems, "isolation_missing": dict(sorted(isolation_missing.items())),
        "empty": empty, "missing": missing, "ranking": ranking,
        "course_max": float(sum(ex.max_score for ex in EXERCISES.values())),
    }


def is_blank(result: SubmissionResult) -> bool:
    """Whether a graded notebook was handed in with nothing answered: every case of every task
    raised ``NotImplementedError`` (the stub as released) or found no function.

    Examples
    --------
    >>> from grader.results import FirstFailure
    >>> stub = TaskResult("skew", 0.0, 1.0, 0, 20, TaskFeedback({"raised": 20}, FirstFailure(1, "", [], "raised", NOT_IMPLEMENTED)))
    >>> is_blank(SubmissionResult("ada", "01_rigid_motion", 0.0, 4.0, [stub])), is_blank(SubmissionResult("ada", "01_rigid_motion", 0.0, 4.0, []))
    (True, False)
    """
    def unanswered(t: TaskResult) -> bool:
        first = t.feedback.first_failure
        return (t.passed == 0 and first is not None
                and (first.status == "missing" or (first.status == "raised" and first.message == NOT_IMPLEMENTED))
                and set(t.feedback.statuses) <= {"raised", "missing"})

    return result.graded and bool(result.tasks) and all(unanswered(t) for t in result.tasks)


def _run_problems(result: SubmissionResult) -> list[str]:
    """What went wrong with a submission's kernel, in words; empty when nothing did."""
    run = result.run.to_json() if result.run is not None else {}
    problems = []
    for key, words in (("cells_raised", "cells that raised"), ("cells_timed_out", "cells that timed out"),
                       ("cells_that_killed_the_kernel", "cells that killed the kernel")):
        if run.get(key):
            problems.append(f"{words}: {', '.join(str(i) for i in run[key])}")
    if run.get("restarts"):
        problems.append(f"kernel restarted {run['restarts']} time(s)")
    if run.get("output_dropped"):
        problems.append("output over the limit was dropped")
    statuses: Counter = Counter()
    for t in result.tasks:
        for status, n in t.feedback.statuses.items():
            if status in KERNEL_STATUSES:
                statuses[status] += int(n)
    for status in KERNEL_STATUSES:
        if statuses[status]:
            problems.append(f"{statuses[status]} case(s) {'took too long' if status == 'timeout' else 'killed the kernel'}")
    return problems


def write_figures(data: dict, folder: Path) -> dict[str, str]:
    """Draw the report's figures as PNG files under ``folder``.

    Returns
    -------
    dict
        ``{figure key: path relative to folder}`` for each figure drawn (none without data).
    """
    written = {}
    drawn = [nb for nb in data["notebooks"] if nb["scores"]]
    if drawn:
        cols = min(3, len(drawn))
        rows = -(-len(drawn) // cols)
        fig = Figure(figsize=(4.2 * cols, 3.0 * rows), layout="constrained")
        for i, nb in enumerate(drawn):
            ax = fig.add_subplot(rows, cols, i + 1)
            edges = np.asarray(nb["bins"])
            ax.bar(edges[:-1], nb["counts"], width=np.diff(edges), align="edge", color="#1f77b4", edgecolor="white")
            ax.set_xlim(0, nb["max_score"] or 1.0)
            ax.set_title(f"{nb['name'][:2]} {nb['title']}", fontsize=9)
            ax.set_xlabel(f"score (of {score_text(nb['max_score'])})", fontsize=8)
            ax.set_ylabel("submissions", fontsize=8)
            ax.yaxis.get_major_locator().set_params(integer=True)
            ax.tick_params(labelsize=8)
        _save_png(fig, Path(folder) / FIGURES["scores"])
        written["scores"] = FIGURES["scores"]
    if data["tasks"]:
        tasks = data["tasks"]
        fig = Figure(figsize=(8.0, 1.0 + 0.32 * len(tasks)), layout="constrained")
        ax = fig.add_subplot()
        y = np.arange(len(tasks))
        ax.barh(y - 0.2, [t["pass_rate"] for t in tasks], height=0.4, color="#1f77b4", label="full marks")
        ax.barh(y + 0.2, [t["mean_cases_passed"] for t in tasks], height=0.4, color="#ff7f0e",
                label="mean fraction of cases passed")
        ax.set_yticks(y, [f"{t['notebook'][:2]} {t['task']}" for t in tasks], fontsize=8)
        ax.invert_yaxis()
        ax.set_xlim(0, 1)
        ax.set_xlabel("fraction of graded submissions", fontsize=8)
        ax.legend(fontsize=8, loc="lower right")
        _save_png(fig, Path(folder) / FIGURES["pass_rates"])
        written["pass_rates"] = FIGURES["pass_rates"]
    return written


def _save_png(fig: Figure, path: Path) -> None:
    """Write ``fig`` to ``path`` atomically."""
    FigureCanvasAgg(fig)
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=100, metadata={"Software": None})
    write_atomic(path, png.getvalue())


def _similarity(book: Path, results_dir: Path) -> dict:
    """What ``jgrade similarity`` last kept in the gradebook ``book`` (its page is under ``results_dir``)."""
    from grader.similarity.store import SimilarityStore

    store = SimilarityStore(book)
    try:
        found = store.latest()
    finally:
        store.close()
    if found is None:
        raise FileNotFoundError(f"{book}: jgrade similarity has kept nothing here "
                                f"(run jgrade similarity SUBMISSIONS --out {results_dir} first)")
    return found


def render_html(data: dict, figures: dict[str, str], *, similarity: dict | None = None,
                similarity_page: str = "", feedback_folder: str = "..") -> str:
    """The report page for ``data`` (from :func:`class_report`), showing ``figures`` (key: relative path).

    The page is the template ``templates/report.html.j2``, autoescaped: every string of ``data``
    is shown as text. ``feedback_folder`` is where the students' folders are, relative to the
    page (each student's name links to their ``feedback.html``).

    Examples
    --------
    >>> ada = SubmissionResult("<b>ada</b>", "01_rigid_motion", 0.0, 4.0, [], error="not a notebook")
    >>> page = render_html(class_report([ada]), {})
    >>> "&lt;b&gt;ada&lt;/b&gt;" in page, "<b>" in page
    (True, False)
    """
    links = {row["student"]: f"{quote(feedback_folder)}/{quote(row['student'], safe='')}/feedback.html"
             for row in data.get("ranking", ())}  # a student id is a folder's name: any text, quoted whole
    return templates.render("report.html.j2", data=data, figures=figures, similarity=similarity,
                            similarity_page=similarity_page, feedback_links=links, notebook_names=list(EXERCISES))
