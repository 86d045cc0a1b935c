"""One kernel, one budget: a kernel's whole process tree is held to its limits, its writable
folders are small tmpfs of its own, and each session has a user of its own.

Each test is an attack a student could write, run in a real kernel: warm (forked), cold in the
sandbox, and cold without the sandbox (the Gradescope case) where it matters. A test that needs
a mechanism this machine lacks (root, a cgroup, a tmpfs) is skipped, saying which.
"""

from __future__ import annotations

import json
import os

import pytest

from grader.kernels import cgroup, sandbox
from kernelrun import BASE, CGROUP, MODES, execute, kernels, needs_cgroup, needs_root, started

pytestmark = pytest.mark.kernel
KERNELS = kernels()


#: six processes of 450 MB each, every one under its own address-space limit
HOGS = """
import os, time
for _ in range(6):
    if os.fork() == 0:
        x = b'x' * 450_000_000
        time.sleep(60)
        os._exit(0)
time.sleep(8)
print('survived')
"""

FILL = """
import json, os
def fill(folder):
    # 8 MiB files, each well under the per-file limit, until the folder is full
    written = 0
    for k in range(40):
        try:
            with open(os.path.join(folder, f'fill-{k}'), 'wb') as f:
                f.write(b'x' * 8 * 2**20)
            written += 8
        except OSError as exc:
            return written, exc.errno
    return written, None
print(json.dumps({name: fill(folder) for name, folder in [('work', '.'), ('tmp', '/tmp'), ('shm', '/dev/shm')]
                  if os.access(folder, os.W_OK)}))
"""


@KERNELS
def test_a_kernel_cannot_fill_the_disk(options):
    """Files under the per-file limit, written until something stops them: 320 MiB per folder
    were asked for, and each of the kernel's writable folders holds ``disk_mib`` (48 MiB) at most."""
    if not sandbox.probe(options).sized_folders:
        pytest.skip("no tmpfs can be mounted here")
    session = started(options, FILL)
    try:
        seen = json.loads(execute(session))
    finally:
        session.close()
    assert "work" in seen
    if options.sandbox:  # the sandbox's /tmp and /dev/shm are the kernel's own; without it they are the host's
        assert {"work", "tmp", "shm"} <= set(seen)
        checked = seen
    else:
        checked = {"work": seen["work"]}
    for folder, (written, errno) in checked.items():
        assert written <= options.disk_mib and errno == 28, (folder, written, errno)  # ENOSPC


@needs_root
@needs_cgroup
@KERNELS
def test_processes_that_together_pass_the_memory_limit_are_held_by_a_cgroup(options):
    """Six processes of 450 MB each, each under its own address-space limit: Linux stops them
    together at the kernel's 2 GiB, and the grader ends the whole kernel."""
    session = started(options, HOGS)
    try:
        assert session.log.memory_guard == CGROUP
        with pytest.raises(Exception):  # the kernel dies under the cell
            execute(session)
        assert "survived" not in str(session.nb.cells[0].outputs)
    finally:
        session.close()
    assert session.log.memory_killed


@needs_root
@pytest.mark.parametrize("options", [MODES["cold"], MODES["no-sandbox"]], ids=["cold", "no-sandbox"])
def test_without_a_cgroup_the_watchdog_holds_the_tree(options, monkeypatch):
    def refuse(**_):
        raise cgroup.CgroupUnavailable("refused for this test")

    monkeypatch.setattr(cgroup.KernelGroup, "create", refuse)
    session = started(options, HOGS)
    try:
        assert session.log.memory_guard == "watchdog"
        with pytest.raises(Exception):
            execute(session)
        assert "survived" not in str(session.nb.cells[0].outputs)
    finally:
        session.close()
    assert session.log.memory_killed


@needs_root
@needs_cgroup
def test_a_kernel_cannot_leave_its_cgroup():
    leave = ("import os\n"
             "mine = [l for l in open('/proc/self/cgroup') if ':memory:' in l or l.startswith('0::')]\n"
             "folder = '/sys/fs/cgroup/memory' + mine[0].split(':', 2)[2].strip()\n"
             "parent = os.path.dirname(folder)\n"
             "try:\n"
             "    open(parent + '/cgroup.procs', 'w').write(str(os.getpid()))\n"
             "    print('left')\n"
             "except OSError as exc:\n"
             "    print('stayed', exc.errno)")
    session = started(BASE.with_(warm_kernels=False, sandbox=False), leave)
    try:
        group = session._guard.group
        assert group is not None and os.getpid() not in group.pids()
        printed = execute(session)
        assert printed.startswith("stayed")
        kernel_pids = set(sandbox._pids_of(session.uid))
        assert kernel_pids and kernel_pids <= set(group.pids())
    finally:
        session.close()
    assert not any(f.exists() for f in group.folders), "the kernel's cgroup was left behind"


@needs_root
def test_each_session_has_a_user_of_its_own_that_cannot_read_another_sessions_work():
    """Without the sandbox's private file system (Gradescope's container, a laptop) one student's
    process could once read and rewrite the work folder of the kernels after it: they shared a user."""
    options = BASE.with_(warm_kernels=False, sandbox=False)
    first, second = started(options, "pass"), started(options)
    try:
        assert first.uid != second.uid and {first.uid, second.uid} <= set(sandbox.kernel_uids())
        target = second.workdir / "submission.ipynb"
        first.nb.cells[0].source = (f"import os\ntry:\n    open({str(target)!r}).read(1)\n    print('read')\n"
                                    f"except OSError as exc:\n    print('refused', exc.errno)")
        printed = execute(first)
        assert printed.startswith("refused 13")  # EACCES
    finally:
        first.close()
        second.close()


@needs_root
def test_a_process_burst_is_held_to_the_kernels_process_limit():
    options = BASE.with_(warm_kernels=False, max_processes=24)
    session = started(options, "import subprocess\nkids = []\nfor _ in range(100):\n    try:\n"
                               "        kids.append(subprocess.Popen(['sleep', '30']))\n"
                               "    except OSError:\n        break\nprint(len(kids))")
    try:
        printed = execute(session)
    finally:
        session.close()
    assert int(printed) < 24
