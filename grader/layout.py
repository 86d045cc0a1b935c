"""Where the project's own folders are, relative to this checkout (or an autograder's copy of it)."""

from __future__ import annotations

from pathlib import Path

#: The project's root: the folder holding ``grader/``, ``exercises/``, ``reference/`` and ``notebooks/``.
ROOT = Path(__file__).resolve().parent.parent
EXERCISES_DIR = ROOT / "exercises"
NOTEBOOKS_DIR = ROOT / "notebooks"
SAMPLES_DIR = ROOT / "samples"
#: The students' kernels' own environment (``make kernel-env``), without this project in it.
KERNEL_VENV = ROOT / ".venv-kernel"
