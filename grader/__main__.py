"""``python -m grader``: the same as ``jgrade``."""

from grader.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
