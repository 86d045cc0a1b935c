"""The local pool of a batch: a worker that dies takes the pool with it, and yet every
submission ends with a result, the batch returns, and nothing it could not grade is cached."""

from __future__ import annotations

import json
import os

from grader.batch import jobs, run as batch
from grader.submissions import UsageError
from grader.options import Options

SECRET = b"p" * 32


def test_a_dead_worker_leaves_every_submission_with_a_result(tmp_path, monkeypatch):
    students = [f"s{k}" for k in range(6)]
    for who in students:
        (tmp_path / "class" / who).mkdir(parents=True)
        (tmp_path / "class" / who / "01_rigid_motion.ipynb").write_bytes(b"")  # graded at once: empty
    real = jobs.grade_job

    def dies_on_s2(sub, name, secret, options):
        if sub.student == "s2":
            os._exit(3)  # the worker process itself dies (the pool's workers are forked from here)
        return real(sub, name, secret, options)

    monkeypatch.setattr(jobs, "grade_job", dies_on_s2)
    summary = batch.run(paths=[tmp_path / "class"], out=tmp_path / "out", secret=SECRET,
                        options=Options(workers=2), progress=None)

    assert summary.submissions == len(students)
    errors = {who: json.loads((tmp_path / "out" / who / "01_rigid_motion.json").read_text())["error"]
              for who in students}
    assert errors["s2"].startswith("the grader's worker failed on this submission: BrokenProcessPool")
    for who, error in errors.items():
        assert "the file is empty" in error or error.startswith("the grader's worker failed"), (who, error)
    failed = [who for who, error in errors.items() if "worker failed" in error]
    assert summary.infrastructure_failures == len(failed)

    # what the dead pool kept from being graded is not cached: the next run grades it
    monkeypatch.setattr(jobs, "grade_job", real)
    again = batch.run(paths=[tmp_path / "class"], out=tmp_path / "out", secret=SECRET,
                      options=Options(workers=2), progress=None)
    assert again.graded_now >= len(failed) and again.infrastructure_failures == 0
    for who in students:
        assert "the file is empty" in json.loads((tmp_path / "out" / who / "01_rigid_motion.json").read_text())["error"]


def test_a_submission_the_grader_fails_on_costs_only_itself(tmp_path, monkeypatch):
    """Any exception while grading one submission (a KeyError from a message the grader could not
    read, once) is that submission's result; with one worker the students after it are graded."""
    students = ["a", "mallory", "z"]
    for who in students:
        (tmp_path / "class" / who).mkdir(parents=True)
        (tmp_path / "class" / who / "01_rigid_motion.ipynb").write_bytes(b"")
    real = jobs.pipeline.grade_notebook

    def fails_on_mallory(path, student, secret, options):
        if student == "mallory":
            raise KeyError("data")
        return real(path, student, secret, options)

    monkeypatch.setattr(jobs.pipeline, "grade_notebook", fails_on_mallory)
    summary = batch.run(paths=[tmp_path / "class"], out=tmp_path / "out", secret=SECRET,
                        options=Options(workers=1), progress=None)
    errors = {who: json.loads((tmp_path / "out" / who / "01_rigid_motion.json").read_text())["error"]
              for who in students}
    assert "the grader failed on this submission (KeyError" in errors["mallory"]
    assert "the file is empty" in errors["a"] and "the file is empty" in errors["z"]
    assert summary.infrastructure_failures == 1 and (tmp_path / "out" / "grades.csv").exists()


def test_a_second_grader_on_the_same_results_refuses_at_once_and_names_the_first(tmp_path):
    import pytest

    (tmp_path / "class" / "a").mkdir(parents=True)
    (tmp_path / "class" / "a" / "01_rigid_motion.ipynb").write_bytes(b"")
    out = tmp_path / "out"
    out.mkdir()
    with batch._only_grader(out):  # the first grader, still running
        with pytest.raises(UsageError, match=f"another jgrade grade is writing these results \\(pid {os.getpid()}"):
            batch.run(paths=[tmp_path / "class"], out=out, secret=SECRET, options=Options(workers=1), progress=None)
        assert not (out / "grades.csv").exists()
    summary = batch.run(paths=[tmp_path / "class"], out=out, secret=SECRET, options=Options(workers=1), progress=None)
    assert summary.submissions == 1  # once the first is done, the folder is free again


def test_the_batch_main_thread_only_waits_however_many_workers(tmp_path, monkeypatch):
    """One worker or several, no submission is graded on the batch's main thread: a Ctrl-C (which
    Python raises there) then only ever finds it waiting, on its pool or on the grading thread,
    never inside a kernel's start or stop, where an interrupt once left the batch hanging for good.
    With one worker the grading thread is this process's own, and so is its warm parent, kept
    from one batch to the next."""
    import threading

    for who in ("a", "b"):
        (tmp_path / "class" / who).mkdir(parents=True)
        (tmp_path / "class" / who / "01_rigid_motion.ipynb").write_bytes(b"")
    real = jobs.grade_job
    graded_in = tmp_path / "where"
    graded_in.mkdir()

    def noting(sub, name, secret, options):
        (graded_in / sub.student).write_text(f"{os.getpid()} {threading.current_thread().name}")
        return real(sub, name, secret, options)

    monkeypatch.setattr(jobs, "grade_job", noting)
    for k, workers in enumerate((1, 1, 2)):
        paths = [tmp_path / "class" / "a"] if k == 1 else [tmp_path / "class"]  # one submission alone, too
        summary = batch.run(paths=paths, out=tmp_path / f"out{k}", secret=SECRET,
                            options=Options(workers=workers), progress=None)
        assert summary.submissions == (1 if k == 1 else 2)
        where = {tuple(p.read_text().split()) for p in graded_in.iterdir()}
        if workers == 1:
            assert where == {(str(os.getpid()), "jgrade-grading")}, where
        else:
            assert where and all(pid != str(os.getpid()) for pid, _ in where), where
        for p in graded_in.iterdir():
            p.unlink()
