"""``make bench``: how fast grading is, as ratios against plain execution measured in the same run.

Measured, on this machine, one after the other:

1. the floor: a kernel started, given the notebooks' imports, and stopped;
2. bare execution of each solved notebook with nbclient (what nbgrader and otter pay to run it);
3. grading each solved notebook alone, every hidden case included, with the time per phase;
4. a class of ``students`` x 6 notebooks: with every core, with 1 worker, and with 1 worker held
   to 1 core (what each worker of the full run gets); and, for the machine's own ceiling, as
   one one-worker batch per core at once, each held to its core, sharing nothing. The setups
   take turns on parts of the class, so that the machine's drift falls on all of them alike.
5. one whole-class batch of ``batch_students`` x 6 notebooks as an instructor runs it: ``jgrade
   grade`` in a process of its own, with 1 worker and with every core, in turns (1, N, N, 1),
   each setup's best kept;
6. one student's six notebooks as the Gradescope autograder grades them: one after another, in a
   fresh process (its imports and probe included), kernels forked warm and started cold (as where
   bubblewrap is missing), beside running the six bare;
7. where the time of the notebooks graded alone goes;
8. ``jgrade similarity`` on a class of ``similarity_students`` x 6 notebooks, each student's
   answers in the sample styles (``samples/answer_styles/``), disguised: with 1 worker, with every
   core, and a rerun on the unchanged class.

Ratios: grading / bare execution per notebook, the class's time per notebook / bare execution
per notebook, and the speed-up from 1 worker to all cores, both from a free worker and per core,
beside the speed-up that separate batches get on this machine.
"""

from __future__ import annotations

import json
import math
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from exercises.catalog import EXERCISES

from grader.batch import local, run as batch
from grader.course import cells, solve
from grader.kernels import sandbox, warm
from grader.kernels.session import Session
from grader.options import Options
from grader.pipeline import grade_notebook

SECRET = b"jgrade-bench-secret-0123456789abcdef"
BUSY_ALONE = 1.15  # cores busy while one core grades alone above which something else was running (1.02 idle)
PART = 8  # students per part of the class: each setup takes its turn on every part
SETUP = "import numpy as np\nimport sympy as sp\nimport matplotlib.pyplot as plt\n%matplotlib inline"


def main(*, students: int = 40, repeat: int = 3, batch_students: int = 12, similarity_students: int = 300,
         stream=sys.stdout) -> int:
    say = lambda text="": print(text, file=stream, flush=True)  # noqa: E731
    cores = local.usable_cores()
    iso = sandbox.probe(Options())
    say(f"machine: {platform.machine()}, {cores} cores, Python {platform.python_version()}, {platform.platform()}")
    say(iso.describe())
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        solve.main(out=tmp / "solved")
        solved = {p.stem: p for p in sorted((tmp / "solved").glob("*.ipynb"))}

        say("\n1. floor: start a kernel, import numpy/sympy/matplotlib, stop")
        floor_bare = _median(repeat, lambda: _bare(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(SETUP)])))
        floor_cold = _median(repeat, lambda: _session_floor(Options(warm_kernels=False)))
        warm.parent_for(Options())  # started once per grader process, before any notebook
        floor_warm = _median(repeat, lambda: _session_floor(Options()))
        say(f"   nbclient, default kernel: {floor_bare:.2f} s; the grader's sandboxed kernel, cold: {floor_cold:.2f} s,"
            f" forked warm: {floor_warm:.2f} s" + ("" if warm.available(Options()) is None else
                                                  f" (no warm kernels here: {warm.available(Options())})"))

        say("\n2. bare nbclient execution of each solved notebook (default kernel)")
        bare = {}
        for name, path in solved.items():
            bare[name] = _median(repeat, lambda p=path: _bare(cells.read(p)))
            say(f"   {name}: {bare[name]:.2f} s")
        bare_mean = statistics.mean(bare.values())

        say("\n3. grading each solved notebook alone, every hidden case included")
        say("   notebook                  grade s  / bare   start  run   plan* wait  calls  judge  stop")
        phases_total: dict[str, float] = {}
        for name, path in solved.items():
            tm: dict[str, float] = {}
            start = time.perf_counter()
            r = grade_notebook(path, "bench", SECRET, Options(), tm)
            took = time.perf_counter() - start
            assert r.score == r.max_score, f"{name} did not score full marks: {r.error}"
            for k, v in tm.items():
                phases_total[k] = phases_total.get(k, 0.0) + v
            cases = sum(t.total for t in r.tasks)
            say(f"   {name:<25} {took:6.2f}  {took / bare[name]:5.2f}x  " + "  ".join(
                f"{tm.get(k, 0):4.2f}" for k in ("kernel_start", "notebook_run", "plan", "plan_wait", "calls", "judging",
                                                 "kernel_stop"))
                + f"   ({cases} cases, {took / cases * 1000:.0f} ms per case)")
        say("   * planning runs in a thread while the kernel starts and runs the notebook; 'wait' is what is left of it")

        say(f"\n4. a class: {students} student{'s' * (students != 1)} x {len(solved)} notebooks")
        subs = class_folder(solved, students, tmp / "class")
        # Every setup grades the whole class, in parts of PART students, and the setups take turns
        # on each part, each time in another order: the machine's speed drifts by tens of percent
        # within minutes, and so each setup gets its share of the fast and the slow moments. Each
        # part is a batch of its own, started without a warm parent, as from the command line. One
        # worker runs twice: free to use every core (its planning thread and its kernel run at
        # once), and held to one core, which is what each worker of a full run gets (the speed-up
        # per core). The machine's own ceiling is one one-worker batch per core, each held to its
        # core and given its share of the part's students, all at once: processes that share
        # nothing, so what they lose against one batch alone is the machine's, not the grader's.
        setups = ([("1 worker on 1 core", 1, "one core"), (f"{cores} workers", cores, "pool"),
                   (f"{cores} separate batches", cores, "separate")] if cores > 1 else []) + [("1 worker", 1, "free")]
        parts = _parts(subs, tmp / "parts", PART)
        say(f"   every setup grades all of it, in {len(parts)} part{'s' * (len(parts) != 1)} of at most {PART} students,"
            " the setups taking turns on each part")
        totals = {label: [0.0, 0, 0.0] for label, _, _ in setups}  # seconds, submissions, busy CPU seconds
        per_part: dict[str, list[float]] = {label: [] for label, _, _ in setups}
        every = os.sched_getaffinity(0)
        for k, part in enumerate(parts):
            for label, workers, how in _turn(setups, k):
                out = tmp / "out"
                shutil.rmtree(out, ignore_errors=True)
                warm.close_all()
                if how == "separate":
                    took, n, cores_busy = _separate_runs(part, out, workers)
                else:
                    took, n, cores_busy = _class_run(part, out, workers, min(every) if how == "one core" else None)
                totals[label] = [totals[label][0] + took, totals[label][1] + n, totals[label][2] + cores_busy * took]
                per_part[label].append(took / n)
        for line in _class_report(totals, per_part, cores, bare_mean):
            say(line)
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        say(f"   largest process (a grader worker or a kernel): {peak:.0f} MiB;"
            f" this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")

        if batch_students:
            for line in batch_section(solved, batch_students, tmp / "batch", cores, bare_mean, say):
                say(line)

        for line in one_student_section(solved, bare, say):
            say(line)

        say("\n7. where the time goes, over all notebooks graded alone (wall-clock, planning's overlap excluded)")
        phases_total.pop("plan", None)  # overlapped with the kernel: its leftover is plan_wait
        total = sum(phases_total.values())
        for k, v in sorted(phases_total.items(), key=lambda kv: -kv[1]):
            say(f"   {k:<14} {v:6.2f} s  {v / total:5.1%}")

        if similarity_students:
            for line in similarity_section(similarity_students, tmp / "similarity", cores, say):
                say(line)
    return 0


def similarity_section(students: int, root: Path, cores: int, say) -> list[str]:
    """Time ``jgrade similarity`` on a synthetic class: with 1 worker, with ``cores``, and a rerun."""
    from grader.course import styles
    from grader.layout import NOTEBOOKS_DIR

    say(f"\n8. code similarity: {students} students x {len(EXERCISES)} notebooks (jgrade similarity)")
    subs = root / "class"
    own = styles.answer_styles()
    for notebook in EXERCISES:
        released = cells.read(NOTEBOOKS_DIR / f"{notebook}.ipynb")
        for k in range(students):
            answers = {}
            for j, (task, versions) in enumerate(own[notebook].items()):
                names = sorted(versions)
                answers[task] = styles.disguised(versions[names[(k + j) % len(names)]], seed=k)
            cells.write(styles.student_notebook(released, answers), subs / f"s{k:03d}" / f"{notebook}.ipynb")
    runs = [("1 worker", 1, "a"), (f"{cores} workers", cores, "b"), (f"{cores} workers, rerun", cores, "b")]
    timed = {}
    for label, workers, out in runs:
        took, peak, pairs = _similarity_run(subs, root / out, workers)
        timed[label] = took
        say(f"   {label}: {took:.1f} s for {pairs} pairs of documents ({pairs / took / 1000:.1f} thousand a second);"
            f" largest process: {peak:.0f} MiB")
    first = timed[f"{cores} workers"]
    return [f"   speed-up from 1 worker to {cores}: {timed['1 worker'] / first:.2f}x;"
            f" a rerun on the unchanged class takes {timed[runs[2][0]] / first:.2f}x the first run"]


def class_folder(solved: dict[str, Path], students: int, subs: Path) -> Path:
    """``subs`` filled with ``students`` folders (``s000``, ...), each holding every solved notebook."""
    for k in range(students):
        folder = subs / f"s{k:03d}"
        folder.mkdir(parents=True)
        for path in solved.values():
            shutil.copy(path, folder / path.name)
    return subs


def batch_section(solved: dict[str, Path], students: int, root: Path, cores: int, bare_mean: float, say) -> list[str]:
    """Time one whole-class ``jgrade grade``, a process of its own as from the command line, with
    1 worker and with ``cores``, in turns (1, N, N, 1): each setup's best run is kept."""
    say(f"\n5. one whole-class batch as an instructor runs it: {students} students x {len(solved)} notebooks,"
        " jgrade grade in a process of its own, 1 worker and every core in turns (1, N, N, 1)")
    subs = class_folder(solved, students, root / "class")
    secret = root / "secret.key"
    secret.write_bytes(SECRET)
    order = [1, cores, cores, 1] if cores > 1 else [1, 1]
    runs: dict[int, list[tuple[float, float, float]]] = {}
    for k, workers in enumerate(order):
        took, busy, peak = _user_batch(subs, root / f"out{k}", secret, workers)
        runs.setdefault(workers, []).append((took, busy, peak))
        say(f"   {workers} worker{'s' * (workers != 1)}: {took:.1f} s, cores busy on average {busy:.2f},"
            f" largest process {peak:.0f} MiB")
    n = students * len(solved)
    best = {w: min(r) for w, r in runs.items()}
    lines = [f"   best of each, {w} worker{'s' * (w != 1)}: {took:.1f} s, {took / n:.2f} s per notebook ="
             f" {took / n / bare_mean:.2f}x bare execution per notebook" for w, (took, _, _) in sorted(best.items())]
    if cores > 1:
        lines.append(f"   speed-up from 1 worker to {cores} in one batch: {best[1][0] / best[cores][0]:.2f}x")
    return lines


#: A fresh process that grades the notebooks named in argv one after another, as the Gradescope
#: autograder does (``grader/gradescope/autograder.py``); argv[1] "cold" starts every kernel cold.
_ONE_STUDENT = """
import sys
from grader.options import DEFAULT
from grader.pipeline import grade_notebook
options = DEFAULT.with_(workers=1, warm_kernels=sys.argv[1] != "cold")
for path in sys.argv[2:]:
    r = grade_notebook(path, "student", b"jgrade-bench-secret-0123456789abcdef", options)
    if r.score != r.max_score:
        raise SystemExit(f"{path}: {r.score} of {r.max_score}: {r.error}")
"""


def one_student_section(solved: dict[str, Path], bare: dict[str, float], say) -> list[str]:
    """Time one student's notebooks graded as the Gradescope autograder grades them, warm and cold."""
    say(f"\n6. one student's {len(solved)} notebooks as the Gradescope autograder grades them: one after another,"
        " in a fresh process (imports and probe included)")
    lines = []
    total_bare = sum(bare.values())
    for how in ("warm", "cold"):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", _ONE_STUDENT, how, *map(str, solved.values())], check=True,
                       stdout=subprocess.DEVNULL)
        took = time.perf_counter() - start
        lines.append(f"   kernels {'forked warm' if how == 'warm' else 'started cold'}: {took:.1f} s ="
                     f" {took / total_bare:.2f}x running the {len(solved)} bare ({total_bare:.1f} s)")
    return lines


def _user_batch(subs: Path, out: Path, secret: Path, workers: int) -> tuple[float, float, float]:
    """One ``jgrade grade`` of ``subs`` in a child process: seconds, cores busy, its largest process in MiB."""
    command = [sys.executable, "-m", "grader", "grade", str(subs), "--out", str(out), "--secret-file", str(secret),
               "--workers", str(workers)]
    start, busy = time.perf_counter(), _machine_cpu()
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    took = time.perf_counter() - start
    if child.returncode != 0:
        raise RuntimeError(f"jgrade grade failed in the bench (exit {child.returncode}): {' '.join(command)}")
    return took, (_machine_cpu() - busy) / took, usage.ru_maxrss / 1024


def _similarity_run(subs: Path, out: Path, workers: int) -> tuple[float, float, int]:
    """One ``jgrade similarity`` in a child process: seconds, its largest process in MiB, pairs."""
    from grader.options import SimilarityOptions
    from grader.similarity import command
    from grader.similarity.store import SimilarityStore

    start = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # the child: the run, and nothing else
        code = 1
        try:
            with open(os.devnull, "w") as quiet:
                sys.stdout = quiet
                code = command.main(paths=[subs], out=out, options=SimilarityOptions(workers=workers), stream=None)
        finally:
            os._exit(code)
    _, status, usage = os.wait4(pid, 0)
    took = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"jgrade similarity failed in the bench (exit {os.waitstatus_to_exitcode(status)})")
    peak = max(usage.ru_maxrss, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss) / 1024
    store = SimilarityStore(out / "gradebook.sqlite")
    try:
        return took, peak, store.latest()["pairs_compared"]
    finally:
        store.close()


def _class_report(totals: dict, per_part: dict, cores: int, bare_mean: float) -> list[str]:
    """The class section's lines: each setup's totals (``label: [seconds, submissions, busy CPU
    seconds]``), the speed-ups with their range over the parts (``per_part``: seconds per
    notebook on each part), and a warning when the one-core run found the machine busier than
    it alone could make it."""
    lines = []
    per_nb = {label: took / n for label, (took, n, _) in totals.items()}
    for label, (took, n, cpu) in totals.items():
        lines.append(f"   {label}: {took:.1f} s, {per_nb[label]:.2f} s per notebook = {per_nb[label] / bare_mean:.2f}x"
                     f" bare execution per notebook; cores busy on average: {cpu / took:.2f}")
    if cores > 1:
        pool, one = f"{cores} workers", "1 worker on 1 core"
        alone = totals[one][2] / totals[one][0]
        if alone > BUSY_ALONE:
            lines.append(f"   WARNING: while one core graded alone the machine kept {alone:.2f} cores busy: something"
                         " else ran meanwhile, and the speed-ups below do not hold; run the bench on an idle machine")
        spread = lambda base: _spread(per_part[base], per_part[pool])  # noqa: E731
        lines.append(f"   speed-up from 1 worker to {cores}: {per_nb['1 worker'] / per_nb[pool]:.2f}x{spread('1 worker')};"
                     f" per core, from 1 worker on 1 core to {cores} on {cores}: {per_nb[one] / per_nb[pool]:.2f}x{spread(one)}")
        lines.append(f"   the machine's ceiling, {cores} separate batches against 1 on 1 core:"
                     f" {per_nb[one] / per_nb[f'{cores} separate batches']:.2f}x; the grader's workers reach"
                     f" {per_nb[f'{cores} separate batches'] / per_nb[pool]:.0%} of it")
    return lines


def _parts(subs: Path, root: Path, size: int) -> list[Path]:
    """The class in ``subs`` dealt into as few folders of at most ``size`` students as will do,
    alike in size."""
    count = max(1, math.ceil(sum(p.is_dir() for p in subs.iterdir()) / size))
    return _deal(subs, [root / f"part{k}" for k in range(count)])


def _deal(subs: Path, folders: list[Path]) -> list[Path]:
    """Every ``len(folders)``-th student of ``subs`` into each of ``folders``, by student id
    (copies: the grader follows no link inside a submission folder); ``folders`` is returned."""
    students = sorted(p for p in subs.iterdir() if p.is_dir())
    for k, folder in enumerate(folders):
        folder.mkdir(parents=True)
        for student in students[k::len(folders)]:
            shutil.copytree(student, folder / student.name)
    return folders


def _turn(setups: list, k: int) -> list:
    """The order the setups run in on part ``k``: rotated by ``k``, and reversed every other part,
    so that no setup always comes first, last, or after the same other one.

    Examples
    --------
    >>> [_turn(["a", "b", "c"], k) for k in range(3)]
    [['a', 'b', 'c'], ['a', 'c', 'b'], ['c', 'a', 'b']]
    """
    turned = setups[k % len(setups):] + setups[:k % len(setups)]
    return turned[::-1] if k % 2 else turned


def _spread(base: list[float], runs: list[float]) -> str:
    """The range of the speed-up over the parts, e.g. `` (1.80-1.95x over 5 parts)``."""
    ups = [b / r for b, r in zip(base, runs)]
    return f" ({min(ups):.2f}-{max(ups):.2f}x over {len(ups)} parts)" if len(ups) > 1 else ""


def _class_run(subs: Path, out: Path, workers: int, core: int | None = None) -> tuple[float, int, float]:
    """Grade the class into ``out``: seconds, submissions, average cores busy. ``core`` holds this
    process, and so the warm parent and kernels it starts, to that one core."""
    every = os.sched_getaffinity(0)
    if core is not None:
        os.sched_setaffinity(0, {core})
    try:
        start, busy = time.perf_counter(), _machine_cpu()
        summary = batch.run(paths=[subs], out=out, secret=SECRET, options=Options(workers=workers), progress=None)
        took = time.perf_counter() - start
        return took, summary.submissions, (_machine_cpu() - busy) / took
    finally:
        os.sched_setaffinity(0, every)  # the warm parent started meanwhile stays held: the next run closes it


def _separate_runs(subs: Path, out: Path, batches: int) -> tuple[float, int, float]:
    """Grade the class as ``batches`` one-worker batches at once, each held to a core of its own
    and given every ``batches``-th student: seconds until the last ends, submissions, cores busy."""
    import multiprocessing

    parts = [out.parent / f"{out.name}-part{k}" for k in range(batches)]
    for part in parts:
        shutil.rmtree(part, ignore_errors=True)
    _deal(subs, [part / "class" for part in parts])
    every = sorted(os.sched_getaffinity(0))
    fork = multiprocessing.get_context("fork")  # the bench's modules, and no warm parent (closed)
    start, busy = time.perf_counter(), _machine_cpu()
    procs = [fork.Process(target=_one_core_batch, args=(part, every[k % len(every)])) for k, part in enumerate(parts)]
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    took = time.perf_counter() - start
    if any(p.exitcode != 0 for p in procs):
        raise RuntimeError(f"a separate batch failed (exit codes {[p.exitcode for p in procs]})")
    graded = sum(json.loads((part / "summary.json").read_text())["submissions"] for part in parts)
    return took, graded, (_machine_cpu() - busy) / took


def _one_core_batch(part: Path, core: int) -> None:
    os.sched_setaffinity(0, {core})  # for the rest of this process: the cores it reports are those it ran on
    _, graded, _ = _class_run(part / "class", part / "out", 1)
    (part / "summary.json").write_text(json.dumps({"submissions": graded, "cores": sorted(os.sched_getaffinity(0))}))


def _bare(nb) -> float:
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        NotebookClient(nb, timeout=600, kernel_name="python3", allow_errors=True,
                       resources={"metadata": {"path": tmp}}).execute(stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def _session_floor(options: Options) -> float:
    start = time.perf_counter()
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(SETUP)])
    s = Session(nb, options)
    try:
        s.start()
        s.run_notebook()
    finally:
        s.close()
    return time.perf_counter() - start


def _machine_cpu() -> float:
    """CPU seconds the whole machine has spent busy so far (every process: grader, kernels, parents)."""
    try:
        with open("/proc/stat") as f:
            ticks = [int(x) for x in f.readline().split()[1:]]
    except OSError:
        return float("nan")
    return (sum(ticks) - ticks[3] - ticks[4]) / os.sysconf("SC_CLK_TCK")  # all but idle and iowait


def _median(n: int, f) -> float:
    return statistics.median(f() for _ in range(n))
