"""No sandbox outlives its grader, however the grader ends.

Real grader processes, each with a warm parent and a kernel that has started a process of its
own, end each way a grader can: the run finishes, an exception leaves it (as a failed test
does), SIGINT, SIGKILL. Others are killed a few milliseconds after they started their warm
parent, while bubblewrap sets the sandbox up: that is where a sandbox used to be left for good,
PID 1 of its namespace, waiting for a bubblewrap process that was gone and deaf to SIGTERM.
Then what is left of each grader is counted: the processes whose command line names its
temporary folder (every process of its sandboxes does: bubblewrap's binds, the warm parent's
argument, a cold kernel's connection file) or that run as one of its kernels' users, its
kernels' cgroups, its session folders and its mounts.

The graders are forked from one process that has imported the grader and probed the machine
once, as a pool's workers are, each with a temporary folder of its own; they run at once.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from grader.kernels import cgroup, sandbox, warm
from grader.layout import ROOT
from grader.options import Options

pytestmark = [pytest.mark.kernel,
              pytest.mark.skipif(warm.available(Options()) is not None,
                                 reason=f"no warm kernels here: {warm.available(Options())}")]

#: How each grader ends, once its kernel runs (``-cold``: a kernel started cold instead of forked),
#: and the milliseconds after starting its warm parent at which the ``starting-`` ones are killed.
ENDINGS = ("finished", "raised", "interrupted", "killed", "killed-cold")
STARTING = ("starting-0", "starting-3", "starting-10", "starting-30")
#: What each ending's grader exits with: 1 for the exception, -2 for SIGINT left uncaught.
EXIT = {"finished": 0, "raised": 1, "interrupted": -signal.SIGINT, "killed": -signal.SIGKILL,
        "killed-cold": -signal.SIGKILL, **{s: -signal.SIGKILL for s in STARTING}}
#: The signal that ends a grader once it says it is ready (SIGUSR1: go on and end by itself).
SIGNAL = {"finished": signal.SIGUSR1, "raised": signal.SIGUSR1, "interrupted": signal.SIGINT,
          "killed": signal.SIGKILL, "killed-cold": signal.SIGKILL}

GRADERS = r'''
import json, os, signal, sys, tempfile, time
from pathlib import Path

import nbformat

from grader.kernels import sandbox, warm
from grader.kernels.session import Session
from grader.options import Options

root, endings = Path(sys.argv[1]), sys.argv[2:]
sandbox.probe(Options())  # once, for every grader forked below
graders = {}
for ending in endings:
    pid = os.fork()
    if pid == 0:
        break
    graders[pid] = ending
else:  # the process they were forked from: say how each ended
    for _ in graders:
        pid, status = os.wait()
        print(json.dumps({"ended": graders[pid], "pid": pid, "exit": os.waitstatus_to_exitcode(status)}), flush=True)
    os._exit(0)

# one grader, with a temporary folder of its own, ending as ``ending`` says
tmp = root / ending
tmp.mkdir()
os.environ["TMPDIR"] = tempfile.tempdir = str(tmp)
options = Options(cell_timeout=20, warm_kernels=not ending.endswith("-cold"))
if ending.startswith("starting-"):
    warm.prepare(options)
    time.sleep(int(ending.split("-")[1]) / 1000)
    os.kill(os.getpid(), signal.SIGKILL)
signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGUSR1})
nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("import subprocess\n"
                                                               "subprocess.Popen(['sleep', '300'])")])
with Session(nb, options) as session:
    session.run_notebook()
    print(json.dumps({"ready": ending, "pid": os.getpid(), "warm": session.warm is not None}), flush=True)
    if ending in ("finished", "raised"):
        signal.sigwait({signal.SIGUSR1})
    else:
        time.sleep(120)  # until interrupted or killed
    if ending == "raised":
        raise RuntimeError("as a failed test would")
'''


@dataclass
class Grader:
    """One grader of the run: its pid, how it exited, and what of it was seen alive and left after."""

    pid: int = 0
    exit: int | None = None
    warm: bool | None = None
    alive: tuple[str, ...] = ()
    left: dict | None = None


@pytest.fixture(scope="module")
def graders() -> dict[str, Grader]:
    """Run every grader, end each, and count what each left behind."""
    root = Path(tempfile.mkdtemp(prefix="jg-"))  # short: a kernel's socket path must fit in 108 bytes
    try:
        yield _run(root)
    finally:
        shutil.rmtree(root, ignore_errors=True)


def _run(root: Path) -> dict[str, Grader]:
    # a process group of their own: whatever happens here, none of them outlives the test
    run = subprocess.Popen([sys.executable, "-c", GRADERS, str(root), *ENDINGS, *STARTING], stdout=subprocess.PIPE,
                           text=True, cwd=ROOT, start_new_session=True)
    seen = {ending: Grader() for ending in (*ENDINGS, *STARTING)}
    try:
        _drive(run, root, seen, deadline=time.monotonic() + 150)
    finally:
        try:
            os.killpg(run.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        run.wait()
    for ending, grader in seen.items():
        grader.left = _wait_until_nothing_is_left(root / ending, grader.pid, seconds=10)
    return seen


def _drive(run: subprocess.Popen, root: Path, seen: dict[str, Grader], deadline: float) -> None:
    """Read what the graders say; end each once it is ready, as its ending says."""
    for line in _lines(run, deadline):
        said = json.loads(line)
        if "ready" in said:
            grader = seen[said["ready"]]
            grader.pid, grader.warm = said["pid"], said["warm"]
            grader.alive = tuple(_left(root / said["ready"], grader.pid)["processes"])
            os.kill(grader.pid, SIGNAL[said["ready"]])
        else:
            seen[said["ended"]].pid, seen[said["ended"]].exit = said["pid"], said["exit"]


def _lines(run: subprocess.Popen, deadline: float):
    """The lines ``run`` writes until it exits; the run fails past ``deadline``."""
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            pytest.fail("the graders did not all end in time")
        if select.select([run.stdout], [], [], left)[0]:
            line = run.stdout.readline()
            if not line:
                return
            yield line


def _wait_until_nothing_is_left(tmp: Path, pid: int, seconds: float) -> dict:
    """What is left of grader ``pid`` (temporary folder ``tmp``), once it is all gone or ``seconds`` have passed."""
    deadline = time.monotonic() + seconds
    while True:
        left = _left(tmp, pid)
        if not any(left.values()) or time.monotonic() > deadline:
            return left
        time.sleep(0.1)


def _left(tmp: Path, pid: int) -> dict:
    """What of grader ``pid`` exists now: processes, cgroups, folders in ``tmp``, mounts."""
    groups = cgroup.hierarchies(cgroup.MOUNTINFO.read_text(), cgroup.OWN_GROUPS.read_text()).values()
    # its sandboxes name folders in ``tmp``; its janitor names ``tmp`` itself, as its last argument
    markers = (f"{tmp}/".encode(), f"{tmp}".encode() + bytes(1))
    return {"processes": _processes(markers, sandbox.kernel_uids(pid)),
            "groups": [str(g) for parent in groups for g in parent.glob(f"jgrade-{pid}-*")],
            "folders": sorted(p.name for p in tmp.iterdir()) if tmp.exists() else [],
            "mounts": [line for line in Path("/proc/self/mountinfo").read_text().splitlines() if f" {tmp}/" in line]}


def _processes(markers: tuple[bytes, ...], users: range = range(0)) -> list[str]:
    """The processes whose command line holds one of ``markers`` or whose user is one of ``users``."""
    found = []
    for name in os.listdir("/proc"):
        try:
            command = Path(f"/proc/{name}/cmdline").read_bytes()
            user = os.stat(f"/proc/{name}").st_uid
        except (OSError, ValueError):
            continue  # not a process, or gone meanwhile
        if name.isdigit() and (any(m in command for m in markers) or user in users):
            words = command.replace(bytes(1), b" ")[:100].decode(errors="replace")
            found.append(f"{name} uid={user}: {words}")
    return found


@pytest.mark.parametrize("ending", ENDINGS)
def test_a_grader_with_a_kernel_running_leaves_nothing_behind_however_it_ends(graders, ending):
    grader = graders[ending]
    assert grader.exit == EXIT[ending], f"the grader did not end as meant: {grader}"
    assert grader.warm is not ending.endswith("-cold"), "the kernel was not started as the test means"
    # while it ran, the count saw its sandbox: tether, bubblewrap, the kernel and the kernel's own process
    assert len(grader.alive) >= 5 and any("sleep 300" in p for p in grader.alive), grader.alive
    assert grader.left == {"processes": [], "groups": [], "folders": [], "mounts": []}


@pytest.mark.parametrize("ending", STARTING)
def test_a_grader_killed_while_its_warm_parent_starts_leaves_nothing_behind(graders, ending):
    grader = graders[ending]
    assert grader.exit == EXIT[ending]
    assert grader.left == {"processes": [], "groups": [], "folders": [], "mounts": []}


def test_a_warm_parent_closed_at_any_step_of_its_start_leaves_nothing_behind():
    """``close`` kills a parent that is still starting (a batch with nothing to grade does): at no
    step of bubblewrap's setup may that leave a process of it. Killed alone, bubblewrap's outer
    process left the sandbox's first one waiting for it in about one of five of these."""
    parents = []
    for delay in [k * 0.00025 for k in range(40)]:  # 0 to 10 ms: bubblewrap's setup, where it happened
        parent = warm.WarmParent(Options())
        time.sleep(delay)
        parent.close()
        parents.append(parent)
    deadline = time.monotonic() + 5
    # the folder is its Python's last argument, and bubblewrap's bind of it ends in the same way
    while (left := [p for parent in parents for p in _processes((str(parent.sessions).encode() + bytes(1),))]) and \
            time.monotonic() < deadline:
        time.sleep(0.1)
    assert left == []


def test_a_warm_parent_started_from_a_thread_that_ends_lives_on():
    """A death signal follows the *thread* that started a process: a warm parent started from a
    thread that then ends (the thread a caller grades in) must not die with it."""
    started = {}

    def grade() -> None:
        started["parent"] = warm.WarmParent(Options())
        time.sleep(0.2)  # the thread goes on a while: whatever arms a death signal has armed it

    thread = threading.Thread(target=grade)
    thread.start()
    thread.join()
    time.sleep(0.3)
    try:
        assert started["parent"].alive()
    finally:
        started["parent"].close()


def test_a_killed_batch_leaves_none_of_its_pool_workers_or_their_sandboxes(tmp_path):
    """``jgrade grade --workers 2`` killed with SIGKILL while both workers grade: its workers (which
    would block on the pool's queue for ever, each holding a warm parent) die with it, and their
    sandboxes with them."""
    import nbformat

    from grader.course import release

    release.main(out=tmp_path / "released")
    nb = nbformat.read(tmp_path / "released" / "01_rigid_motion.ipynb", as_version=4)
    nb.cells.insert(0, nbformat.v4.new_code_cell("import time\ntime.sleep(60)"))
    for who in ("ann", "bob"):
        (tmp_path / "subs" / who).mkdir(parents=True)
        nbformat.write(nb, tmp_path / "subs" / who / "01_rigid_motion.ipynb")
    (tmp_path / "secret.key").write_text("pool-secret-0123456789abcdef\n")
    mark = tmp_path / "tmp"
    mark.mkdir()
    grader = subprocess.Popen([sys.executable, "-m", "grader", "grade", str(tmp_path / "subs"), "--out",
                               str(tmp_path / "out"), "--secret-file", str(tmp_path / "secret.key"), "--workers", "2"],
                              env={**os.environ, "TMPDIR": str(mark)}, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)

    def left() -> list[int]:  # the batch's workers (its own command line) and their sandboxes (its folder)
        found = []
        for entry in os.scandir("/proc"):
            if entry.name.isdigit() and int(entry.name) != grader.pid:
                try:
                    line = Path(entry.path, "cmdline").read_bytes()
                except OSError:
                    continue
                if str(mark).encode() in line or str(tmp_path / "out").encode() in line:
                    found.append(int(entry.name))
        return found

    def busy() -> bool:  # both workers up, each with its warm parent
        workers = [p for p in left() if not _is_sandbox(p, mark)]
        return len(workers) >= 2 and len(list(mark.glob("jgrade-warm-*"))) >= 2

    try:
        deadline = time.time() + 60
        while time.time() < deadline and not busy():
            time.sleep(0.2)
        assert busy(), "the workers and their sandboxes never started"
        time.sleep(1.0)  # their kernels running the notebook
    finally:
        grader.kill()
        grader.wait(10)
    deadline = time.time() + 15
    while time.time() < deadline and left():
        time.sleep(0.2)
    assert left() == []


def _is_sandbox(pid: int, mark: Path) -> bool:
    try:
        return str(mark).encode() in Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return False
