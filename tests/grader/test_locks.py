"""The locks: every dependency pinned with hashes, and every install path installing from them.

The install paths are read as they are (the Makefile through ``make -n``, which prints what a
target would run and runs nothing; ``.ci/run``, Gradescope's ``setup.sh``, the zip's file list,
README's instructions for the Dask workers): each ``pip install`` in them must take a lock with
``--require-hashes``, or install the project itself with ``--no-deps``.
"""

from __future__ import annotations

import doctest
import importlib.util
import re
import shlex
import subprocess
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from grader.gradescope import build

ROOT = Path(__file__).resolve().parents[2]
REQ = ROOT / "requirements"
LOCKS = ("grader", "autograder", "kernel")
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==(\S+) \\$")
HASH = re.compile(r"^    --hash=sha256:[0-9a-f]{64}( \\)?$")


def lock_entries(name: str) -> dict[str, tuple[str, frozenset[str]]]:
    """``name -> (version, hashes)`` of a lock, refusing any line that is not a pin, a hash or a comment."""
    entries: dict[str, tuple[str, set[str]]] = {}
    current = None
    for n, line in enumerate((REQ / f"{name}.lock").read_text().splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if m := PIN.match(line):
            current = canonicalize_name(m[1])
            assert current not in entries, f"{name}.lock:{n}: {current} pinned twice"
            entries[current] = (m[2], set())
        elif HASH.match(line) and current is not None:
            entries[current][1].add(line.split("sha256:")[1].split()[0])
        else:
            raise AssertionError(f"{name}.lock:{n}: neither an exact pin, a hash nor a comment: {line!r}")
    return {k: (v, frozenset(h)) for k, (v, h) in entries.items()}


def requirements_of(lines) -> list[Requirement]:
    return [Requirement(line.split("#")[0].strip()) for line in lines if line.split("#")[0].strip()]


PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
BASE = requirements_of(PYPROJECT["project"]["dependencies"])
EXTRAS = [r for extra in ("test", "lab", "cluster", "service")
          for r in requirements_of(PYPROJECT["project"]["optional-dependencies"][extra])]
BUILD = requirements_of((REQ / "build.in").read_text().splitlines())
KERNEL = requirements_of((ROOT / "kernel-requirements.txt").read_text().splitlines())


@pytest.mark.parametrize("lock", LOCKS)
def test_each_lock_pins_every_package_exactly_with_its_hashes(lock):
    entries = lock_entries(lock)
    assert entries and all(hashes for _, hashes in entries.values())
    assert "jacobian-course" not in entries  # the project is installed from the checkout, with --no-deps


@pytest.mark.parametrize("lock, wanted", [("grader", BASE + EXTRAS + BUILD), ("autograder", BASE + BUILD),
                                          ("kernel", KERNEL)])
def test_every_top_level_dependency_is_pinned_in_its_lock_within_its_bounds(lock, wanted):
    entries = lock_entries(lock)
    for req in wanted:
        name = canonicalize_name(req.name)
        assert name in entries, f"{req} is not in requirements/{lock}.lock: run `make lock`"
        assert req.specifier.contains(entries[name][0], prereleases=True), \
            f"{lock}.lock pins {name}=={entries[name][0]}, outside {req}: run `make lock`"


def test_the_build_requirements_are_pyprojects_and_pinned():
    declared = {canonicalize_name(Requirement(r).name): str(Requirement(r).specifier)
                for r in PYPROJECT["build-system"]["requires"]}
    assert {canonicalize_name(r.name): str(r.specifier) for r in BUILD if r.name != "pip"} == declared


@pytest.mark.parametrize("lock", ["autograder", "kernel"])
def test_gradescope_and_the_kernel_get_the_graders_versions_of_what_they_share(lock):
    grader, other = lock_entries("grader"), lock_entries(lock)
    assert set(other) <= set(grader)
    assert {n: other[n] for n in other} == {n: grader[n] for n in other}
    if lock == "kernel":
        assert {"numpy", "sympy", "matplotlib", "ipykernel"} <= set(other)
        assert not {"jacobian-course", "nbclient", "pytest"} & set(other)  # nothing of the grader's own


def pip_installs(text: str) -> list[list[str]]:
    """The arguments after ``install`` of each ``pip install`` command in shell text (continuation
    lines joined, commands split at ``&&``, ``||``, ``;`` and ``|``)."""
    found = []
    for line in re.sub(r"\\\n\s*", " ", text).splitlines():
        lexer = shlex.shlex(line, posix=True, punctuation_chars=True)
        lexer.whitespace_split = True
        command: list[str] = []
        for word in [*lexer, ";"]:
            if word in ("&&", "||", ";", "|", "&"):
                if "install" in command and any(w.endswith("pip") or w == "pip" for w in command):
                    found.append(command[command.index("install") + 1:])
                command = []
            else:
                command.append(word)
    return found


def assert_pinned(installs: list[list[str]], where: str, locks: set[str]) -> set[str]:
    """Every install takes a lock with hashes, or installs the project with --no-deps; returns the locks used."""
    used = set()
    for args in installs:
        if "--no-deps" in args:
            assert "--no-build-isolation" in args, f"{where}: {args}: the build must use the lock's setuptools"
            assert not [a for a in args if not a.startswith("-") and a not in (".", "$SOURCE")
                        and not a.endswith("/source")], f"{where}: {args} installs more than the project"
            continue
        assert "--require-hashes" in args and "-r" in args, f"{where}: pip install {' '.join(args)} is not from a lock"
        lock = args[args.index("-r") + 1].replace('"', "").replace("$SOURCE/", "")
        assert lock in locks, f"{where}: installs from {lock}"
        positional = [a for i, a in enumerate(args) if not a.startswith("-") and args[i - 1] != "-r"]
        assert not positional, f"{where}: installs {positional} beside the lock"
        used.add(lock)
    return used


def make_dry_run(*targets: str, **variables: str) -> str:
    """What ``make`` would run for ``targets`` from scratch (``-B``), printed and not run (``-n``)."""
    args = ["make", "-n", "-B", *targets, *(f"{k}={v}" for k, v in variables.items())]
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True, check=True).stdout


def test_make_installs_both_environments_from_the_locks_and_nothing_else():
    commands = make_dry_run("setup", "test", "validate", "demo", "bench", "lab")
    installs = pip_installs(commands)
    assert assert_pinned(installs, "make", {"requirements/grader.lock", "requirements/kernel.lock"}) == {
        "requirements/grader.lock", "requirements/kernel.lock"}
    assert sum("--no-deps" in args for args in installs) == 1  # the project itself, once
    assert not re.search(r"\buv\b", commands)  # locking is `make lock`'s alone


def test_the_stamps_depend_on_the_locks_so_a_changed_lock_reinstalls():
    rules = subprocess.run(["make", "-p", "-n", "-q", "help"], cwd=ROOT, capture_output=True, text=True).stdout
    prerequisites = {line.split(":", 1)[0]: line.split(":", 1)[1].split() for line in rules.splitlines()
                     if re.match(r"^\.venv[-\w]*/\.installed:", line)}
    assert "requirements/grader.lock" in prerequisites[".venv/.installed"]
    assert "requirements/kernel.lock" in prerequisites[".venv-kernel/.installed"]


def test_make_test_latest_installs_the_newest_releases_only_in_its_copy():
    latest = make_dry_run(".venv/.installed", ".venv-kernel/.installed", LATEST="1")
    assert "--require-hashes" not in latest
    assert "-e '.[test,lab,cluster,service]'" in latest and "-r kernel-requirements.txt" in latest
    rules = (ROOT / "Makefile").read_text()
    recipe = rules.split("\ntest-latest:", 1)[1].split("\n\n", 1)[0]
    assert "$(MAKE) -C $(LATEST_COPY) LATEST=1" in recipe and "tools/lock_drift.py" in recipe


def test_ci_runs_only_make_targets():
    lines = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()
             if line.strip() and not line.strip().startswith("#")]
    commands = [line for line in lines if not line.startswith(("set ", "cd ", "if ", "fi"))]
    assert commands == ["make test", "make validate", "make test-latest"]
    assert not pip_installs("\n".join(lines))


def test_gradescopes_setup_installs_both_environments_from_the_locks_in_the_zip():
    setup = (build.FILES / "setup.sh").read_text()
    in_zip = {name for name, _ in build.bundle_files()}
    used = assert_pinned(pip_installs(setup), "setup.sh", {"requirements/autograder.lock", "requirements/kernel.lock"})
    assert used == {"requirements/autograder.lock", "requirements/kernel.lock"} and used <= in_zip
    referenced = set(re.findall(r'\$SOURCE/([\w./-]+)', setup))
    assert referenced <= in_zip, f"setup.sh uses {referenced - in_zip}, which the zip does not carry"
    assert "--upgrade" not in setup


def test_readmes_instructions_for_the_dask_workers_install_from_the_locks():
    readme = (ROOT / "README.md").read_text()
    cluster = readme[readme.index("On a cluster:"):readme.index("For the LMS:")]
    assert "make setup" in cluster
    block = cluster.split("```sh", 1)[1].split("```", 1)[0]
    used = assert_pinned(pip_installs(block), "README", {"requirements/grader.lock", "requirements/kernel.lock"})
    assert used == {"requirements/grader.lock", "requirements/kernel.lock"}
    assert "pip install -e '.[cluster]'" not in readme


def test_the_drift_report_of_make_test_latest():
    spec = importlib.util.spec_from_file_location("lock_drift", ROOT / "tools" / "lock_drift.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert doctest.testmod(module).failed == 0
    pinned = module.pins_of((REQ / "kernel.lock").read_text())
    assert {n: v for n, (v, _) in lock_entries("kernel").items()} == pinned
