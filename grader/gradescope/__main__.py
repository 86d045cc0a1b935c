"""``python -m grader.gradescope run|check``: what the autograder's scripts call inside the image."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from grader.gradescope.autograder import check, run


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m grader.gradescope",
                                     description="The grader inside a Gradescope autograder.")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, text in (("run", "grade ROOT/submission into ROOT/results/results.json"),
                       ("check", "check the configuration, the secret and the kernel")):
        p = sub.add_parser(name, help=text)
        p.add_argument("--root", type=Path, default=Path("/autograder"), help="Gradescope's folder (default /autograder)")
        p.add_argument("--kernel-python", type=Path, help="the Python of students' kernels")
    args = parser.parse_args(argv)
    if args.command == "check":
        return check(root=args.root, kernel_python=args.kernel_python)
    run(root=args.root, kernel_python=args.kernel_python)
    return 0


if __name__ == "__main__":
    sys.exit(main())
