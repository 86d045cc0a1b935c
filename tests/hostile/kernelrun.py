"""Kernels for the tests of a kernel's limits: one session started on notebook cells, a cell run.

The three ways a kernel can be started: forked warm, cold in the sandbox, and cold without the
sandbox (the Gradescope case). Memory sizes in these tests are modest: the machine is shared, so
a kernel's limits are lowered instead of allocating gigabytes.
"""

from __future__ import annotations

import os

import nbformat
import pytest

from grader.kernels import cgroup
from grader.kernels.session import Session
from grader.options import Options

CGROUP, NO_CGROUP = cgroup.probe()
BASE = Options(cell_timeout=30, disk_mib=48)
MODES = {"warm": BASE, "cold": BASE.with_(warm_kernels=False),
         "no-sandbox": BASE.with_(warm_kernels=False, sandbox=False)}
needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="a kernel's own user needs a grader running as root")
needs_cgroup = pytest.mark.skipif(CGROUP is None, reason=f"no cgroup here: {NO_CGROUP}")


def kernels(**changes):
    """Run a test once per way of starting a kernel, with ``changes`` to its options."""
    return pytest.mark.parametrize("options", [o.with_(**changes) for o in MODES.values()], ids=list(MODES))


def started(options: Options, *sources: str) -> Session:
    """A started session on a notebook of ``sources`` (cells not run yet)."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    session = Session(nb, options)
    session.start()
    return session


def execute(session: Session, index: int = 0) -> str:
    """Run the notebook's cell ``index`` in the session's kernel; what it printed (an error is a failure)."""
    cell = session.nb.cells[index]
    session.client.execute_cell(cell, index)
    errors = [o for o in cell.outputs if o.get("output_type") == "error"]
    assert not errors, f"raised {errors[0]['ename']}: {errors[0]['evalue']}"
    return "".join(o.get("text", "") for o in cell.outputs if o.get("output_type") == "stream")
