"""Which Python and which numeric libraries students' kernels run: read from the kernel's
environment by the grader, never asked of a kernel.

A kernel could say anything about itself (a notebook can set ``numpy.__version__``), so the
versions a result names are learned before any student code runs and without running anything
of the environment: the kernel's interpreter is started isolated (``-I -S``: no ``site``, so no
``.pth`` file or ``sitecustomize`` of its packages runs; no environment variables, no user
folder, nothing from the current folder) and says only its own version and where its base
installation keeps packages; the grader then reads the installed distributions' metadata (the
``*.dist-info`` folders pip writes) from the environment's ``site-packages`` itself, in the order
the kernel imports from. They are what is installed, as pip installed it; they are as
trustworthy as the environment is out of the kernels' reach, which the sandbox mounts read-only
and which a kernel running as a user of its own cannot write (``SECURITY.md``).
"""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
from pathlib import Path

#: The libraries a result names: those whose releases can change what the same answer computes.
LIBRARIES = ("numpy", "sympy", "matplotlib")
#: What the isolated interpreter prints: its version, and its base installation's package folders.
_ASK = ("import json, platform, site, sys; "
        "print(json.dumps({'python': platform.python_version(), 'lib': 'python%d.%d' % sys.version_info[:2], "
        "'site': site.getsitepackages()}))")
_known: dict[str, tuple[tuple[str, str], ...]] = {}


def kernel_versions(python: str | Path) -> dict[str, str]:
    """The Python version of the interpreter ``python`` and the versions of :data:`LIBRARIES` it imports.

    Asked once per interpreter and process (a failure is not remembered, so it is asked again);
    a library that is not installed has no entry, and an interpreter that cannot be started
    gives an empty dict (the kernel will not start either, and says why).

    Parameters
    ----------
    python : path
        The kernel's interpreter, as ``sandbox.kernel_python`` names it (a virtual environment's
        ``bin/python``, not resolved through its links, or any other Python).

    Returns
    -------
    dict
        ``{"python": ..., "numpy": ..., "sympy": ..., "matplotlib": ...}``, in that order.

    Examples
    --------
    >>> import platform, sys
    >>> found = kernel_versions(sys.executable)
    >>> found["python"] == platform.python_version() and list(found)[:2] == ["python", "numpy"]
    True
    >>> kernel_versions("/no/such/python")
    {}
    """
    key = str(python)
    if key not in _known:
        about = _ask(key)
        if about is None:
            return {}
        folders = _package_folders(Path(key), about)
        found = [("python", about["python"])]
        found += [(name, v) for name in LIBRARIES if (v := installed_version(name, folders)) is not None]
        _known[key] = tuple(found)
    return dict(_known[key])


def installed_version(name: str, folders: list[str]) -> str | None:
    """The version of distribution ``name`` in the first of ``folders`` that holds it, read from its
    metadata; ``None`` when none does.

    >>> installed_version("no-such-distribution", []) is None
    True
    """
    for dist in importlib.metadata.distributions(name=name, path=list(folders)):
        return dist.version
    return None


def _ask(python: str) -> dict | None:
    try:
        done = subprocess.run([python, "-I", "-S", "-c", _ASK], capture_output=True, text=True, timeout=60,
                              stdin=subprocess.DEVNULL)
        about = json.loads(done.stdout) if done.returncode == 0 else None
    except (OSError, subprocess.TimeoutExpired, ValueError):
        return None
    ok = isinstance(about, dict) and isinstance(about.get("python"), str) and isinstance(about.get("lib"), str) \
        and isinstance(about.get("site"), list) and all(isinstance(p, str) for p in about["site"])
    return about if ok else None


def _package_folders(python: Path, about: dict) -> list[str]:
    """Where ``python`` imports installed packages from, in its order: a virtual environment's own
    ``site-packages`` (and its base's too when ``pyvenv.cfg`` says so), else the base's."""
    for root in (python.parent, python.parent.parent):  # where Python itself looks for pyvenv.cfg
        cfg = root / "pyvenv.cfg"
        if cfg.is_file():
            own = [str(root / "lib" / about["lib"] / "site-packages")]
            return own + about["site"] if _includes_system_packages(cfg) else own
    return list(about["site"])


def _includes_system_packages(cfg: Path) -> bool:
    for line in cfg.read_text(encoding="utf-8", errors="replace").splitlines():
        key, _, value = line.partition("=")
        if key.strip().lower() == "include-system-site-packages":
            return value.strip().lower() == "true"
    return False
