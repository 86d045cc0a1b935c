"""What a killed grader process leaves behind, removed as soon as it is gone.

A grader that ends in order stops its kernels and removes their cgroups and session folders
itself, and every process of a sandbox dies with its grader however that ends (``sandbox.tether``).
A grader that is killed (SIGKILL, the OOM killer) removes nothing: its kernels' cgroup folders,
its tmpfs session folders and, where there is no sandbox, its kernels' users' processes would be
left until the next grader swept them. So each grader process has a *janitor*: a small Python,
in a session of its own, that waits for that process to exit (a pidfd, readable once it has)
and then ends what is left of its kernels and removes their groups and folders. A grader that
ended in order leaves it nothing to do; it exits either way.

The janitor holds nothing of the grader's (no descriptor, no data) and is started once per
process, forked pool workers included, before the first folder or group is made.
"""

from __future__ import annotations

import os
import select
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

#: What the janitor's Python runs: the project's root on its path, then :func:`main`.
BOOT = "import sys; sys.path.insert(0, sys.argv[1]); from grader.kernels.janitor import main; main(sys.argv[2:])"
_janitors: dict[int, subprocess.Popen | None] = {}  # by the process id of the grader it serves
_lock = threading.Lock()


def start() -> None:
    """Start this process's janitor, unless it has one already (a forked child gets its own)."""
    with _lock:
        me = os.getpid()
        if me in _janitors:
            return
        root = Path(__file__).resolve().parent.parent.parent
        try:
            _janitors[me] = subprocess.Popen(
                [sys.executable, "-I", "-c", BOOT, str(root), str(me), tempfile.gettempdir()],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd="/",
                start_new_session=True)  # a terminal's Ctrl-C is the grader's to handle, not its janitor's
        except OSError:
            _janitors[me] = None  # no janitor: the next grader sweeps instead


def main(argv: list[str]) -> None:
    """The janitor's life: ``argv`` is the grader's pid and its temporary folder."""
    grader, tmp = int(argv[0]), Path(argv[1])
    wait_for_exit(grader)
    clean_after(grader, tmp)


def wait_for_exit(pid: int) -> None:
    """Return once process ``pid``, this process's parent, has exited."""
    try:
        handle = os.pidfd_open(pid)
    except (AttributeError, OSError):  # no pidfd (Linux before 5.3): look at the parent now and then
        handle = None
    if os.getppid() != pid:
        return  # gone already (what the pidfd names, if anything, is another process)
    if handle is None:
        while os.getppid() == pid:
            time.sleep(0.2)
        return
    select.select([handle], [], [])
    os.close(handle)


def clean_after(pid: int, tmp: Path) -> None:
    """End what grader process ``pid``, which has exited, left running, and remove its groups and folders.

    Its kernels' users' processes (where there was no sandbox to end them) are killed, then what
    is left in its kernels' cgroups, whose folders are removed, and its session folders in
    ``tmp`` are unmounted and removed."""
    from grader.kernels import cgroup, sandbox

    users = sandbox.kernel_uids(pid)
    for _ in range(3):  # a few passes catch what forked meanwhile
        left = [p for p in _pids() if _owner(p) in users]
        if not left:
            break
        cgroup.sigkill(left)
    cgroup.remove_groups_of(pid)
    sandbox.remove_folders_of(pid, tmp)


def _pids() -> list[int]:
    try:
        return [int(name) for name in os.listdir("/proc") if name.isdigit()]
    except OSError:
        return []


def _owner(pid: int) -> int:
    """The user id of process ``pid`` (``-1`` once it is gone)."""
    try:
        return os.stat(f"/proc/{pid}").st_uid
    except OSError:
        return -1
