"""``make bench``'s separate batches (the machine's ceiling), on a class small enough for the suite."""

from __future__ import annotations

import json
import os
import shutil

import pytest

from grader import bench
from grader.course import solve

pytestmark = pytest.mark.kernel


def a_class(tmp_path, students: int) -> None:
    """``tmp_path/class/s0..``, each with the solved 02 notebook."""
    solve.main(out=tmp_path / "solved")
    for k in range(students):
        folder = tmp_path / "class" / f"s{k}"
        folder.mkdir(parents=True)
        shutil.copy(tmp_path / "solved" / "02_velocity_propagation.ipynb", folder)


def test_separate_batches_share_the_students_out_and_each_keeps_to_a_core_of_its_own(tmp_path):
    a_class(tmp_path, 3)

    took, graded, _ = bench._separate_runs(tmp_path / "class", tmp_path / "out", 2)

    assert graded == 3 and took > 0
    parts = [tmp_path / "out-part0", tmp_path / "out-part1"]
    assert [sorted(p.name for p in (part / "class").iterdir()) for part in parts] == [["s0", "s2"], ["s1"]]
    for part, students in zip(parts, (["s0", "s2"], ["s1"])):
        for who in students:
            result = json.loads((part / "out" / who / "02_velocity_propagation.json").read_text())
            assert result["error"] is None and result["score"] == result["max_score"] > 0
    cores = [json.loads((part / "summary.json").read_text())["cores"] for part in parts]
    assert all(len(c) == 1 for c in cores)
    if len(os.sched_getaffinity(0)) > 1:
        assert cores[0] != cores[1]


def test_the_whole_class_batch_is_jgrade_grade_in_a_process_of_its_own(tmp_path):
    a_class(tmp_path, 2)
    (tmp_path / "secret.key").write_bytes(bench.SECRET)

    took, busy, peak = bench._user_batch(tmp_path / "class", tmp_path / "out", tmp_path / "secret.key", 2)

    assert took > 0 and busy > 0 and peak > 10  # MiB: the grader itself, at least
    for who in ("s0", "s1"):
        result = json.loads((tmp_path / "out" / who / "02_velocity_propagation.json").read_text())
        assert result["error"] is None and result["score"] == result["max_score"] > 0
    with pytest.raises(RuntimeError, match="jgrade grade failed"):
        bench._user_batch(tmp_path / "missing", tmp_path / "out2", tmp_path / "secret.key", 1)


def test_the_class_is_dealt_into_parts_alike_in_size_each_student_once(tmp_path):
    for k in range(17):
        (tmp_path / "class" / f"s{k:02d}").mkdir(parents=True)
    parts = bench._parts(tmp_path / "class", tmp_path / "parts", 8)
    members = [sorted(p.name for p in part.iterdir()) for part in parts]
    assert [len(m) for m in members] == [6, 6, 5]
    assert sorted(sum(members, [])) == sorted(p.name for p in (tmp_path / "class").iterdir())
    assert all((part / name).is_dir() and not (part / name).is_symlink() for part, m in zip(parts, members)
               for name in m)


def _totals(alone_busy: float) -> tuple[dict, dict]:
    totals = {"1 worker on 1 core": [100.0, 100, 100.0 * alone_busy], "2 workers": [52.0, 100, 52.0 * 1.95],
              "2 separate batches": [51.0, 100, 51.0 * 1.96], "1 worker": [96.0, 100, 96.0 * 1.08]}
    per_part = {"1 worker on 1 core": [1.0, 1.0], "2 workers": [0.5, 0.54], "2 separate batches": [0.51, 0.51],
                "1 worker": [0.9, 1.02]}
    return totals, per_part


def test_the_class_report_gives_speed_ups_with_their_range_over_the_parts():
    lines = bench._class_report(*_totals(1.02), cores=2, bare_mean=2.0)
    assert lines[0] == ("   1 worker on 1 core: 100.0 s, 1.00 s per notebook = 0.50x bare execution per notebook;"
                        " cores busy on average: 1.02")
    speed = next(line for line in lines if "speed-up" in line)
    assert "1.85x (1.80-1.89x over 2 parts)" in speed  # 0.96 / 0.52 from the free worker
    assert "1.92x (1.85-2.00x over 2 parts)" in speed  # per core
    assert not any("WARNING" in line for line in lines)


def test_the_class_report_warns_when_something_else_ran_during_the_one_core_run():
    lines = bench._class_report(*_totals(1.6), cores=2, bare_mean=2.0)
    assert any(line.startswith("   WARNING: while one core graded alone the machine kept 1.60 cores busy")
               for line in lines)


@pytest.mark.parametrize("flags", [["--students", "0"], ["--repeat", "0"]])
def test_the_bench_refuses_an_empty_class_or_no_repetition(flags, capsys):
    from grader import cli

    with pytest.raises(SystemExit) as stop:
        cli.main(["bench", *flags])
    assert stop.value.code == 2 and "must be at least 1" in capsys.readouterr().err
