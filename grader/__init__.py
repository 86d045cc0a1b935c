"""The grader: runs a student's notebook in its own kernel and judges the answers outside it."""

import sys

__version__ = "0.3.0"

# nbformat validates notebooks with jsonschema, whose format checkers import rfc3987-syntax when it
# is installed (Jupyter's own packages install it); that module builds 39 lark grammars as it is
# imported, about 4 s in every grader process (each `jgrade` command, each Gradescope run). No
# notebook schema uses the two formats it checks (IRIs), so the grader's processes go without it:
# a module set to None in sys.modules is one that cannot be imported (jsonschema then skips them).
sys.modules.setdefault("rfc3987_syntax", None)
