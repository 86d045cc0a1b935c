"""Each worker of a local pool keeps a core of its own, and so do its warm parent and the kernels
forked from it; with pinning off, or more workers than cores, the system places them."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
from pathlib import Path

import pytest

from grader.batch import jobs, local, run as batch
from grader.course import release
from grader.options import Options

SECRET = b"c" * 32
CORES = sorted(os.sched_getaffinity(0))


@pytest.fixture(scope="module")
def released_notebook(tmp_path_factory) -> Path:
    """A notebook as students get it: it runs in a kernel and scores zero."""
    out = tmp_path_factory.mktemp("released")
    release.main(out=out)
    return out / "01_rigid_motion.ipynb"


def _cores_of_tree(root: int) -> dict[int, list[int]]:
    """The cores each process under ``root`` (itself included) may run on, by pid."""
    parent_of = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:  # it ended meanwhile
                continue
            parent_of[int(entry.name)] = int(fields[1])
    tree, grew = {root}, True
    while grew:
        more = {pid for pid, ppid in parent_of.items() if ppid in tree} - tree
        tree |= more
        grew = bool(more)
    cores = {}
    for pid in tree:
        try:
            cores[pid] = sorted(os.sched_getaffinity(pid))
        except OSError:
            pass
    return cores


def _class(tmp_path: Path, notebook: Path, students: int) -> Path:
    for k in range(students):
        (tmp_path / "class" / f"s{k}").mkdir(parents=True)
        (tmp_path / "class" / f"s{k}" / notebook.name).write_bytes(notebook.read_bytes())
    return tmp_path / "class"


@pytest.fixture
def watched(tmp_path, monkeypatch, released_notebook):
    """A class of 4, graded by a pool whose workers note, after each submission, the cores of
    every process they started (warm parent, sandbox, kernels still ending)."""
    real = jobs.grade_job
    notes = tmp_path / "notes"
    notes.mkdir()

    def noting(sub, name, secret, options):
        result = real(sub, name, secret, options)
        (notes / f"{os.getpid()}-{sub.student}.json").write_text(json.dumps({"cores": _cores_of_tree(os.getpid())}))
        return result

    monkeypatch.setattr(jobs, "grade_job", noting)
    classroom = _class(tmp_path, released_notebook, 4)

    def grade(options: Options) -> dict[int, list[dict]]:
        summary = batch.run(paths=[classroom], out=tmp_path / "out", secret=SECRET,
                            options=options.with_(force=True), progress=None)
        assert summary.submissions == 4 and summary.infrastructure_failures == 0
        by_worker: dict[int, list[dict]] = {}
        for note in notes.iterdir():
            by_worker.setdefault(int(note.name.split("-")[0]), []).append(json.loads(note.read_text()))
            note.unlink()
        return by_worker

    return grade


@pytest.mark.kernel
@pytest.mark.skipif(len(CORES) < 2, reason="needs two usable cores")
def test_each_worker_and_everything_it_starts_keeps_one_core_of_its_own(watched):
    by_worker = watched(Options(workers=2))
    assert len(by_worker) == 2
    held = {}
    for pid, notes in by_worker.items():
        seen = {tuple(cores) for note in notes for cores in note["cores"].values()}
        assert len(seen) == 1 and len(next(iter(seen))) == 1, (pid, notes)  # one core, for every process
        assert max(len(note["cores"]) for note in notes) > 1  # its warm parent or kernels were among them
        held[pid] = next(iter(seen))
    assert len(set(held.values())) == 2  # a different core for each worker
    assert set(core for (core,) in held.values()) <= set(CORES)


@pytest.mark.kernel
@pytest.mark.parametrize("how", ["pinning off", "more workers than cores"])
def test_workers_are_left_free_when_not_pinned(watched, how):
    options = Options(workers=2, pin_workers=False) if how == "pinning off" else Options(workers=len(CORES) + 1)
    by_worker = watched(options)
    for notes in by_worker.values():
        for note in notes:
            assert all(cores == CORES for cores in note["cores"].values()), note


def test_a_batch_counts_the_cores_it_may_use_not_the_machines():
    every = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {CORES[0]})  # as under taskset, or a container's share of the cores
    try:
        assert local.usable_cores() == 1
    finally:
        os.sched_setaffinity(0, every)
    assert local.usable_cores() == len(CORES)


@pytest.mark.parametrize("flags, pinned", [([], True), (["--no-pin"], False)])
def test_the_command_line_pins_workers_unless_told_not_to(tmp_path, monkeypatch, flags, pinned):
    from grader import cli
    from grader.batch import command as grade

    seen = {}
    monkeypatch.setattr(grade, "main", lambda **kw: seen.update(kw) or 0)
    assert cli.main(["grade", str(tmp_path), "--out", str(tmp_path / "out"), *flags]) == 0
    assert seen["options"].pin_workers is pinned


def test_a_worker_refused_its_core_starts_free(monkeypatch):
    calls = []

    def refuse(pid, cores):
        calls.append(cores)
        raise OSError(22, "Invalid argument")

    monkeypatch.setattr(os, "sched_setaffinity", refuse)
    monkeypatch.setattr(local.warm, "prepare", lambda options: calls.append("warm parent"))
    # a worker ignores the terminal's SIGINT, and every process started after inherits that: here the
    # test process is the worker, so its SIGINT is given back (else a later test's grader cannot be interrupted)
    monkeypatch.setattr(local.signal, "signal", lambda signum, handler: calls.append(("signal", signum, handler)))
    taken = multiprocessing.Value("i", 0)
    local.start_worker(Options(), [CORES[0]], taken)
    assert calls == [("signal", signal.SIGINT, signal.SIG_IGN), {CORES[0]}, "warm parent"] and taken.value == 1
