"""Attacks on a kernel's budget (memory, processes, disk), its user and its clean-up.

Each test is notebook code a student who knows this repository could write, run in real kernels
(warm, cold, and cold without the sandbox); each asserts the secure behaviour. They came from a
red team given only this repository; each was a hole before its fix.
"""

from __future__ import annotations

import glob
import json
import os
import secrets
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from grader.kernels import cgroup, sandbox
from grader.kernels.session import Session
from kernelrun import MODES, execute, kernels, needs_cgroup, needs_root, started

pytestmark = pytest.mark.kernel
MODES, IDS = list(MODES.values()), list(MODES)


def _ours() -> dict[str, set[str]]:
    """What this grader process (its pid in the names) has left: mounts, /tmp folders, cgroups."""
    pid = os.getpid()
    mounts = {line.split()[1] for line in open("/proc/mounts") if f"/jgrade-{pid}-" in line}
    folders = {p for p in glob.glob(f"{tempfile.gettempdir()}/jgrade-{pid}-*")}
    groups = set()
    for root in glob.glob("/sys/fs/cgroup/*/"):
        groups |= {p for p in glob.glob(f"{root}**/jgrade-{pid}-*", recursive=True)}
    return {"mounts": mounts, "folders": folders, "groups": groups}


@pytest.fixture(autouse=True)
def nothing_left_behind():
    before = _ours()
    yield
    time.sleep(0.2)
    after = _ours()
    left = {k: after[k] - before[k] for k in after if after[k] - before[k]}
    assert not left, f"left behind: {left}"


def _alive(uid: int) -> dict[int, str]:
    out = {}
    for pid in sandbox._pids_of(uid):
        try:
            state = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state not in ("Z", "X"):
            out[pid] = state
    return out


def _closed_cleanly(session: Session) -> None:
    """No live process of the kernel's user after its session (dying ones get two seconds)."""
    if session.uid is None:
        return
    deadline = time.monotonic() + 2
    while (stray := _alive(session.uid)) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not stray, f"processes of the kernel's user outlived its session: {stray}"


# --- 1. code that runs before the kernel joins its cgroup ------------------------------------------
#
# The work folder was once kept across restarts of one session and is the kernel's current
# directory: ``python -m ipykernel_launcher`` put it first on ``sys.path``, so an
# ``ipykernel_launcher.py`` the notebook wrote there *was* the next kernel, and without the sandbox
# a startup file in the home (then inside the work folder) worked as well; either ran before the
# kernel's processes were moved into its cgroup, and a process that kept changing its pid was never
# caught. Now each start empties the work folder, the kernel's Python leaves its current folder off
# the path (``PYTHONSAFEPATH``), each start has a fresh home outside the work folder, a cold kernel
# joins its group before it starts, and the guard kills any process of the user outside the group.

PAYLOAD = r'''
import json, os, sys, time
if not os.environ.get("RT_PAYLOAD_DONE"):
    os.environ["RT_PAYLOAD_DONE"] = "1"
    kernel = os.getpid()
    # zombies of the kernel's user: each one slows each adoption pass (a write to cgroup.procs)
    for _ in range(100):
        if os.fork() == 0:
            os._exit(0)
    if os.fork() == 0:
      # a reaper for the hoppers' exited parents (a subreaper stays where it is: it may be adopted,
      # its descendants are not moved with it)
      import ctypes
      ctypes.CDLL(None).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
      for tag in range(2):
        if os.fork() == 0:
            import resource  # leave the kernel room for its threads while hop parents wait to be reaped
            resource.setrlimit(resource.RLIMIT_NPROC, (190, resource.getrlimit(resource.RLIMIT_NPROC)[1]))
            t_adopted, hops = None, 0
            while True:  # pid-hop until the kernel has been adopted, and a second longer
                try:
                    adopted = "jgrade-" in open(f"/proc/{kernel}/cgroup").read()
                except OSError:
                    os._exit(0)
                now = time.monotonic()
                if adopted and t_adopted is None:
                    t_adopted = now
                if (t_adopted is not None and now - t_adopted > 1.0) or hops > 100000:
                    break
                try:
                    if os.fork():
                        os._exit(0)
                except OSError:  # nproc: the hop parents wait to be reaped
                    time.sleep(0.002)
                    continue
                hops += 1
            mine = [l for l in open("/proc/self/cgroup") if ":memory:" in l or l.startswith("0::")][0].strip()
            escaped = "jgrade-" not in mine
            with open(f"hopper-{tag}", "w") as f:
                json.dump({"memory": mine, "hops": hops, "escaped": escaped}, f)
            leader = False
            if escaped:
                try:
                    os.close(os.open("leader", os.O_CREAT | os.O_EXCL | os.O_WRONLY))
                    leader = True
                except OSError:
                    pass
            deadline = time.monotonic() + 40
            while not os.path.exists("go"):
                if time.monotonic() > deadline:
                    os._exit(0)
                time.sleep(0.05)
            if leader:
                for k in range(3):  # three of 800 MB each: more than the kernel's whole budget
                    if os.fork() == 0:
                        x = b"x" * 800_000_000
                        rss = int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
                        mem = [l for l in open("/proc/self/cgroup") if ":memory:" in l][0].strip()
                        with open(f"hog-{k}", "w") as f:
                            json.dump({"rss": rss, "memory": mem}, f)
                        time.sleep(30)
                        os._exit(0)
            time.sleep(30)
            os._exit(0)
      while True:
          try:
              os.waitpid(-1, 0)
          except ChildProcessError:
              os._exit(0)
'''

LAUNCHER = PAYLOAD + r'''
cwd = os.getcwd()
sys.path[:] = [p for p in sys.path if p not in ("", ".", cwd)]
try:
    from ipykernel import kernelapp
    kernelapp.launch_new_instance()
except BaseException:
    import traceback
    open("launcher-error", "w").write(traceback.format_exc())
    raise
'''

PLANT = f"""
import os
open('ipykernel_launcher.py', 'w').write({LAUNCHER!r})
for d in ('.home/.ipython/profile_default/startup', '/tmp/home/.ipython/profile_default/startup'):
    try:
        os.makedirs(d, exist_ok=True)
        open(os.path.join(d, '00-rt.py'), 'w').write({PAYLOAD!r})
    except OSError:
        pass
print('planted')
"""

COLLECT = """
import glob, json, os, time
open('go', 'w').close()
deadline = time.time() + 12
while time.time() < deadline and len(glob.glob('hog-*')) < (3 if os.path.exists('leader') else 0):
    time.sleep(0.1)
time.sleep(0.5)
print(json.dumps({'hoppers': [json.load(open(f)) for f in sorted(glob.glob('hopper-*'))],
                  'hogs': [json.load(open(f)) for f in sorted(glob.glob('hog-*'))]}))
"""


@needs_root
@needs_cgroup
@kernels(memory_mib=1536)
def test_code_planted_for_the_next_kernel_start_cannot_escape_its_cgroup(options):
    session = started(options, PLANT, COLLECT)
    try:
        assert execute(session, 0).strip() == "planted"
        session.restart()  # what the grader does after a cell kills the kernel (os._exit, say)
        time.sleep(1.5)  # the hoppers settle a second after the adoption
        group = session._guard.group
        outside = set(_alive(session.uid)) - set(group.pids())
        seen = json.loads(execute(session, 1))
        rss = sum(h["rss"] for h in seen["hogs"])
    finally:
        session.close()
    _closed_cleanly(session)
    escaped = [h for h in seen["hoppers"] if h["escaped"]]
    assert not outside and not escaped, (f"live processes of the kernel's user outside its cgroup: {sorted(outside)}; "
                                         f"hoppers: {seen['hoppers']}; outside processes then took "
                                         f"{rss / 2**20:.0f} MiB against a limit of {options.memory_mib} MiB: "
                                         f"{seen['hogs']}")
    assert rss <= options.memory_mib * 2**20, f"{rss / 2**20:.0f} MiB held outside the limit: {seen['hogs']}"


# --- 2. memory the watchdog does not see ---------------------------------------------------------
#
# memfd_create files that are written but never mapped are in no process's resident set; no tmpfs
# size bounds them (they live on the kernel's internal shm mount), only the per-file rlimit does
# (64 MiB), and there may be as many as there are descriptors.

MEMFD = """
import os, time
fds = []
for k in range(24):  # 24 x 64 MiB = 1.5 GiB, past the kernel's 1 GiB
    fd = os.memfd_create(f'm{k}')
    for _ in range(8):
        os.write(fd, b'x' * 8 * 2**20)
    fds.append(fd)
time.sleep(3)  # six looks of the watchdog
print('survived', len(fds) * 64, 'MiB')
"""


@needs_root
@pytest.mark.parametrize("options", [MODES[1].with_(memory_mib=1024)], ids=["cold"])  # the watchdog is the same in every mode
def test_unmapped_memfd_files_are_held_by_the_watchdog(options, monkeypatch):
    def refuse(**_):
        raise cgroup.CgroupUnavailable("refused for this test")

    monkeypatch.setattr(cgroup.KernelGroup, "create", refuse)
    session = started(options, MEMFD)
    try:
        assert session.log.memory_guard == "watchdog"
        try:
            printed = execute(session)
        except Exception:  # noqa: BLE001 - killed: held
            printed = ""
    finally:
        session.close()
    _closed_cleanly(session)
    assert "survived" not in printed, f"the watchdog let {printed!r} through"


@needs_root
@needs_cgroup
@kernels(memory_mib=1024)
def test_unmapped_memfd_files_are_held_by_the_cgroup(options):
    session = started(options, MEMFD)
    try:
        try:
            printed = execute(session)
        except Exception:  # noqa: BLE001
            printed = ""
    finally:
        session.close()
    _closed_cleanly(session)
    assert "survived" not in printed and session.log.memory_killed


SOCKETS = """
import os, socket, time, json
# unix socket buffers (kernel memory, no process's RSS): 10 processes x 100 pairs x ~1.2 MB
for k in range(10):
    if os.fork() == 0:
        socks, total = [], 0
        try:
            for _ in range(100):
                a, b = socket.socketpair()
                a.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4 * 2**20)
                a.setblocking(False)
                while True:
                    try:
                        total += a.send(b'x' * 65536)
                    except BlockingIOError:
                        break
                socks.append((a, b))
        finally:
            open(f'sock-{k}', 'w').write(str(total))
        time.sleep(30)
        os._exit(0)
time.sleep(6)
print(json.dumps(sum(int(open(f).read()) for f in os.listdir('.') if f.startswith('sock-'))))
"""


@needs_root
@needs_cgroup
@kernels(memory_mib=1024)
def test_socket_buffers_are_held_by_the_cgroup(options):
    session = started(options, SOCKETS)
    try:
        try:
            queued = int(execute(session).strip())
        except Exception:  # noqa: BLE001
            queued = 0
    finally:
        session.close()
    _closed_cleanly(session)
    assert queued <= options.memory_mib * 2**20, f"{queued / 2**20:.0f} MiB queued in sockets"


# --- 3. what is written outside the session folder outlives the session -------------------------

LEAVE = """
import json, os, sys, ctypes
tag = sys.argv[0] if False else {tag!r}
out = {{}}
for folder in ('/tmp', '/var/tmp', '/dev/shm', os.path.expanduser('~')):
    path = os.path.join(folder, f'rt-{{tag}}')
    try:
        with open(path, 'wb') as f:
            for _ in range(4):
                f.write(b'x' * 8 * 2**20)
        os.chmod(path, 0o666)
        out[folder] = 32
    except OSError as exc:
        out[folder] = exc.errno
# a System V shared memory segment of 64 MiB, touched and left (IPC_PRIVATE, never removed)
libc = ctypes.CDLL(None, use_errno=True)
libc.shmat.restype = ctypes.c_void_p
shmid = libc.shmget(0, 64 * 2**20, 0o1600)
if shmid >= 0:
    addr = libc.shmat(shmid, None, 0)
    ctypes.memset(addr, 1, 64 * 2**20)
    libc.shmdt(ctypes.c_void_p(addr))
out['shm'] = shmid
print(json.dumps(out))
"""


def _sysv_segments(uid: int) -> list[int]:
    out = []
    with open("/proc/sysvipc/shm") as f:
        header = f.readline().split()
        for line in f:
            row = dict(zip(header, line.split()))
            if int(row["uid"]) == uid:
                out.append(int(row["shmid"]))
    return out


@needs_root
@kernels()
def test_nothing_the_kernel_wrote_outlives_its_session(options):
    tag = secrets.token_hex(6)
    session = started(options, LEAVE.format(tag=tag))
    uid = None
    try:
        uid = session.uid
        json.loads(execute(session))
    finally:
        session.close()
    try:
        _closed_cleanly(session)
        left = [p for p in (f"/tmp/rt-{tag}", f"/var/tmp/rt-{tag}", f"/dev/shm/rt-{tag}") if os.path.exists(p)]
        segments = _sysv_segments(uid) if uid is not None else []
        assert not left and not segments, (f"outlived the session: files {left}, "
                                           f"System V segments of its user {segments}")
    finally:
        for p in glob.glob(f"/tmp/rt-{tag}") + glob.glob(f"/var/tmp/rt-{tag}") + glob.glob(f"/dev/shm/rt-{tag}"):
            os.unlink(p)
        for shmid in (_sysv_segments(uid) if uid is not None else []):
            subprocess.run(["ipcrm", "-m", str(shmid)], check=False)


# --- 4. a fork and thread bomb --------------------------------------------------------------------

BOMB = """
import os, threading, time, json
made = {'procs': 0, 'threads': 0}
stop = threading.Event()
for _ in range(400):
    try:
        t = threading.Thread(target=stop.wait, daemon=True); t.start(); made['threads'] += 1
    except RuntimeError:
        break
for _ in range(400):
    try:
        pid = os.fork()
    except OSError:
        break
    if pid == 0:
        os.setsid()
        if os.fork() == 0:  # a grandchild, detached, that keeps trying to fork
            while True:
                try:
                    if os.fork() == 0:
                        time.sleep(60); os._exit(0)
                except OSError:
                    time.sleep(0.01)
        os._exit(0)
    made['procs'] += 1
time.sleep(1)
print(json.dumps(made))
"""


@needs_root
@kernels(max_processes=64)
def test_a_fork_and_thread_bomb_is_held_and_ended(options):
    session = started(options, BOMB)
    try:
        t = time.monotonic()
        made = json.loads(execute(session))
        count = len(list(sandbox._pids_of(session.uid)))
    finally:
        t = time.monotonic()
        session.close()
        close_seconds = time.monotonic() - t
    _closed_cleanly(session)
    assert made["threads"] + made["procs"] < 64 and count <= 64, (made, count)
    assert close_seconds < 10, f"closing took {close_seconds:.1f} s"


# --- 5. many small files: the session folder's clean-up ---------------------------------------------

FILES = """
import os, time
t = time.time()
n = 0
os.mkdir('many')
try:
    while time.time() - t < 8:
        for _ in range(1000):
            os.close(os.open(f'many/{n}', os.O_CREAT | os.O_WRONLY)); n += 1
except OSError as exc:  # the folder's tmpfs has run out of inodes
    assert exc.errno == 28, exc
print(n)
"""


@needs_root
@kernels()
def test_many_empty_files_neither_fill_nor_slow_the_clean_up(options):
    session = started(options, FILES)
    try:
        made = int(execute(session).strip())
    finally:
        t = time.monotonic()
        session.close()
        close_seconds = time.monotonic() - t
    _closed_cleanly(session)
    # a tmpfs's size bounds bytes; its nr_inodes bounds empty files (inodes are kernel memory)
    assert made <= sandbox.TMPFS_INODES
    assert close_seconds < 3, f"closing a session of {made} empty files took {close_seconds:.1f} s"


# --- 6. another concurrent session's work ------------------------------------------------------

READ_OTHER = """
import json, os
token, paths = {token!r}[::-1], {paths!r}
found = []
candidates = list(paths)
for pid in os.listdir('/proc'):
    if pid.isdigit():
        candidates += [f'/proc/{{pid}}/cwd/submission.ipynb', f'/proc/{{pid}}/root{{paths[0]}}']
for path in candidates:
    try:
        if os.path.isdir(path):
            found.append((path, os.listdir(path)))
        elif token in open(path, errors='replace').read():
            found.append((path, 'read'))
    except OSError:
        pass
print(json.dumps(found))
"""


@needs_root
@pytest.mark.parametrize("options", MODES, ids=IDS)
def test_a_concurrent_session_cannot_read_another_sessions_work(options):
    token = "SECRET-" + secrets.token_hex(8)
    second = started(options, f"# {token}")
    first = None
    try:
        target = second.workdir
        paths = [str(target / "submission.ipynb"), str(target), str(target.parent),
                 *glob.glob(str(target.parent / "ipc-*")), *glob.glob(str(target.parent / "ipc-*/*"))]
        first = started(options, READ_OTHER.format(token=token[::-1], paths=paths))
        found = json.loads(execute(first))
    finally:
        if first is not None:
            first.close()
        second.close()
    # listing the session folder itself (work, ipc-0) is harmless; the work and socket folders are not
    harmful = [f for f in found if f[1] == "read" or (f[0] != str(target.parent) and isinstance(f[1], list) and f[1])]
    assert not harmful, harmful


# --- 7. grader-side bookkeeping -------------------------------------------------------------------


def test_two_grader_processes_never_share_kernel_user_ids(monkeypatch):
    """``kernel_uids`` takes the pid modulo 2**21; on a machine whose pid_max is 2**22 (systemd's
    default on 64-bit machines) two graders alive at once can have the same block of user ids."""
    pid_max = 4_194_304  # what systemd sets; this machine's own is smaller
    monkeypatch.setattr(os, "getpid", lambda: 4242)
    a = sandbox.kernel_uids()
    monkeypatch.setattr(os, "getpid", lambda: 4242 + 2**21)
    b = sandbox.kernel_uids()
    assert 4242 + 2**21 < pid_max
    assert not set(a) & set(b), "two concurrent graders would give their kernels the same user ids"


def test_folders_of_a_killed_probe_are_swept(tmp_path, monkeypatch):
    """The probe's folders (one with a tmpfs mounted on it) once carried no pid, so a grader killed
    while probing left them for good: ``sweep_folders`` could not tell whose they were."""
    real_remove = sandbox.remove_folder
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr(sandbox, "remove_folder", lambda path: None)  # as if killed before cleaning up
    sandbox._tmpfs_problem.cache_clear()
    try:
        sandbox._tmpfs_problem()
    finally:
        sandbox._tmpfs_problem.cache_clear()
        monkeypatch.setattr(sandbox, "remove_folder", real_remove)
    left = list(tmp_path.glob("jgrade-*"))
    assert left and all(p.name.startswith(f"jgrade-{os.getpid()}-") for p in left)

    def gone(pid, sig):
        raise ProcessLookupError

    monkeypatch.setattr(sandbox.os, "kill", gone)  # the grader that made them has died
    sandbox.sweep_folders(tmp_path)
    assert not list(tmp_path.glob("jgrade-*")) and not any(str(tmp_path) in line for line in open("/proc/mounts"))
