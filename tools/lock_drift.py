"""What ``make test-latest`` installed that the locks pin otherwise: the upgrade ``make lock`` would make.

Usage: ``python tools/lock_drift.py LOCK VENV [LOCK VENV ...]``. Prints, for each pair, every
package whose version in the virtual environment ``VENV`` differs from its pin in ``LOCK``, or
that one of them has and the other has not. It only reports; it always exits 0.

Examples
--------
>>> pins_of("numpy==2.4.6 \\\\\\n    --hash=sha256:00\\n    # via sympy\\nJinja2==3.1.6 \\\\\\n")
{'numpy': '2.4.6', 'jinja2': '3.1.6'}
>>> drift({"numpy": "2.4.6", "six": "1.17.0"}, {"numpy": "2.5.0", "tzdata": "2026.6"})
['numpy 2.4.6 -> 2.5.0', 'six 1.17.0 -> (not installed)', 'tzdata (not in the lock) -> 2026.6']
"""

from __future__ import annotations

import importlib.metadata
import re
import sys
from pathlib import Path

#: What no lock pins: this project, and what ``python -m venv`` puts in every environment.
_NOT_LOCKED = {"jacobian-course", "pip", "setuptools"}
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s\\;]+)", re.MULTILINE)


def normalized(name: str) -> str:
    """A distribution's name as PEP 503 compares it."""
    return re.sub(r"[-_.]+", "-", name).lower()


def pins_of(text: str) -> dict[str, str]:
    """``name -> version`` of every ``name==version`` line of a lock."""
    return {normalized(m[1]): m[2] for m in _PIN.finditer(text)}


def installed(venv: Path) -> dict[str, str]:
    """``name -> version`` of every distribution in ``venv``'s site-packages (read, not imported)."""
    folders = [str(p) for p in sorted(Path(venv).glob("lib/python3*/site-packages"))]
    found: dict[str, str] = {}
    for dist in importlib.metadata.distributions(path=folders):
        found.setdefault(normalized(dist.metadata["Name"]), dist.version)
    return found


def drift(pinned: dict[str, str], have: dict[str, str]) -> list[str]:
    """One line per package whose lock and environment differ, sorted by name."""
    lines = []
    for name in sorted(set(pinned) | set(have)):
        old, new = pinned.get(name), have.get(name)
        if old != new:
            lines.append(f"{name} {old or '(not in the lock)'} -> {new or '(not installed)'}")
    return lines


def main(argv: list[str]) -> int:
    if len(argv) % 2:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    for lock, venv in zip(argv[::2], argv[1::2]):
        pinned = pins_of(Path(lock).read_text())
        have = {k: v for k, v in installed(Path(venv)).items() if k in pinned or k not in _NOT_LOCKED}
        lines = drift(pinned, have)
        print(f"{venv} against {lock}: " + (f"{len(lines)} differ" if lines else "the same versions"))
        for line in lines:
            print(f"  {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
