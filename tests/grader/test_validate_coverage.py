"""`jgrade validate`'s coverage step (``validate._coverage``) on small hand-made plans: it counts
the hidden cases per category and reports each promise that no case keeps."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from exercises.catalog import EXERCISES
from exercises.spec import Case
from grader.course.validate import PROMISED, ROBOT_TAGS, _coverage

ROBOT = ("n=2", "R", "random", "tool")
EVERY_ROBOT_TAG = [("n=2", "R", "random", "tool"), ("n=3", "P", "zero", "no-tool"), ("n=4", "mixed", "singular", "tool"),
                   ("n=5",), ("n=6",), ("n=7",)]
SINGULAR_ZYZ = "euler_zyz at a representation singularity"
SINGULAR_ZYX = "euler_zyx at a representation singularity"


def _item(label: str, tags=()):
    return SimpleNamespace(case=Case(label, (), tags=tuple(tags)))


def _plans(tasks: dict[str, list[str]], robot_tags=EVERY_ROBOT_TAG, students=("s1",)):
    """Every student gets the same cases: ``tasks`` maps a task to its case labels."""
    by_task = {task: [_item(label) for label in labels] for task, labels in tasks.items()}
    by_task["basic_jacobian"] = [_item("a robot", tags) for tags in robot_tags]
    return {"nb": {s: by_task for s in students}}


def _everything_promised(**replace):
    tasks = {task: list(kinds) for task, kinds in PROMISED.items()}
    tasks.update(replace)
    return tasks


def _problems(plans, names=("s1",)):
    return [problem for _, problem in _coverage(plans, list(names)) if problem]


def test_no_problem_when_every_promise_is_kept():
    assert _problems(_plans(_everything_promised())) == []


def test_representation_singular_without_singular_cases_is_reported():
    plans = _plans(_everything_promised(representation_singular=["quaternion", "euler_zyz", "euler_zyx"]))
    assert _problems(plans) == [f"representation_singular: no case of kind {SINGULAR_ZYZ!r}, {SINGULAR_ZYX!r}"]


def test_representation_singular_counts_whole_labels():
    """The whole label is its category: a case just off a singularity counts as one at it
    ("... to within 1e-9 (beta about 1e-10 from it)"), a regular one does not."""
    near = "euler_zyz near a representation singularity (beta about 1e-5 from it)"
    within = "euler_zyx at a representation singularity to within 1e-9 (beta about 1e-10 from it)"
    plans = _plans(_everything_promised(representation_singular=[near, within]))
    assert _problems(plans) == [f"representation_singular: no case of kind {SINGULAR_ZYZ!r}"]
    lines = [line for line, _ in _coverage(plans, ["s1"]) if line.startswith("representation_singular")]
    assert lines == [f"representation_singular: {near} 1, {within} 1"]


def test_one_missing_kind_of_several_is_reported_by_name():
    plans = _plans(_everything_promised(E_position=["cartesian at x_p = [0.1, 0.2, 0.3]",
                                                    "spherical at x_p = [1.5, 1.0, 0.6]"]))
    assert _problems(plans) == ["E_position: no case of kind 'cylindrical'"]


def test_a_promised_task_with_no_cases_at_all_is_reported():
    tasks = _everything_promised()
    del tasks["E_rotation"]
    assert _problems(_plans(tasks)) == [
        "E_rotation: no case of kind 'euler_zyz', 'euler_zyx', 'quaternion', 'direction_cosines'"]


def test_robot_tags_never_drawn_are_reported_and_counted_over_students():
    plans = _plans(_everything_promised(), robot_tags=[ROBOT], students=("s1", "s2"))
    (robot_line, robot_problem), *_ = _coverage(plans, ["s1", "s2"])
    assert robot_line.startswith("robot cases: n=2 2, n=3 0,")
    missing = [t for t in ROBOT_TAGS if t not in ROBOT]
    assert robot_problem == f"robot cases never draw: {', '.join(missing)}"


def test_only_the_named_students_are_counted():
    full = _plans(_everything_promised())["nb"]["s1"]
    poor = {**full, "E_position": [_item("cartesian")]}
    plans = {"nb": {"s1": poor, "s2": full}}
    assert _problems(plans, ["s2"]) == []
    assert _problems(plans, ["s1"]) == ["E_position: no case of kind 'cylindrical', 'spherical'"]


def test_the_course_hidden_cases_keep_the_representation_promises():
    """The real generators, for one student: the labels they write are the ones promised."""
    ex = EXERCISES["05_representations"]
    rng = np.random.default_rng(5)
    by_task = {t.name: [SimpleNamespace(case=c) for c in t.hidden(rng, t.k)] for t in ex.tasks}
    by_task["basic_jacobian"] = [_item("a robot", tags) for tags in EVERY_ROBOT_TAG]
    assert _problems({ex.name: {"s1": by_task}}) == []
