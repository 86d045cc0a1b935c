"""``jgrade similarity`` beside Dolos, on the same labelled class in the same run.

    .venv/bin/python tools/similarity_vs_dolos.py                 # 15 honest, 7 copied pairs, 3 copies of the reference
    .venv/bin/python tools/similarity_vs_dolos.py --honest 50     # a class of 60, for the time
    .venv/bin/python tools/similarity_vs_dolos.py --no-dolos      # jgrade alone
    .venv/bin/python tools/similarity_vs_dolos.py --honest-from bench/similarity/honest   # honest students of their own
    .venv/bin/python tools/similarity_vs_dolos.py --honest-from bench/similarity/honest --repeat 5  # times, taking turns

The class (every answer right; built from ``samples/answer_styles/``, or with ``--honest-from
DIR`` its honest students are DIR's: see below):

* ``h00`` ...: honest students, each writing each function in one of the sample styles, the
  styles chosen so that two students share as few as they can (four styles per task: two honest
  students do share some), each disguised afresh (its names and layout its own);
* ``c_light_*``, ``c_medium_*``, ``c_heavy_*``: a copy of one honest student's answers (its
  ``source``): ``light`` verbatim with a comment of its own at the end, ``medium`` every local name renamed,
  comments and layout gone, independent statements swapped (``styles.disguised``), ``heavy`` that,
  a dead statement after every statement, and one function in three written in a style of its own;
* ``r_*``: the reference's functions, disguised as ``medium``.

With ``--honest-from DIR``, the honest students are DIR's complete folders
(``<student>/<notebook>.py``, each holding that notebook's graded functions as the student wrote
them: :func:`honest_from`), their code as it is, not disguised (each is a writer's own already,
and what a disguise changes, names and layout, neither tool compares); the copies are made from
them as above (a heavy copy's function "in a style of its own" is a sample style).

The copies, the pairs of reference copies and each reference copy with the reference are the
positives; every other pair is honest. Dolos (``bench/dolos``: ``npm ci`` there once) reads each
student's own code in a notebook as a Python file (the cells that differ from the released
notebook, as jgrade compares them), the released notebook's code as its template, and the
reference's code as one more file; jgrade reads the notebooks. Both figures
for a pair of students across the course are the mean of their notebook figures.

Printed for each tool, per notebook (a pair of students in one notebook) and per pair of
students: recall at the threshold (0.5), false alarms per 100 honest pairs, ROC AUC, recall with
at most 1 false alarm per 100 honest pairs, recall per disguise, and the time; for jgrade, the
copy pairs missing from the page's first table and the honest pairs in it (read from
``similarity.html`` itself).
"""

from __future__ import annotations

import argparse
import csv
import inspect
import itertools
import json
import random
import resource
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from exercises.catalog import EXERCISES  # noqa: E402
from grader.course import cells, styles  # noqa: E402
from grader.layout import NOTEBOOKS_DIR  # noqa: E402

DOLOS = ROOT / "bench" / "dolos"
LEVELS = ("light", "medium", "heavy")
THRESHOLD = 0.5
REF = "reference"


# --- the class ------------------------------------------------------------------------------

def style_vectors(n: int, sizes: list[int], rng: random.Random) -> list[tuple[int, ...]]:
    """``n`` choices of a style per task (``sizes``: styles of each task), two students' choices
    agreeing on as few tasks as a greedy pick can make them."""
    every = list(itertools.product(*(range(s) for s in sizes)))
    rng.shuffle(every)
    chosen: list[tuple[int, ...]] = []
    while len(chosen) < n:
        best = min(every, key=lambda v: (max((sum(x == y for x, y in zip(v, c)) for c in chosen), default=0),
                                         sum(sum(x == y for x, y in zip(v, c)) for c in chosen), chosen.count(v)))
        chosen.append(best)
    return chosen


def dead_statements(source: str, seed: int) -> str:
    """``source`` (one function) with a statement that does nothing after each of its statements."""
    rng = random.Random(seed)
    tree = ast.parse(source)
    junk = ["_unused = 0", "_check = None", "pass", "_k = 1", "_flag = False", "_note = []"]
    for node in ast.walk(tree):
        for name in ("body", "orelse"):
            block = getattr(node, name, None)
            if isinstance(block, list) and block and all(isinstance(s, ast.stmt) for s in block):
                out = []
                for stmt in block:
                    out.append(stmt)
                    if not isinstance(stmt, (ast.Return, ast.Raise, ast.Continue, ast.Break)):
                        out.append(ast.parse(rng.choice(junk)).body[0])
                setattr(node, name, out)
    return ast.unparse(tree) + "\n"


def honest_from(folder: Path, stream=sys.stderr) -> dict[str, dict[str, dict[str, str]]]:
    """``{student: {notebook: {task: source}}}`` from ``folder/<student>/<notebook>.py``: each
    file's top-level ``def`` of each of that notebook's graded functions, as written. A student
    is left out (and said so on ``stream``) until every notebook's file holds every function."""
    found = {}
    for where in sorted(p for p in Path(folder).iterdir() if p.is_dir()):
        mine, missing = {}, []
        for notebook, exercise in EXERCISES.items():
            path = where / f"{notebook}.py"
            tasks = [t.name for t in exercise.tasks]
            try:
                text = path.read_text(encoding="utf-8")
                tree = ast.parse(text)
            except (OSError, SyntaxError, ValueError):
                missing.append(path.name)
                continue
            lines = text.splitlines(keepends=True)
            defs = {}
            for node in tree.body:
                if isinstance(node, ast.FunctionDef) and node.name in tasks:
                    first = min([node.lineno, *(d.lineno for d in node.decorator_list)]) - 1
                    defs[node.name] = "".join(lines[first:node.end_lineno])
            missing += [f"{notebook}.py:{t}" for t in tasks if t not in defs]
            mine[notebook] = defs
        if missing:
            print(f"{where.name}: left out, not complete yet ({', '.join(missing[:3])}"
                  f"{', ...' if len(missing) > 3 else ''})", file=stream)
        else:
            found[where.name] = mine
    return found


def _answered(released, answers: dict[str, str]):
    """The released notebook with ``answers`` (``{task: def}``) in its answer cells: written into
    the stub (``styles.answer_cell``) when the ``def`` keeps the stub's parameters, else the
    student's ``def`` as it is in place of the stub (a student may rename a parameter)."""
    import copy

    nb = copy.deepcopy(released)
    for cell in nb.cells:
        task = cells.function_of(cell)
        if cells.role(cell) == "answer" and task in answers:
            stub_args = _parameters(cell.source, task)
            own_args = _parameters(answers[task], task)
            cell.source = (styles.answer_cell(cell.source, answers[task]) if stub_args == own_args
                           else answers[task].rstrip() + "\n")
    return nb


def _parameters(text: str, task: str) -> tuple | None:
    try:
        tree = ast.parse(text)
    except SyntaxError:
        return None
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name == task:
            return tuple(a.arg for a in ast.walk(node.args) if isinstance(a, ast.arg))
    return None


def build(folder: Path, *, honest: int = 15, copies: int = 7, refcopies: int = 3, seed: int = 29,
          honest_folder: Path | None = None) -> dict:
    """Write the class into ``folder`` (``<student>/<notebook>.ipynb``); return its labels.

    With ``honest_folder``, the honest students are its complete student folders
    (:func:`honest_from`), their code as they wrote it (not disguised: each is already a
    writer's own, and what a disguise changes, names and layout, neither tool compares);
    otherwise ``honest`` students are made from the sample styles, each disguised afresh."""
    rng = random.Random(seed)
    own = styles.answer_styles()
    given = honest_from(honest_folder) if honest_folder is not None else None
    names = sorted(given) if given is not None else [f"h{k:02d}" for k in range(honest)]
    sources = rng.sample(names, min(copies, len(names)))
    copiers = {f"c_{LEVELS[k % 3]}_{k}": (src, LEVELS[k % 3]) for k, src in enumerate(sources)}
    ref_copiers = [f"r_{k}" for k in range(refcopies)]
    answers: dict[str, dict[str, dict[str, str]]] = {s: {} for s in [*names, *copiers, *ref_copiers]}
    for n, (notebook, exercise) in enumerate(EXERCISES.items()):
        tasks = own[notebook]
        picks = style_vectors(len(names), [len(v) for v in tasks.values()], random.Random(seed + n))
        for k, student in enumerate(names):
            answers[student][notebook] = (
                {t.name: given[student][notebook][t.name] for t in exercise.tasks} if given is not None else
                {task: styles.disguised(versions[sorted(versions)[picks[k][j]]], seed=1000 * k + 7 * n + j)
                 for j, (task, versions) in enumerate(tasks.items())})
        for k, (copier, (src, level)) in enumerate(copiers.items()):
            theirs = answers[src][notebook]
            mine = {}
            for j, (task, text) in enumerate(theirs.items()):
                if level == "light":
                    mine[task] = text.rstrip("\n") + "  # checked it twice\n"
                elif level == "medium":
                    mine[task] = styles.disguised(text, seed=500 + k + j)
                elif (j + k) % 3 == 2:  # heavy: this one written in a style of its own (a sample style)
                    versions = tasks[task]
                    alt = sorted(versions)[(picks[names.index(src)][j] + 1) % len(versions)]
                    mine[task] = styles.disguised(versions[alt], seed=900 + k + j)
                else:
                    mine[task] = dead_statements(styles.disguised(text, seed=700 + k + j), seed=k + j)
            answers[copier][notebook] = mine
        for k, copier in enumerate(ref_copiers):
            answers[copier][notebook] = {
                t.name: styles.disguised(textwrap.dedent(inspect.getsource(t.reference)), seed=300 + 10 * k + j)
                for j, t in enumerate(exercise.tasks)}
        released = cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb")
        for student, by_notebook in answers.items():
            cells.write(_answered(released, by_notebook[notebook]), folder / student / f"{notebook}.ipynb")
    positives = {frozenset((c, src)): level for c, (src, level) in copiers.items()}
    positives |= {frozenset((a, b)): "reference" for a, b in itertools.combinations(ref_copiers, 2)}
    positives |= {frozenset((r, REF)): "reference" for r in ref_copiers}
    return {"students": [*names, *copiers, *ref_copiers], "positives": positives, "honest": names,
            "copied": len(copiers)}


# --- Dolos ----------------------------------------------------------------------------------

def dolos_layout(subs: Path, folder: Path) -> Path:
    """Each notebook's code as Dolos reads it: ``<notebook>/<student>.py`` (the student's own
    code cells, those that differ from the released notebook's: the very documents jgrade
    compares), ``<notebook>/reference.py`` (the reference's code, a classmate) and
    ``<notebook>.template.py`` (the released notebook's code cells but the public checks').

    Dolos takes a template's pieces out of what two files share, but a pair's figure is over all
    of each file's pieces (less one for each distinct template piece): handed the whole notebook,
    a verbatim copy scores 0.02 with the released code as template (0.24 without the public
    checks' cell), so each file holds only the student's own code."""
    from grader.similarity.code import Owner, reference_code, student_code

    for notebook in EXERCISES:
        where = folder / notebook
        where.mkdir(parents=True)
        for path in sorted(subs.glob(f"*/{notebook}.ipynb")):
            own = student_code(cells.read(path), EXERCISES[notebook], Owner(path.parent.name, path.name)).whole
            (where / f"{path.parent.name}.py").write_text(own + "\n", encoding="utf-8")
        (where / f"{REF}.py").write_text("\n\n".join(reference_code(notebook).whole.values()) + "\n", encoding="utf-8")
        released = cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb")
        (folder / f"{notebook}.template.py").write_text(_script(released), encoding="utf-8")
    return folder


def _script(nb) -> str:
    """A notebook's code cells as one Python file, without the public checks' cell (given data,
    140 KB; jgrade's boilerplate leaves it out too)."""
    return "\n\n".join(c.source for c in nb.cells if c.cell_type == "code" and cells.role(c) != "checks") + "\n"


def _cpu() -> float:
    """CPU seconds the children of this process have used, so far (what the machine's other
    work does not change, as wall time it does)."""
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


CPU: dict[str, float] = {}


def run_dolos(layout: Path) -> tuple[dict, float]:
    """``{notebook: {frozenset(a, b): similarity}}`` from Dolos, and its seconds."""
    out = layout / "dolos.json"
    start, cpu = time.perf_counter(), _cpu()
    subprocess.run(["node", str(DOLOS / "run.mjs"), str(layout), str(out), *EXERCISES], check=True)
    took = time.perf_counter() - start
    CPU["Dolos"] = _cpu() - cpu
    found = json.loads(out.read_text(encoding="utf-8"))
    return {nb: {frozenset((a, b)): s for a, b, s in rows} for nb, rows in found.items()}, took


# --- jgrade ---------------------------------------------------------------------------------

_WITH_OPTIONS = """
import sys
from pathlib import Path
from grader.options import SimilarityOptions
from grader.similarity import command
changes = dict(kv.split("=", 1) for kv in sys.argv[3:])
options = SimilarityOptions()
options = options.with_(**{k: type(getattr(options, k))(v) for k, v in changes.items()})
raise SystemExit(command.main(paths=[Path(sys.argv[1])], out=Path(sys.argv[2]), options=options, stream=None))
"""


def run_jgrade(subs: Path, out: Path, options: list[str] = (), tree: Path | None = None) -> tuple[dict, dict | None, float]:
    """``jgrade similarity`` as from the command line (``options``, ``name=value``: other
    ``SimilarityOptions``, through a process of the same kind): ``{notebook: {pair: figure}}``
    (the whole notebook's figure; against the reference, the larger of its documents'), the
    course-wide figures of ``pairs.csv`` when it is written, and the seconds."""
    start, cpu = time.perf_counter(), _cpu()
    command = ([str(ROOT / ".venv" / "bin" / "python"), "-c", _WITH_OPTIONS, str(subs), str(out), *options]
               if options or tree else [str(ROOT / ".venv" / "bin" / "jgrade"), "similarity", str(subs), "--out", str(out)])
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tree or ROOT)
    took = time.perf_counter() - start
    CPU["jgrade"] = _cpu() - cpu
    figures: dict[str, dict[frozenset, float]] = {}
    for notebook in EXERCISES:
        mine: dict[frozenset, float] = {}
        with open(out / "similarity" / f"{notebook}.csv", newline="", encoding="utf-8") as f:
            for row in csv.DictReader(f):
                if row["whole"] == "":
                    continue
                pair = frozenset((row["a"], row["b"]))
                mine[pair] = max(mine.get(pair, 0.0), float(row["whole"]))
        figures[notebook] = mine
    LEADING["jgrade"] = leading_pairs(out / "similarity.html")
    course = None
    if (out / "similarity" / "pairs.csv").exists():
        with open(out / "similarity" / "pairs.csv", newline="", encoding="utf-8") as f:
            course = {frozenset((r["a"], r["b"])): float(r["course"]) for r in csv.DictReader(f) if r["course"]}
    return figures, course, took


LEADING: dict[str, set | None] = {}


def leading_pairs(page: Path) -> set | None:
    """The pairs in the page's first table (the pairs across the course), as ``frozenset`` of two
    names (the reference as ``reference``); ``None`` for a page without that table."""
    import html
    import re

    text = page.read_text(encoding="utf-8")
    rows = re.findall(r'<details class="course-pair"[^>]*><summary><span class="n">\d+</span><span>(.*?)</span>'
                      r'<span>(.*?)</span>', text)
    if not rows and 'id="pairs"' not in text:
        return None
    return {frozenset((html.unescape(a), REF if b == "the reference" else html.unescape(b))) for a, b in rows}


# --- the figures ----------------------------------------------------------------------------

def course_wide(figures: dict[str, dict[frozenset, float]]) -> dict[frozenset, float]:
    """A pair's mean figure over the notebooks it has one in."""
    sums: dict[frozenset, list[float]] = {}
    for mine in figures.values():
        for pair, s in mine.items():
            sums.setdefault(pair, []).append(s)
    return {p: sum(v) / len(v) for p, v in sums.items()}


def auc(pos: list[float], neg: list[float]) -> float:
    """The chance a positive scores above a negative (ties count half)."""
    if not pos or not neg:
        return float("nan")
    import numpy as np

    neg_sorted = np.sort(np.asarray(neg))
    p = np.asarray(pos)
    below = np.searchsorted(neg_sorted, p, side="left")
    ties = np.searchsorted(neg_sorted, p, side="right") - below
    return float((below + ties / 2).sum() / (len(pos) * len(neg)))


def measure(scores: dict, labels: dict[frozenset, str], everyone: list[frozenset]) -> dict:
    """The figures of one tool at one level (``scores``: ``{key: figure}``, ``labels``: ``{key:
    level}`` of the positives; ``everyone``: every key, a missing figure counting 0)."""
    pos = [(scores.get(k, 0.0), labels[k]) for k in everyone if k in labels]
    neg = sorted((scores.get(k, 0.0) for k in everyone if k not in labels), reverse=True)
    allowed = len(neg) // 100  # at most 1 false alarm per 100 honest pairs
    bar = neg[allowed] if allowed < len(neg) else -1.0  # a positive must score above this one
    result = {
        "recall": sum(s >= THRESHOLD for s, _ in pos) / len(pos),
        "positives": len(pos), "honest": len(neg),
        "false_alarms": sum(s >= THRESHOLD for s in neg),
        "false_per_100": 100 * sum(s >= THRESHOLD for s in neg) / len(neg),
        "auc": auc([s for s, _ in pos], neg),
        "recall_at_1_per_100": sum(s > bar for s, _ in pos) / len(pos),
    }
    for level in (*LEVELS, "reference"):
        mine = [s for s, lv in pos if lv == level]
        if mine:
            result[f"recall_{level}"] = sum(s >= THRESHOLD for s in mine) / len(mine)
    return result


def keys(labels: dict, students: list[str]) -> tuple[list, list, dict, dict]:
    everyone = [*students, REF]
    pairs = [frozenset(p) for p in itertools.combinations(everyone, 2)]
    per_nb = [(nb, p) for nb in EXERCISES for p in pairs]
    return pairs, per_nb, labels, {(nb, p): lv for nb in EXERCISES for p, lv in labels.items()}


def report(name: str, figures: dict, course: dict | None, took: float, labels: dict, students: list[str]) -> dict:
    pairs, per_nb, pair_labels, nb_labels = keys(labels, students)
    flat = {(nb, p): s for nb, mine in figures.items() for p, s in mine.items()}
    course = course if course is not None else course_wide(figures)
    found = {"tool": name, "seconds": round(took, 2), "cpu_seconds": round(CPU.get(name, float("nan")), 2),
             "per_notebook": measure(flat, nb_labels, per_nb),
             "per_pair": measure(course, pair_labels, pairs)}
    lead = LEADING.get(name)
    if lead is not None:
        found["per_pair"]["missing_from_page"] = sum(p not in lead for p in pair_labels)
        found["per_pair"]["honest_on_page"] = sum(p not in pair_labels for p in lead)
    return found


def show(rows: list[dict]) -> None:
    cols = [("recall at 0.5", "recall", "{:.2f}"), ("false alarms / 100 honest", "false_per_100", "{:.2f}"),
            ("false alarms", "false_alarms", "{}"), ("ROC AUC", "auc", "{:.3f}"),
            ("recall at 1 false alarm / 100", "recall_at_1_per_100", "{:.2f}"),
            *((f"recall, {lv}", f"recall_{lv}", "{:.2f}") for lv in (*LEVELS, "reference")),
            ("copy pairs missing from the page's first table", "missing_from_page", "{}"),
            ("honest pairs in the page's first table", "honest_on_page", "{}")]
    heads = [f"{r['tool']}, {level.replace('_', ' ')}" for r in rows for level in ("per_notebook", "per_pair")]
    print("| | " + " | ".join(heads) + " |")
    print("| --- |" + " --- |" * len(heads))
    for title, key, fmt in cols:
        cells_ = [fmt.format(r[level][key]) if key in r[level] else "" for r in rows for level in ("per_notebook", "per_pair")]
        print(f"| {title} | " + " | ".join(cells_) + " |")
    print("| time, whole class (s) | " + " | ".join(f"{r['seconds']:.1f}" if lv == "per_notebook" else ""
                                                  for r in rows for lv in ("per_notebook", "per_pair")) + " |")
    print("| CPU time, whole class (s) | " + " | ".join(f"{r['cpu_seconds']:.1f}" if lv == "per_notebook" else ""
                                                     for r in rows for lv in ("per_notebook", "per_pair")) + " |")


def repeat_timings(subs: Path, root: Path, args) -> dict[str, list[tuple[float, float]]]:
    """``{tool: [(CPU seconds, wall seconds), ...]}`` of ``args.repeat`` runs on the whole class,
    jgrade (into a new folder each time: nothing reused) and Dolos taking turns; with ``--rerun``,
    jgrade again into the same folder after each first run (``jgrade rerun``); printed as ranges."""
    timed: dict[str, list[tuple[float, float]]] = {"jgrade": [], "jgrade rerun": [], "Dolos": []}
    layout = None if args.no_dolos else root / "dolos" if (root / "dolos").exists() else dolos_layout(subs, root / "dolos")
    for n in range(args.repeat):
        out = root / f"jgrade-{n}"
        _, _, took = run_jgrade(subs, out, args.option, args.tree)
        timed["jgrade"].append((round(CPU["jgrade"], 2), round(took, 2)))
        if args.rerun:
            _, _, took = run_jgrade(subs, out, args.option, args.tree)
            timed["jgrade rerun"].append((round(CPU["jgrade"], 2), round(took, 2)))
        shutil.rmtree(out, ignore_errors=True)
        if layout is not None:
            _, took = run_dolos(layout)
            timed["Dolos"].append((round(CPU["Dolos"], 2), round(took, 2)))
    for tool, runs in timed.items():
        if runs:
            cpu, wall = [c for c, _ in runs], [w for _, w in runs]
            print(f"{tool}, whole class, {len(runs)} runs taking turns: CPU {min(cpu):.2f}–{max(cpu):.2f} s "
                  f"(each: {', '.join(f'{c:.2f}' for c in cpu)}), wall {min(wall):.2f}–{max(wall):.2f} s "
                  f"(each: {', '.join(f'{w:.2f}' for w in wall)})")
    return timed


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--honest", type=int, default=15, help="honest students made from the sample styles")
    p.add_argument("--honest-from", type=Path, metavar="DIR",
                   help="the honest students are DIR's complete <student>/<notebook>.py folders (each notebook's "
                        "graded functions as that student wrote them), not the sample styles")
    p.add_argument("--copies", type=int, default=7)
    p.add_argument("--refcopies", type=int, default=3)
    p.add_argument("--seed", type=int, default=29)
    p.add_argument("--no-dolos", action="store_true")
    p.add_argument("--rerun", action="store_true", help="time jgrade a second time on the unchanged class "
                                                            "(with --repeat, after each first run)")
    p.add_argument("--repeat", type=int, default=1, metavar="N",
                   help="time the whole class N times, jgrade (a new results folder each time) and Dolos in turn, "
                        "and print each tool's range (the machine's other work changes wall times from run to run)")
    p.add_argument("--keep", type=Path, help="build the class here and keep it")
    p.add_argument("--json", type=Path, help="write the figures here too")
    p.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                   help="a SimilarityOptions field for jgrade (repeatable), e.g. common_share=1")
    p.add_argument("--tree", type=Path, help="run jgrade from this source tree (another version of grader/, "
                                              "e.g. the last commit's, for a before and after)")
    p.add_argument("--mean", action="store_true", help="the course-wide figure as the mean of the notebook CSV "
                                                       "files' figures, even when pairs.csv is written")
    args = p.parse_args(argv)
    root = args.keep or Path(tempfile.mkdtemp(prefix="sim-vs-dolos-"))
    try:
        subs = root / "submissions"
        labels = build(subs, honest=args.honest, copies=args.copies, refcopies=args.refcopies, seed=args.seed,
                       honest_folder=args.honest_from)
        students, positives = labels["students"], labels["positives"]
        print(f"class: {len(students)} students ({len(labels['honest'])} honest"
              f"{' from ' + str(args.honest_from) if args.honest_from else ''}, {labels['copied']} copied pairs, "
              f"{args.refcopies} copies of the reference), {len(EXERCISES)} notebooks", file=sys.stderr)
        rows = []
        figures, course, took = run_jgrade(subs, root / "jgrade", args.option, args.tree)
        rows.append(report("jgrade", figures, None if args.mean else course, took, positives, students))
        if args.rerun:
            _, _, again = run_jgrade(subs, root / "jgrade", args.option, args.tree)
            rows[-1]["rerun_seconds"], rows[-1]["rerun_cpu_seconds"] = round(again, 2), round(CPU["jgrade"], 2)
            print(f"jgrade rerun on the unchanged class: {again:.1f} s ({CPU['jgrade']:.1f} s of CPU)", file=sys.stderr)
        if not args.no_dolos:
            layout = dolos_layout(subs, root / "dolos")
            dfig, dtook = run_dolos(layout)
            rows.append(report("Dolos", dfig, None, dtook, positives, students))
        show(rows)
        if args.repeat > 1:
            timed = repeat_timings(subs, root, args)
            for row in rows:
                row["repeat"] = timed.get(row["tool"], [])
                if row["tool"] == "jgrade" and timed["jgrade rerun"]:
                    row["repeat_rerun"] = timed["jgrade rerun"]
        if args.json:
            args.json.write_text(json.dumps(rows, indent=1), encoding="utf-8")
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
