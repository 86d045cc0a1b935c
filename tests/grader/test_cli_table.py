"""``jgrade``'s command table: every subcommand has its help, and reaches its own module's ``main``
with the arguments translated (each module's ``main`` is replaced: no kernel starts)."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

import pytest

from grader import cli
from grader.options import SimilarityOptions

COMMANDS = ["demo", "release", "solve", "grade", "export", "report", "similarity", "nbgrader", "gradescope", "serve", "bench",
            "validate"]

# (argv, the module whose main it calls, the keyword arguments expected)
ROUTES = [
    (["demo"], "grader.course.demo", {}),
    (["release", "--out", "b"], "grader.course.release", {"out": Path("b")}),
    (["solve", "--out", "s"], "grader.course.solve", {"out": Path("s")}),
    (["export", "r", "--format", "jsonl", "--out", "e.jsonl", "--gradebook", "g.sqlite"], "grader.outputs.export",
     {"results_dir": Path("r"), "format": "jsonl", "out": Path("e.jsonl"), "gradebook": Path("g.sqlite")}),
    (["export", "r"], "grader.outputs.export", {"results_dir": Path("r"), "format": "canvas", "out": None,
                                                "gradebook": None}),
    (["report", "r", "--out", "page"], "grader.outputs.report",
     {"results_dir": Path("r"), "out": Path("page"), "gradebook": None, "similarity": False}),
    (["report", "r", "--similarity"], "grader.outputs.report",
     {"results_dir": Path("r"), "out": None, "gradebook": None, "similarity": True}),
    (["gradescope", "--out", "a.zip", "--secret-file", "k", "--notebook", "01_a", "--notebook", "02_b",
      "--cases", "t=3", "--visibility", "hidden", "--student-key", "id", "--new-secret"], "grader.gradescope.build",
     {"out": Path("a.zip"), "secret_file": Path("k"), "notebooks": ["01_a", "02_b"], "cases": {"t": 3},
      "visibility": "hidden", "student_key": "id", "new_secret": True}),
    (["gradescope", "--out", "a.zip"], "grader.gradescope.build",
     {"out": Path("a.zip"), "secret_file": None, "notebooks": None, "cases": {}, "visibility": "visible",
      "student_key": "email", "new_secret": False}),
    (["bench", "--students", "5", "--repeat", "2", "--batch-students", "3"], "grader.bench",
     {"students": 5, "repeat": 2, "batch_students": 3, "similarity_students": 300}),
    (["bench", "--similarity-students", "0"], "grader.bench",
     {"students": 40, "repeat": 3, "batch_students": 12, "similarity_students": 0}),
    (["nbgrader", "source", "c"], "grader.nbgrader_course.source", {"course": Path("c"), "course_id": None,
                                                                     "exchange": None}),
    (["nbgrader", "source", "c", "--course-id", "robotics-26", "--exchange", "/srv/nbgrader/exchange"],
     "grader.nbgrader_course.source", {"course": Path("c"), "course_id": "robotics-26",
                                       "exchange": Path("/srv/nbgrader/exchange")}),
    (["serve", "--course", "c"], "grader.service.command", {"course": Path("c"), "host": "127.0.0.1", "port": 8000,
                                                            "workers": 1, "database": None, "hub": False,
                                                            "scheduler": None}),
    (["validate", "--students", "4"], "grader.course.validate", {"students": 4}),
]


def _record(monkeypatch, module: str) -> dict:
    seen: dict = {}

    def fake_main(**kwargs):
        seen.update(kwargs, called=True)
        return 7

    monkeypatch.setattr(importlib.import_module(module), "main", fake_main)
    return seen


def test_the_table_holds_every_command():
    subparsers = next(a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert list(subparsers.choices) == COMMANDS
    assert {argv[0] for argv, _, _ in ROUTES} | {"grade", "similarity"} == set(COMMANDS)


def test_similarity_translates_its_options(monkeypatch, capsys):
    seen = _record(monkeypatch, "grader.similarity.command")
    argv = ["similarity", "subs", "more", "--out", "o", "--gradebook", "g.sqlite", "--threshold", "0.7", "--workers", "1"]
    assert cli.main(argv) == 7
    o = seen.pop("options")
    assert seen == {"called": True, "paths": [Path("subs"), Path("more")], "out": Path("o"), "gradebook": Path("g.sqlite")}
    assert (o.threshold, o.workers, o.k) == (0.7, 1, SimilarityOptions().k)
    for bad in (["--threshold", "0"], ["--threshold", "1.5"], ["--workers", "-1"]):
        with pytest.raises(SystemExit) as stop:
            cli.main(["similarity", "subs", "--out", "o", *bad])
        assert stop.value.code == 2
    assert "--threshold must be" in capsys.readouterr().err


def test_nbgrader_grade_translates_its_own_options_and_the_batchs(monkeypatch, tmp_path, capsys):
    seen = _record(monkeypatch, "grader.nbgrader_course.grade")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stop:  # the course folder is checked before anything starts
        cli.main(["nbgrader", "grade", "course"])
    assert stop.value.code == 2 and "course: no such course folder" in capsys.readouterr().err and not seen
    (tmp_path / "course").mkdir()
    argv = ["nbgrader", "grade", "course", "a1", "a2", "--from", "autograded", "--out", "o", "--db", "sqlite:///x.db",
            "--secret-file", "k", "--workers", "1", "--cases", "t=2", "--no-sandbox", "--new-secret"]
    assert cli.main(argv) == 7
    o = seen.pop("options")
    assert seen == {"called": True, "course": Path("course"), "assignments": ["a1", "a2"], "folder": "autograded",
                    "out": Path("o"), "db_url": "sqlite:///x.db", "secret_file": Path("k"), "new_secret": True}
    assert (o.workers, o.cases, o.sandbox) == (1, {"t": 2}, False)
    seen = _record(monkeypatch, "grader.nbgrader_course.grade")
    assert cli.main(["nbgrader", "grade", "course"]) == 7
    assert (seen["assignments"], seen["folder"], seen["out"], seen["db_url"]) == ([], "submitted", None, None)


@pytest.mark.parametrize("command", COMMANDS)
def test_each_command_has_its_help(command, capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main([command, "--help"])
    out = capsys.readouterr().out
    assert stop.value.code == 0 and out.startswith(f"usage: jgrade {command}")


@pytest.mark.parametrize(("argv", "module", "expected"), ROUTES, ids=[" ".join(r[0]) for r in ROUTES])
def test_each_command_reaches_its_modules_main(argv, module, expected, monkeypatch):
    seen = _record(monkeypatch, module)
    assert cli.main(argv) == 7  # the module's exit code is the command's
    assert seen.pop("called") and seen == expected


def test_grade_translates_every_option(monkeypatch, tmp_path):
    seen = _record(monkeypatch, "grader.batch.command")
    monkeypatch.chdir(tmp_path)  # the paths are checked before anything starts: they must be there
    (tmp_path / "a.ipynb").write_text("{}")
    (tmp_path / "b").mkdir()
    argv = ["grade", "a.ipynb", "b", "--out", "o", "--secret-file", "k", "--student", "zoe", "--attempt", "42",
            "--workers", "3", "--no-pin", "--force", "--cases", "t=2", "--cases", "u=1", "--cell-timeout", "5",
            "--call-timeout", "1.5", "--gradebook", "g.sqlite", "--no-sandbox", "--memory-mib", "512",
            "--max-processes", "9", "--scheduler", "tcp://h:1", "--every-cell"]
    assert cli.main(argv) == 7
    assert (seen["paths"], seen["out"], seen["secret_file"], seen["student"]) == \
        ([Path("a.ipynb"), Path("b")], Path("o"), Path("k"), "zoe")
    o = seen["options"]
    assert (o.attempt, o.workers, o.pin_workers, o.force, o.cases, o.cell_timeout, o.call_timeout, o.gradebook,
            o.sandbox, o.memory_mib, o.max_processes, o.scheduler) == \
        ("42", 3, False, True, {"t": 2, "u": 1}, 5.0, 1.5, Path("g.sqlite"), False, 512, 9, "tcp://h:1")
    assert seen["new_secret"] is False


@pytest.mark.parametrize("command", ["grade", "gradescope"])
def test_a_malformed_case_count_is_a_usage_error(command, monkeypatch, capsys):
    seen = _record(monkeypatch, {"grade": "grader.batch.command", "gradescope": "grader.gradescope.build"}[command])
    argv = ["grade", "x.ipynb", "--out", "o"] if command == "grade" else ["gradescope", "--out", "a.zip"]
    with pytest.raises(SystemExit) as stop:
        cli.main([*argv, "--cases", "t=0"])
    assert stop.value.code == 2 and "--cases: expected TASK=K with K a positive integer, got 't=0'" in \
        capsys.readouterr().err
    assert seen == {}


@pytest.mark.parametrize("command", ["export", "report"])
def test_a_missing_gradebook_is_a_message_and_exit_code_2(command, monkeypatch, capsys):
    def fail(**kwargs):
        raise FileNotFoundError("no gradebook here")

    monkeypatch.setattr(importlib.import_module(f"grader.outputs.{command}"), "main", fail)
    assert cli.main([command, "r"]) == 2
    assert capsys.readouterr().err == f"jgrade {command}: no gradebook here\n"


@pytest.mark.parametrize("bad", [["--workers", "-1"], ["--workers", "0"], ["--workers", "two"], ["--memory-mib", "0"],
                                 ["--max-processes", "-3"], ["--cell-timeout", "0"], ["--call-timeout", "nan"],
                                 ["--call-timeout", "-1"]])
def test_grade_refuses_a_bad_number_at_once_and_makes_nothing(bad, tmp_path, capsys, monkeypatch):
    """A bad count or time is a usage error naming the option, before a kernel starts or the
    results folder is made (``--workers -1`` was a traceback, ``--workers 0`` accepted)."""
    seen = _record(monkeypatch, "grader.batch.command")
    (tmp_path / "subs").mkdir()
    with pytest.raises(SystemExit) as stop:
        cli.main(["grade", str(tmp_path / "subs"), "--out", str(tmp_path / "out"), *bad])
    assert stop.value.code == 2 and bad[0] in capsys.readouterr().err
    assert not seen and not (tmp_path / "out").exists()


def test_grade_names_a_wrong_path_before_anything_starts(tmp_path, capsys, monkeypatch):
    started = []
    monkeypatch.setattr("grader.kernels.sandbox.probe_early", lambda options: started.append(options))
    seen = _record(monkeypatch, "grader.batch.command")
    with pytest.raises(SystemExit) as stop:
        cli.main(["grade", str(tmp_path / "submisions"), "--out", str(tmp_path / "out")])
    assert stop.value.code == 2 and "submisions: no such file or folder" in capsys.readouterr().err
    assert not started and not seen and not (tmp_path / "out").exists()
