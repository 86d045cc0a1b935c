"""`jgrade gradescope` end to end: build the zip, unpack it as Gradescope does, run its real
``run_autograder`` on submissions, and read ``results.json`` against Gradescope's specification.

``setup.sh`` is not run (it installs); ``run_autograder`` is pointed at this checkout's ``.venv``
and ``.venv-kernel`` by the variables it documents for exactly this.
"""

from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from exercises.catalog import EXERCISES
from grader import __version__, cli
from grader.course import cells, demo, solve
from grader.gradescope import autograder as gradescope, config
from grader.seeds import seed_label

ROOT = Path(__file__).resolve().parents[2]
SECRET = "gradescope-test-secret-0123456789abcdef"
NOTEBOOK = "01_rigid_motion"  # the cheapest to grade
KERNEL_PYTHON = ROOT / ".venv-kernel" / "bin" / "python"
TOP_KEYS = {"score", "execution_time", "output", "output_format", "stdout_visibility", "tests", "extra_data"}
TEST_KEYS = {"name", "name_format", "number", "score", "max_score", "status", "output", "output_format",
             "visibility", "extra_data"}
ADA = {"id": 1001, "created_at": "2026-12-01T10:00:00.000000-08:00", "assignment": {"id": 5, "title": "HW 1"},
       "users": [{"email": "Ada@Uni.edu", "id": 7, "name": "Ada"}], "previous_submissions": []}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The autograder zip, as `jgrade gradescope` builds it, and solved and wrong notebooks."""
    base = tmp_path_factory.mktemp("gradescope")
    secret = base / "secret.key"
    secret.write_text(SECRET + "\n")
    zip_path = base / "autograder.zip"
    assert cli.main(["gradescope", "--out", str(zip_path), "--secret-file", str(secret), "--notebook", NOTEBOOK]) == 0
    path, exercise = next((p, e) for p, e in cells.course_notebooks() if e.name == NOTEBOOK)
    solved = solve.solve_notebook(cells.refresh(cells.read(path), exercise), exercise)
    cells.write(solved, base / "solved" / f"{NOTEBOOK}.ipynb")
    wrong = solve.solve_notebook(cells.refresh(cells.read(path), exercise), exercise)
    for cell in wrong.cells:  # skew transposed, as a student would write it
        if cells.role(cell) == "answer" and cells.function_of(cell) == "skew":
            cell.source = demo._load_mistakes()[NOTEBOOK]["skew"].strip() + "\n"
    cells.write(wrong, base / "wrong" / f"{NOTEBOOK}.ipynb")
    return {"base": base, "zip": zip_path, "secret": secret, "solved": base / "solved" / f"{NOTEBOOK}.ipynb",
            "wrong": base / "wrong" / f"{NOTEBOOK}.ipynb"}


def gradescope_root(built, tmp_path: Path, files: dict[str, bytes | Path], metadata: dict | None = ADA) -> Path:
    """A folder laid out like Gradescope's /autograder, with the zip unpacked into source/."""
    root = tmp_path / "autograder"
    (root / "source").mkdir(parents=True)
    with zipfile.ZipFile(built["zip"]) as zf:
        zf.extractall(root / "source")
    shutil.copy(root / "source" / "run_autograder", root / "run_autograder")  # as Gradescope does
    (root / "submission").mkdir()
    (root / "results").mkdir()
    for name, content in files.items():
        target = root / "submission" / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, Path):
            shutil.copy(content, target)
        else:
            target.write_bytes(content)
    if metadata is not None:
        (root / "submission_metadata.json").write_text(json.dumps(metadata))
    return root


def run_autograder(root: Path, **env) -> dict:
    environment = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": os.environ.get("HOME", "/root"),
                   "JGRADE_GRADESCOPE_ROOT": str(root), "JGRADE_PYTHON": sys.executable,
                   "JGRADE_KERNEL_PYTHON": str(KERNEL_PYTHON), **env}
    proc = subprocess.run(["bash", str(root / "run_autograder")], env=environment, capture_output=True, text=True,
                          timeout=300, cwd=root)
    assert proc.returncode == 0, proc.stderr
    results = json.loads((root / "results" / "results.json").read_text())
    results["_stdout"] = proc.stdout + proc.stderr
    return results


def check_shape(results: dict) -> None:
    """results.json as Gradescope's specification describes it."""
    assert TOP_KEYS <= set(results) | {"_stdout"}
    assert isinstance(results["score"], float) and isinstance(results["execution_time"], int)
    assert results["output_format"] == "md" and results["stdout_visibility"] == "hidden"
    assert isinstance(results["output"], str) and isinstance(results["extra_data"], dict)
    for t in results["tests"]:
        assert set(t) == TEST_KEYS
        assert isinstance(t["name"], str) and isinstance(t["output"], str) and t["output"]
        assert isinstance(t["score"], float) and isinstance(t["max_score"], float) and 0 <= t["score"] <= t["max_score"]
        assert t["status"] in ("passed", "failed") and t["output_format"] == "md"
        assert t["visibility"] in config.VISIBILITIES
        assert (t["status"] == "passed") == (t["score"] == t["max_score"])
    assert results["score"] == pytest.approx(sum(t["score"] for t in results["tests"]))


def reference_code_lines() -> set[str]:
    """Lines of the reference's code (docstrings left out), long enough to be telling."""
    lines = set()
    for path in (ROOT / "reference").glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            body = getattr(node, "body", None)
            if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and isinstance(
                    getattr(body[0], "value", None), ast.Constant) and isinstance(body[0].value.value, str):
                body.pop(0)
        lines |= {line.strip() for line in ast.unparse(tree).splitlines() if len(line.strip()) >= 30}
    return lines


def test_the_zip_holds_the_scripts_the_grader_the_reference_and_the_secret_and_nothing_else(built):
    with zipfile.ZipFile(built["zip"]) as zf:
        names = set(zf.namelist())
        modes = {i.filename: i.external_attr >> 16 for i in zf.infolist()}
        assert zf.read("jgrade-secret.key").strip() == SECRET.encode()
        config = json.loads(zf.read("jgrade-gradescope.json"))
        assert zf.read("reference/rigid_motion.py") == (ROOT / "reference" / "rigid_motion.py").read_bytes()
    assert {"setup.sh", "run_autograder", "pyproject.toml", "kernel-requirements.txt", "tools/install-sandbox.sh",
            "requirements/autograder.lock", "requirements/kernel.lock",
            "grader/gradescope/autograder.py", "grader/gradescope/__main__.py", "grader/pipeline.py", "exercises/catalog.py", "reference/__init__.py"} <= names
    assert modes["run_autograder"] & 0o111 and modes["setup.sh"] & 0o111 and modes["jgrade-secret.key"] & 0o077 == 0
    assert not [n for n in names if n.startswith(("tests/", ".venv", "notebooks/", "samples/", "build/"))
                or "__pycache__" in n or n.endswith(".pyc") or "/." in n or n.endswith(".key") and n != "jgrade-secret.key"]
    assert config["notebooks"] == [NOTEBOOK] and config["grader_version"] == __version__
    again = built["base"] / "again.zip"
    assert cli.main(["gradescope", "--out", str(again), "--secret-file", str(built["secret"]), "--notebook", NOTEBOOK]) == 0
    assert again.read_bytes() == built["zip"].read_bytes()  # reproducible


def test_the_command_rejects_unknown_notebooks_and_tasks(built, capsys):
    out = built["base"] / "bad.zip"
    assert cli.main(["gradescope", "--out", str(out), "--secret-file", str(built["secret"]), "--notebook", "07_x"]) == 2
    assert cli.main(["gradescope", "--out", str(out), "--secret-file", str(built["secret"]), "--notebook", NOTEBOOK,
                     "--cases", "basic_jacobian=3"]) == 2
    err = capsys.readouterr().err
    assert "no notebook '07_x'" in err and "no task 'basic_jacobian' in 01_rigid_motion" in err and not out.exists()


def test_the_student_is_the_submitters_email_else_their_id_else_the_submission():
    assert gradescope.student_id(ADA) == ("ada@uni.edu", "email")
    assert gradescope.student_id(ADA, "id") == ("gradescope-user-7", "user id")
    group = {"id": 3, "users": [{"email": "zed@uni.edu", "id": 1}, {"email": "bo@uni.edu", "id": 2}]}
    assert gradescope.student_id(group)[0] == gradescope.student_id({**group, "users": group["users"][::-1]})[0]
    assert gradescope.student_id({"id": 3, "users": "nonsense"}) == ("gradescope-submission-3", "submission id")
    assert gradescope.student_id({}) == ("gradescope-unknown", "none")


@pytest.mark.kernel
def test_a_solved_notebook_scores_full_marks_and_results_hold_no_secret_and_no_reference(built, tmp_path):
    results = run_autograder(gradescope_root(built, tmp_path, {f"{NOTEBOOK}.ipynb": built["solved"]}))
    check_shape(results)
    exercise = EXERCISES[NOTEBOOK]
    assert results["score"] == exercise.max_score
    assert [t["name"] for t in results["tests"]] == [f"{exercise.title}: {t.name}" for t in exercise.tasks]
    assert [t["number"] for t in results["tests"]] == ["1.1", "1.2", "1.3", "1.4"]
    assert all(t["status"] == "passed" for t in results["tests"])
    extra = results["extra_data"]
    assert extra["grader_version"] == __version__ and extra["student"] == "ada@uni.edu"
    assert extra["attempt"] == "1001"  # each submission draws cases of its own; a regrade of it the same
    assert extra["seed_labels"] == {NOTEBOOK: seed_label(SECRET.encode(), "ada@uni.edu", NOTEBOOK, "1001")}
    assert set(extra["isolation"]) >= {"filesystem", "network", "clean_environment", "warnings"}
    installed = subprocess.run([str(KERNEL_PYTHON), "-c", "import importlib.metadata as m, json, platform; print(json."
                                "dumps({'python': platform.python_version(), **{n: m.version(n) for n in ('numpy', "
                                "'sympy', 'matplotlib')}}))"], capture_output=True, text=True, check=True).stdout
    assert extra["kernel_versions"] == json.loads(installed)  # as installed in the kernel's environment
    assert f"kernel: python {extra['kernel_versions']['python']}, numpy " in results["_stdout"]
    assert f"from {tmp_path / 'autograder' / 'source'}" in results["_stdout"]  # the bundled grader ran
    text = (tmp_path / "autograder" / "results" / "results.json").read_text()
    assert SECRET not in text
    assert not [line for line in reference_code_lines() if line in text]
    student_facing = results["output"] + "".join(t["output"] + t["name"] for t in results["tests"])
    assert "seed-" not in student_facing and "ada@uni.edu" not in student_facing


@pytest.mark.kernel
def test_a_wrong_task_scores_less_names_the_mistake_and_says_what_feedback_md_says(built, tmp_path):
    results = run_autograder(gradescope_root(built, tmp_path, {f"{NOTEBOOK}.ipynb": built["wrong"],
                                                               "notes.txt": b"my notes"}))
    check_shape(results)
    by_task = {t["extra_data"]["task"]: t for t in results["tests"]}
    skew = by_task["skew"]
    assert skew["status"] == "failed" and skew["score"] < skew["max_score"]
    assert "skew transposed" in skew["output"] and "First failing case" in skew["output"]
    assert all(t["status"] == "passed" for name, t in by_task.items() if name != "skew")
    assert results["score"] < EXERCISES[NOTEBOOK].max_score
    assert "`notes.txt` is not a notebook" in results["output"]
    # the same student, secret, notebook and attempt (the submission id) through `jgrade grade`: the same feedback
    out = tmp_path / "graded"
    assert cli.main(["grade", str(built["wrong"]), "--out", str(out), "--secret-file", str(built["secret"]),
                     "--student", "ada@uni.edu", "--attempt", str(ADA["id"]), "--workers", "1"]) == 0
    feedback_md = (out / "ada@uni.edu" / "feedback.md").read_text()
    graded = json.loads((out / "ada@uni.edu" / f"{NOTEBOOK}.json").read_text())
    for t in results["tests"]:
        section = t["output"].split("\n\n", 1)[-1] if t["status"] == "failed" else t["output"].splitlines()[-1]
        assert section.strip() in feedback_md, t["name"]
    assert [t["score"] for t in results["tests"]] == [t["score"] for t in graded["tasks"]]
    assert results["extra_data"]["seed_labels"][NOTEBOOK] == graded["seed"]


def test_no_notebook_a_broken_one_and_a_stray_one_each_get_a_clear_message(built, tmp_path):
    results = run_autograder(gradescope_root(built, tmp_path / "none", {"answers.pdf": b"%PDF-1.4"}))
    check_shape(results)
    assert results["score"] == 0.0 and len(results["tests"]) == len(EXERCISES[NOTEBOOK].tasks)
    assert all("has no notebook for **01_rigid_motion**" in t["output"] for t in results["tests"])
    assert "`answers.pdf` is not a notebook" in results["output"] and "not submitted" in results["output"]

    broken = (ROOT / "samples" / "broken" / "02_velocity_propagation.ipynb").read_bytes()
    results = run_autograder(gradescope_root(built, tmp_path / "broken", {
        f"{NOTEBOOK}.ipynb": broken, "my_notes.ipynb": (ROOT / "samples" / "broken" / "my_notes.ipynb"),
        ".ipynb_checkpoints/01_rigid_motion-checkpoint.ipynb": b"{}"}))
    check_shape(results)
    assert results["score"] == 0.0
    assert all("could not be graded" in t["output"] and "not a readable notebook" in t["output"]
               for t in results["tests"])
    assert "`my_notes.ipynb` was not graded: not one of the course's notebooks" in results["output"]
    assert "checkpoint" not in results["output"]


def test_a_failing_grader_still_leaves_a_results_json_that_says_so(built, tmp_path):
    root = gradescope_root(built, tmp_path / "no-python", {f"{NOTEBOOK}.ipynb": built["solved"]})
    results = run_autograder(root, JGRADE_PYTHON=str(tmp_path / "no-such-python"))
    assert results["score"] == 0.0 and results["tests"] == [] and "could not run" in results["output"]
    assert results["extra_data"]["grader_exit_status"] == 127

    root = gradescope_root(built, tmp_path / "no-secret", {f"{NOTEBOOK}.ipynb": built["solved"]})
    (root / "source" / "jgrade-secret.key").write_text("short\n")
    results = run_autograder(root)
    check_shape(results)
    assert results["score"] == 0.0 and "could not grade this submission" in results["output"]
    assert "at least 16 bytes" in results["extra_data"]["error"] and "short" not in results["output"]
