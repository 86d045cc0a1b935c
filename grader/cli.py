"""``jgrade``: the command line. It only translates arguments; each command lives in its own module."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="jgrade", description="The Jacobian course's grader.")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="show the course at work on bundled material")
    p = sub.add_parser("release", help="write the student bundle: notebooks with fresh public checks, and a README")
    p.add_argument("--out", type=Path, required=True, help="folder to write the bundle to")
    p = sub.add_parser("solve", help="write solution notebooks filled with the reference's code")
    p.add_argument("--out", type=Path, required=True, help="folder to write the solved notebooks to")
    args = parser.parse_args(argv)
    if args.command == "demo":
        from grader import demo

        return demo.main()
    if args.command == "release":
        from grader import release

        return release.main(out=args.out)
    if args.command == "solve":
        from grader import solve

        return solve.main(out=args.out)
    parser.error(f"unknown command {args.command!r}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
