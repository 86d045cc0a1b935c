"""Warm kernels: forked from one parent, yet each as fresh and as shut in as a kernel started cold.

Each test runs cells in real kernels through ``Session`` and reads what they print.
"""

from __future__ import annotations

import json
import os

import nbformat
import pytest

from grader.kernels import sandbox, warm
from grader.kernels.session import Session
from grader.options import Options

pytestmark = pytest.mark.kernel
OPTIONS = Options(cell_timeout=20)
WHY_NOT = warm.available(OPTIONS)
needs_warm = pytest.mark.skipif(WHY_NOT is not None, reason=f"no warm kernels here: {WHY_NOT}")


def run(*sources: str, options: Options = OPTIONS) -> tuple[list[str], Session]:
    """Run ``sources`` as cells of one notebook in one kernel; what each cell printed."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    session = Session(nb, options)
    try:
        session.start()
        printed = []
        for index, cell in enumerate(nb.cells):
            session.client.execute_cell(cell, index)
            errors = [o for o in cell.outputs if o.get("output_type") == "error"]
            assert not errors, f"cell {index} raised {errors[0]['ename']}: {errors[0]['evalue']}"
            printed.append("".join(o.get("text", "") for o in cell.outputs if o.get("output_type") == "stream"))
        return printed, session
    finally:
        session.close()


@needs_warm
def test_kernels_are_forked_from_a_warm_parent_that_holds_the_libraries():
    parent = warm.parent_for(OPTIONS)
    assert parent is not None and parent.alive()
    hello = parent.ready()
    assert hello["ready"] and {"numpy", "sympy", "matplotlib.pyplot", "ipykernel.kernelapp"} <= set(hello["loaded"])
    printed, session = run("import sys; print('numpy' in sys.modules, 'reference' in sys.modules)")
    assert session.warm is parent
    assert printed == ["True False\n"]


@needs_warm
def test_what_a_kernel_inherits_is_kept_out_of_its_garbage_collector():
    """The warm parent freezes its objects before forking: a collection in the kernel does not
    walk them, so it does not touch (and copy) the pages the kernel shares with its parent."""
    printed, _ = run("import gc; print(gc.get_freeze_count())")
    assert int(printed[0]) > 100_000  # numpy, sympy, matplotlib and ipykernel's objects


@needs_warm
def test_a_kernel_leaves_nothing_behind_for_the_next_one():
    dirty = ("import os, subprocess, numpy\n"
             "open('/tmp/left-in-tmp', 'w').write('x')\n"
             "open(os.path.expanduser('~/left-in-home'), 'w').write('x')\n"
             "open('left-in-work', 'w').write('x')\n"
             "os.environ['LEFT'] = 'x'\n"
             "numpy.left = 'x'\n"
             "subprocess.Popen(['sleep', '300'])\n"
             "print(numpy.random.random())")
    first, _ = run(dirty)
    look = ("import os, numpy, json\n"
            "print(json.dumps({'tmp': os.path.exists('/tmp/left-in-tmp'),\n"
            "                  'home': os.path.exists(os.path.expanduser('~/left-in-home')),\n"
            "                  'work': os.path.exists('left-in-work'), 'env': 'LEFT' in os.environ,\n"
            "                  'module': hasattr(numpy, 'left'),\n"
            "                  'processes': sorted(int(p) for p in os.listdir('/proc') if p.isdigit()),\n"
            "                  'random': numpy.random.random()}))")
    second, _ = run(look)
    seen = json.loads(second[0])
    assert not (seen["tmp"] or seen["home"] or seen["work"] or seen["env"] or seen["module"]), seen
    assert seen["processes"][:2] == [1, 2] and len(seen["processes"]) <= 3, seen  # init, the kernel, maybe ps
    assert float(first[0]) != seen["random"], "both kernels drew the same random numbers"


@needs_warm
def test_a_warm_kernel_is_shut_in_like_a_cold_one():
    probe = ("import os, json, socket\n"
             "status = open('/proc/self/status').read()\n"
             "caps = [l.split()[1] for l in status.splitlines() if l.startswith(('CapEff', 'CapPrm', 'CapBnd'))]\n"
             "try:\n"
             "    socket.create_connection(('1.1.1.1', 80), timeout=2); net = True\n"
             "except OSError:\n"
             "    net = False\n"
             "fds = []\n"
             "for f in os.listdir('/proc/self/fd'):\n"
             "    try:\n"
             "        fds.append(os.readlink(f'/proc/self/fd/{f}'))\n"
             "    except OSError:\n"
             "        pass  # the descriptor listdir itself used\n"
             "import sys\n"
             "writable = [d for d in ('/', '/dev', '/dev/shm', '/run', '/var/tmp', '/usr', sys.prefix)\n"
             "            if os.path.isdir(d) and os.access(d, os.W_OK)]\n"
             "print(json.dumps({'writable': writable, 'uid': os.getuid(), 'gid': os.getgid(), 'groups': os.getgroups(), 'caps': caps,\n"
             "                  'pid': os.getpid(), 'net': net, 'sessions': os.path.isdir('/jgrade') and os.listdir('/jgrade'),\n"
             "                  'fds': fds, 'cwd': os.getcwd(), 'nnp': [l for l in status.splitlines() if 'NoNewPrivs' in l]}))")
    printed, session = run(probe)
    seen = json.loads(printed[0])
    uid = session.uid
    assert uid in sandbox.kernel_uids() and seen["uid"] == uid and seen["gid"] == uid and seen["groups"] == []
    assert all(int(c, 16) == 0 for c in seen["caps"]), seen["caps"]
    assert seen["nnp"] == ["NoNewPrivs:\t1"]
    assert seen["pid"] == 2 and seen["net"] is False and not seen["sessions"]
    assert seen["cwd"] == warm.WORK
    # /dev/shm is a tmpfs of the kernel's own (multiprocessing needs it), gone with the kernel
    assert seen["writable"] == ["/dev/shm"], "a kernel can write where the next one would read"
    # what it holds open is its own: its sockets, its output pipes, /dev/null; never the parent's requests
    parent = warm.parent_for(OPTIONS)
    assert not any(str(parent.sessions) in f for f in seen["fds"]), seen["fds"]


@pytest.mark.parametrize("warm_kernels", [
    pytest.param(True, marks=needs_warm),
    pytest.param(False, marks=pytest.mark.skipif(sandbox.probe(OPTIONS).filesystem and not sandbox.tether(),
                                                 reason="bubblewrap without its tether dies of the interrupt"))],
    ids=["warm", "cold"])
def test_a_kernel_is_interrupted_and_goes_on(warm_kernels):
    """A cold kernel's interrupt is SIGINT to its process group: only the kernel takes it (the
    sandbox's tether and bubblewrap do not), so it goes on without a restart, as a warm one does."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in
                                         ("x = 1", "while True:\n    pass", "print(x + 1)")])
    session = Session(nb, Options(cell_timeout=2, warm_kernels=warm_kernels))
    try:
        session.start()
        session.run_notebook()
        assert session.log.cells_timed_out == [1] and session.log.restarts == 0
    finally:
        session.close()


@needs_warm
def test_a_dead_warm_parent_is_replaced():
    parent = warm.parent_for(OPTIONS)
    parent.proc.kill()
    parent.proc.wait()
    printed, session = run("print(6 * 7)")
    assert printed == ["42\n"]
    assert session.warm is not None and session.warm is not parent and session.warm.alive()
    assert not os.path.exists(parent.sessions)


@needs_warm
def test_a_warm_parent_closed_while_it_imports_is_stopped_not_waited_for():
    """A batch with nothing left to grade (or interrupted at once) closes a parent that has not
    finished importing: it has forked no kernel, so it is killed rather than waited for."""
    parent = warm.WarmParent(OPTIONS)
    parent.close()
    assert parent.proc.returncode == -9
    assert not os.path.exists(parent.sessions)
    ready = warm.parent_for(OPTIONS)  # one that has said hello is asked to end, and ends by itself
    assert ready.ready()["ready"]
    warm.close_all()
    assert ready.proc.returncode == 0


@pytest.mark.parametrize("warm_kernels", [pytest.param(True, marks=needs_warm), False], ids=["warm", "cold"])
def test_input_history_is_kept_in_memory_and_never_written(warm_kernels):
    """Kernels start with sandbox.KERNEL_ARGUMENTS, cold or forked: a student's ``_``, ``Out``,
    ``In`` and ``%history`` work as in JupyterLab, but no thread writes a database per cell."""
    printed, _ = run(
        "6 * 7",
        "import glob, os\n"
        "ip = get_ipython()\n"
        "print(_, 42 in Out.values(), '6 * 7' in In)\n"
        "ip.run_line_magic('history', '')\n"
        "print(glob.glob(os.path.join(ip.profile_dir.location, 'history.sqlite*')), ip.kernel._execute_sleep)",
        options=Options(cell_timeout=20, warm_kernels=warm_kernels))
    lines = printed[1].splitlines()
    assert lines[0] == "42 True True"
    assert "6 * 7" in lines[1:-1]  # %history lists the cell
    assert lines[-1] == "[] 0.0"


def test_without_the_sandbox_kernels_start_cold():
    options = Options(sandbox=False)
    assert warm.available(options) is not None
    assert warm.parent_for(options) is None


def test_session_folders_of_a_killed_grader_are_swept(tmp_path):
    import subprocess

    gone = subprocess.Popen(["true"])
    gone.wait()
    dead = tmp_path / f"jgrade-warm-{gone.pid}-abc"
    alive = tmp_path / f"jgrade-warm-{os.getpid()}-def"
    other = tmp_path / "jgrade-warm-notapid-ghi"
    dead_cold, alive_cold = tmp_path / f"jgrade-{gone.pid}-xyz", tmp_path / f"jgrade-{os.getpid()}-uvw"
    for folder in (dead, alive, other, dead_cold, alive_cold):
        (folder / "s-1" / "work").mkdir(parents=True)
    sandbox.sweep_folders(tmp_path)
    assert not dead.exists() and alive.exists() and other.exists()
    assert not dead_cold.exists() and alive_cold.exists()
