"""``make bench``'s separate batches (the machine's ceiling), on a class small enough for the suite."""

from __future__ import annotations

import json
import os
import shutil

import pytest

from grader import bench, solve

pytestmark = pytest.mark.kernel


def test_separate_batches_share_the_students_out_and_each_keeps_to_a_core_of_its_own(tmp_path):
    solve.main(out=tmp_path / "solved")
    for k in range(3):
        folder = tmp_path / "class" / f"s{k}"
        folder.mkdir(parents=True)
        shutil.copy(tmp_path / "solved" / "02_velocity_propagation.ipynb", folder)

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


def test_the_class_is_dealt_into_parts_alike_in_size_each_student_once(tmp_path):
    for k in range(17):
        (tmp_path / "class" / f"s{k:02d}").mkdir(parents=True)
    parts = bench._parts(tmp_path / "class", tmp_path / "parts", 8)
    members = [sorted(p.name for p in part.iterdir()) for part in parts]
    assert [len(m) for m in members] == [6, 6, 5]
    assert sorted(sum(members, [])) == sorted(p.name for p in (tmp_path / "class").iterdir())
    assert all((part / name).resolve() == (tmp_path / "class" / name).resolve() for part, m in zip(parts, members)
               for name in m)
