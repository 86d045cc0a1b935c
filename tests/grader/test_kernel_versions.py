"""A result names its kernel's Python, numpy, SymPy and matplotlib: as installed in the kernel's
environment, read by the grader, whatever the student's code says about them; results written
before they were recorded still load, and a regrade on other versions says what changed."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from grader.course import cells, solve
from grader.kernels import versions
from grader.layout import KERNEL_VENV
from grader.options import Options
from grader.pipeline import grade_notebook
from grader.results import RunLog, SubmissionResult, kernel_versions_changed

NOTEBOOK = "01_rigid_motion"
KERNEL_PYTHON = KERNEL_VENV / "bin" / "python"
#: What the kernel environment's own Python reports, in its usual mode (site-packages, .pth files
#: and all): read independently of grader.kernels.versions.
INDEPENDENT = ("import importlib.metadata as m, json, platform; print(json.dumps({'python': platform.python_version(), "
               "**{n: m.version(n) for n in ('numpy', 'sympy', 'matplotlib')}}))")


def fake_environment(root: Path, *, system_packages: bool = False) -> Path:
    """A virtual environment's layout around this machine's Python, holding distributions of made-up
    versions, a numpy package that claims another, and a ``.pth`` file that would leave a mark if run."""
    base = Path(sys._base_executable if hasattr(sys, "_base_executable") else sys.executable).resolve()
    (root / "bin").mkdir(parents=True)
    (root / "bin" / "python").symlink_to(base)
    (root / "pyvenv.cfg").write_text(f"home = {base.parent}\ninclude-system-site-packages = "
                                     f"{str(system_packages).lower()}\nversion = {platform.python_version()}\n")
    site = root / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}" / "site-packages"
    for name, version in (("numpy", "9.9.9"), ("SymPy", "0.0.1")):
        info = site / f"{name}-{version}.dist-info"
        info.mkdir(parents=True)
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (site / "numpy").mkdir()
    (site / "numpy" / "__init__.py").write_text("__version__ = '6.6.6'\n")
    mark = root / "the-pth-file-ran"
    (site / "zz-mark.pth").write_text(f"import pathlib; pathlib.Path({str(mark)!r}).touch()\n")
    return root / "bin" / "python"


def test_versions_are_read_from_the_environments_metadata_and_nothing_of_it_runs(tmp_path, monkeypatch):
    python = fake_environment(tmp_path / "env")
    (tmp_path / "elsewhere").mkdir()  # a module that would shadow the standard library's: ignored, isolated
    (tmp_path / "elsewhere" / "platform.py").write_text("def python_version():\n    return '0.0.0'\n")
    monkeypatch.setenv("PYTHONPATH", str(tmp_path / "elsewhere"))
    found = versions.kernel_versions(python)
    assert found == {"python": platform.python_version(), "numpy": "9.9.9", "sympy": "0.0.1"}  # no matplotlib there
    assert not (tmp_path / "env" / "the-pth-file-ran").exists()
    # the same layout run the usual way does run the .pth file: the check above means something
    subprocess.run([str(python), "-c", "pass"], check=True, env={**os.environ, "PYTHONPATH": ""})
    assert (tmp_path / "env" / "the-pth-file-ran").exists()


def test_an_environment_with_the_systems_packages_falls_back_on_them(tmp_path):
    found = versions.kernel_versions(fake_environment(tmp_path / "env", system_packages=True))
    assert found["numpy"] == "9.9.9" and found["sympy"] == "0.0.1"  # its own come first
    assert list(found) == ["python", "numpy", "sympy", *(["matplotlib"] if "matplotlib" in found else [])]


def test_an_interpreter_that_cannot_run_gives_no_versions_and_is_asked_again(tmp_path):
    python = tmp_path / "python"
    assert versions.kernel_versions(python) == {}
    python.symlink_to(Path(sys.executable).resolve())
    assert versions.kernel_versions(python)["python"] == platform.python_version()


@pytest.mark.kernel
@pytest.mark.skipif(not KERNEL_PYTHON.exists(), reason="no kernel environment (make kernel-env)")
def test_a_results_run_log_names_the_kernels_versions_as_installed_whatever_the_notebook_claims(tmp_path):
    path, exercise = next((p, e) for p, e in cells.course_notebooks() if e.name == NOTEBOOK)
    nb = solve.solve_notebook(cells.refresh(cells.read(path), exercise), exercise)
    nb.cells.append(nbformat.v4.new_code_cell(
        "import sys, numpy, sympy\nnumpy.__version__ = sympy.__version__ = '0.0.0'\nsys.version = '2.7.0'\n"))
    cells.write(nb, tmp_path / f"{NOTEBOOK}.ipynb")
    result = grade_notebook(tmp_path / f"{NOTEBOOK}.ipynb", "ada", b"k" * 32, Options())
    assert result.score == result.max_score
    installed = json.loads(subprocess.run([str(KERNEL_PYTHON), "-c", INDEPENDENT], capture_output=True, text=True,
                                          check=True).stdout)
    assert result.run.kernel_versions == installed
    written = result.to_json()
    assert written["run"]["kernel_versions"] == installed
    assert SubmissionResult.from_json(json.loads(json.dumps(written))) == result


def test_a_result_written_before_versions_were_recorded_still_loads():
    old = {"student": "ada", "notebook": NOTEBOOK, "score": 4.0, "max_score": 4.0, "tasks": [], "error": None,
           "seed": "seed-0123", "grader_version": "0.2.0",
           "run": {"cells_run": 12, "cells_raised": [], "cells_timed_out": [], "cells_that_killed_the_kernel": [],
                   "cells_skipped_over_budget": [], "restarts": 0, "output_dropped": False,
                   "killed_for_memory": False, "memory_guard": "watchdog", "isolation": None, "limits": {},
                   "cells_not_needed": [3]}}
    result = SubmissionResult.from_json(old)
    assert result.run.kernel_versions == {} and result.run.cells_run == 12
    assert result.to_json() == old  # written back byte for byte as it was: a rerun that reuses it changes nothing
    assert kernel_versions_changed(result, result.with_(run=RunLog(kernel_versions={"numpy": "2.4.6"}))) is None


def test_a_regrade_on_other_versions_names_what_changed_and_only_that():
    def graded(**kernel):
        return SubmissionResult("ada", NOTEBOOK, 4.0, 4.0, run=RunLog(kernel_versions=kernel))

    stored = SubmissionResult.from_json(graded(python="3.11.7", numpy="2.4.6", sympy="1.14.0",
                                               matplotlib="3.11.2").to_json())
    assert kernel_versions_changed(stored, graded(**stored.run.kernel_versions)) is None
    note = kernel_versions_changed(stored, graded(python="3.12.1", numpy="2.4.6", sympy="1.14.0", matplotlib="3.11.2"))
    assert note == "graded before with other kernel versions: python 3.11.7 -> 3.12.1"
    refused = SubmissionResult.refused("ada", NOTEBOOK, 4.0, "x.ipynb: the file is empty")
    assert kernel_versions_changed(stored, refused) is None and kernel_versions_changed(refused, stored) is None
