"""``jgrade``: the command line. It only translates arguments; each command lives in its own module."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="jgrade", description="The Jacobian course's grader.")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="show the course at work on bundled material")
    args = parser.parse_args(argv)
    if args.command == "demo":
        from grader import demo

        return demo.main()
    parser.error(f"unknown command {args.command!r}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
