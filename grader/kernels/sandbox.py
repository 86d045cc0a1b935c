"""Isolation of a student's kernel: what can be enforced on this machine, and the command that does it.

The mechanisms, all from Debian's own packages:

* **bubblewrap** (``bwrap``): a private mount namespace holding only what a kernel needs — the
  system's ``/usr``, the kernel's Python and its packages (read-only), an empty ``/tmp`` and
  home, the submission's work folder and the kernel's socket folder. The reference, the
  grader, the exercises, the secret, the gradebook and other submissions are not there to be
  read. It also gives a private network namespace (no network at all), a private PID namespace
  (every process the kernel starts dies with it), and ``--die-with-parent``.
* **a tether** (``tether()``: util-linux's ``setpriv`` and ``unshare``): bubblewrap runs as PID 1
  of a PID namespace of its own that dies with the grader, so no sandbox outlives its grader,
  whenever and however that ends.
* **an unprivileged user**: when the grader runs as root, the kernel runs under ``setpriv`` as a
  user id of its own with no capabilities and no supplementary groups.
* **rlimits** (``prlimit``): address space, processes, file size, open files and CPU time.
* **a kernel environment without this project**: ``.venv-kernel`` holds numpy, sympy,
  matplotlib and ipykernel only (``make kernel-env``).

``probe()`` says which are in force; the grader prints it and stores it with each result.
Where one is missing the grader says so loudly and keeps the rest.
"""

from __future__ import annotations

import functools
import itertools
import os
import signal
import shutil
import subprocess
import sys
import threading
from dataclasses import dataclass, replace
from pathlib import Path

from grader.kernels import cgroup, janitor
from grader.options import Options

from grader.layout import KERNEL_VENV, ROOT
#: Kernels' user ids start here, above the 16-bit range where Debian keeps its system, regular
#: and systemd dynamic users (61184–65519), so a kernel never shares a user id with anything
#: else on the machine; each grader process has a block of ``UIDS_PER_PROCESS`` (see ``new_kernel_uid``).
UID_BASE = 2_000_000
UIDS_PER_PROCESS = 256
_uid_counter = itertools.count()
#: Files and folders a kernel's tmpfs may hold: enough for any notebook, and few enough that
#: removing a full one takes a moment (a tmpfs's size bounds bytes, not inodes)
TMPFS_INODES = 65536
#: What every kernel (cold or forked warm) is started with, after its connection file. Input
#: history stays in memory (``In``, ``Out``, ``_ih`` and ``%history`` work as usual) instead of
#: a thread writing a database after every cell, and ipykernel's 0.5 ms sleep after each cell
#: is dropped: it gives a cell's last output time to leave before the reply, and the grader
#: waits for the kernel's idle message on IOPub anyway, which comes after every output.
KERNEL_ARGUMENTS = ("--HistoryManager.enabled=False", "--IPythonKernel._execute_sleep=0")


@dataclass(frozen=True)
class Isolation:
    """Which guarantees are in force for a kernel, and what is missing."""

    filesystem: bool
    network: bool
    processes: bool
    unprivileged_user: bool
    rlimits: bool
    clean_environment: bool
    missing: tuple[str, ...]
    #: a cgroup holds the memory and processes of a kernel's whole tree (else a watchdog samples them)
    tree_cgroup: bool = False
    #: the kernel's writable folders are tmpfs mounts of at most ``Options.disk_mib`` each
    sized_folders: bool = False

    def summary(self) -> dict:
        return {"filesystem": self.filesystem, "network": self.network, "processes": self.processes,
                "unprivileged_user": self.unprivileged_user, "rlimits": self.rlimits,
                "clean_environment": self.clean_environment, "tree_cgroup": self.tree_cgroup,
                "sized_folders": self.sized_folders}

    def describe(self) -> str:
        on = [k.replace("_", " ") for k, v in self.summary().items() if v]
        text = "kernel isolation: " + (", ".join(on) if on else "none")
        for m in self.missing:
            text += f"\n  WARNING: {m}"
        return text


def kernel_python(options: Options) -> str:
    if options.kernel_python:
        return str(options.kernel_python)
    candidate = KERNEL_VENV / "bin" / "python"
    return str(candidate) if candidate.exists() else sys.executable


@functools.lru_cache(maxsize=8)
def _bwrap_works(bwrap: str) -> bool:
    try:
        r = subprocess.run([*tether(), bwrap, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc",
                            "--unshare-net", "--unshare-pid", "--die-with-parent", "true"],
                           capture_output=True, timeout=20)
        return r.returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


#: The command that ties a sandbox to the grader: ``setpriv`` gives it a death signal (SIGKILL
#: when the grader's thread that started it ends) before anything else runs, and ``unshare``
#: makes bubblewrap the first process of a PID namespace of its own, killed by that signal too.
TETHER = ("setpriv", "--pdeathsig", "KILL", "--", "unshare", "--pid", "--fork", "--kill-child=SIGKILL",
          "--mount-proc", "--propagation", "slave", "--")


@functools.lru_cache(maxsize=1)
def tether() -> tuple[str, ...]:
    """What every sandbox's command starts with, so that none outlives its grader; ``()`` where
    it cannot be had (not root, or util-linux's ``setpriv`` and ``unshare`` cannot do it here).

    bubblewrap's ``--die-with-parent`` alone leaves a gap: its outer process arms its death signal
    only after it has made the sandbox's first process, and that process waits for the outer one
    before it arms its own. Killed in between (a grader that ends, or closes a warm parent, just
    after starting it), the outer process leaves the sandbox's first process waiting forever, as
    PID 1 of its namespace, where no signal but SIGKILL reaches it. Inside the tether's PID
    namespace bubblewrap is PID 1: when it dies, or the tether is killed, or the grader (the
    ``setpriv`` death signal, which fires with the thread that started it), Linux kills every
    process of the namespace, the sandbox's and those it forked, at whatever step they are.
    ``unshare`` blocks SIGINT and SIGTERM while it waits, so an interrupt sent to a kernel's
    process group reaches the kernel and stops nothing else.
    """
    if os.geteuid() != 0 or not (shutil.which("setpriv") and shutil.which("unshare")):
        return ()
    try:
        r = subprocess.run([*TETHER, "true"], capture_output=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired):
        return ()
    return TETHER if r.returncode == 0 else ()


def probe(options: Options) -> Isolation:
    """What is in force for kernels started with ``options``, checked by starting a Python that way
    (once per process; a probe begun by :func:`probe_early` is waited for)."""
    janitor.start()  # before this process makes anything a kill would leave (forked workers too)
    key = _probe_key(options)
    early = _early.pop(key, None)
    if early is not None:
        early.join()
    return _probe(*key)


def probe_early(options: Options) -> None:
    """Begin :func:`probe` for ``options`` in a thread, so that its test start of a kernel's Python
    (most of a second, spent waiting for a child) overlaps what this process does next, such as
    importing the grader. Call it before the process forks or starts threads of its own."""
    key = _probe_key(options)
    if key not in _early:
        # not a daemon: a grader that ends early still waits for it, and so removes its test folders
        _early[key] = threading.Thread(target=_probe, args=key, name="jgrade-probe")
        _early[key].start()


_early: dict[tuple, threading.Thread] = {}


def _probe_key(options: Options) -> tuple:
    return (options.sandbox, str(options.kernel_python or ""), options.memory_mib, options.max_processes,
            options.max_file_mib, options.cpu_seconds, options.disk_mib)


@functools.lru_cache(maxsize=16)
def _probe(use_sandbox: bool, python: str, memory_mib: int, max_processes: int, max_file_mib: int,
           cpu_seconds: int, disk_mib: int) -> Isolation:
    janitor.start()  # the probe makes folders and a cgroup (this may run in probe_early's thread)
    options = Options(sandbox=use_sandbox, kernel_python=Path(python) if python else None, memory_mib=memory_mib,
                      max_processes=max_processes, max_file_mib=max_file_mib, cpu_seconds=cpu_seconds,
                      disk_mib=disk_mib)
    isolation = _mechanisms(options)
    problem = _self_test(options, isolation)
    if problem is None:
        return isolation
    # fall back one mechanism at a time, saying why: first without bubblewrap, then as root too
    missing = list(isolation.missing)
    if isolation.filesystem:
        missing.append(f"a sandboxed kernel would not start here ({problem}); kernels run without the sandbox: "
                       "they can read this machine's world-readable files and use the network")
        isolation = replace(isolation, filesystem=False, network=False, processes=False, missing=tuple(missing))
        problem = _self_test(options, isolation)
        if problem is None:
            return isolation
    if isolation.unprivileged_user:
        missing.append(f"a kernel could not start as an unprivileged user here ({problem}); kernels run as root")
        isolation = replace(isolation, unprivileged_user=False, tree_cgroup=False, missing=tuple(missing))
    return isolation


def _self_test(options: Options, isolation: Isolation) -> str | None:
    """Start the kernel's Python exactly as a kernel would be started; ``None`` when it works."""
    import tempfile

    work = Path(tempfile.mkdtemp(prefix=f"jgrade-{os.getpid()}-probe-"))
    ipc = Path(tempfile.mkdtemp(prefix=f"jgrade-{os.getpid()}-probe-ipc-"))
    try:
        uid = new_kernel_uid() if isolation.unprivileged_user else None
        if uid is not None:
            for d in (work, ipc):
                os.chown(d, uid, uid)
        cmd = command(options, isolation, uid=uid, workdir=work, ipcdir=ipc, connection_file=ipc / "c.json",
                      program=("-c", "import numpy, sympy, matplotlib, ipykernel, zmq; open('ok', 'w').write('ok')"))
        env = kernel_env() if isolation.filesystem else {**os.environ, "HOME": str(work)}
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=work, env=env)
        if r.returncode != 0 or not (work / "ok").exists():
            return (r.stderr.strip().splitlines() or [f"exit status {r.returncode}"])[-1][:200]
        return None
    except (OSError, subprocess.TimeoutExpired) as exc:
        return str(exc)[:200]
    finally:
        shutil.rmtree(work, ignore_errors=True)
        shutil.rmtree(ipc, ignore_errors=True)


def _mechanisms(options: Options) -> Isolation:
    missing = []
    bwrap = shutil.which("bwrap")
    sandbox = bool(options.sandbox and bwrap and _bwrap_works(bwrap))
    is_root = os.geteuid() == 0
    setpriv = shutil.which("setpriv")
    user = bool(is_root and setpriv)  # with or without bubblewrap: root's own files stay root's
    exposed = ("the kernel can read this machine's world-readable files (the reference among them) and use the "
               "network" if user else "the kernel can read this machine's files, the reference and the secret "
               "among them, and use the network")
    if options.sandbox and not sandbox:
        missing.append(f"bubblewrap is not available (install Debian's 'bubblewrap'): {exposed}")
    elif not options.sandbox:
        missing.append(f"the sandbox is turned off (--no-sandbox): {exposed}")
    if is_root and not user:
        missing.append("the kernel runs as root (util-linux's setpriv is not available to drop privileges with)")
    if sandbox and is_root and not tether():
        missing.append("a sandbox cannot be tied to its grader here (util-linux's setpriv and unshare cannot give it "
                       "a PID namespace of its own): one whose grader ends while bubblewrap sets it up can be left "
                       "running, and kernels start cold")
    prlimit = shutil.which("prlimit")
    if not prlimit:
        missing.append("prlimit is not available: no limits on memory, processes, file size or CPU time")
    clean = kernel_python(options) != sys.executable
    if not clean:
        missing.append("the kernel uses the grader's own Python environment (run `make kernel-env`): "
                       "without the sandbox it can import the reference")
    tree = False
    if user:
        mechanism, why = cgroup.probe()
        tree = mechanism is not None
        if not tree:
            missing.append(f"no cgroup can be made here ({why}): a watchdog holds a kernel's process tree to its "
                           "memory limit by sampling its resident memory every 0.5 s (a fast allocation can pass the "
                           "limit for a moment, and tmpfs files are not counted); its process count is held by the "
                           "nproc rlimit of its own user")
    else:
        missing.append("the grader does not run as root: a kernel's limits hold for each of its processes alone, "
                       "not for its process tree together")
    why_not_sized = _tmpfs_problem()
    if why_not_sized is not None:
        missing.append(f"no tmpfs can be mounted here ({why_not_sized}): a kernel's work folder is on this machine's "
                       "disk, bounded for each file it writes (max_file_mib) but not in total")
    return Isolation(filesystem=sandbox, network=sandbox, processes=sandbox, unprivileged_user=user,
                     rlimits=bool(prlimit), clean_environment=clean, missing=tuple(missing), tree_cgroup=tree,
                     sized_folders=why_not_sized is None)


def command(options: Options, isolation: Isolation, *, uid: int | None, workdir: Path, ipcdir: Path,
            connection_file: Path, program: tuple[str, ...] | None = None) -> list[str]:
    """The full command that starts one kernel, with every mechanism that is in force.

    ``uid`` is the kernel's own user (``new_kernel_uid``), required when the isolation has an
    unprivileged user. ``program`` replaces what the kernel's Python runs (``-m ipykernel_launcher ...``); the
    self-test runs its own check that way, under exactly the same mechanisms."""
    python = kernel_python(options)
    cmd: list[str] = []
    if isolation.filesystem:
        cmd += _bwrap_args(python, workdir=workdir, ipcdir=ipcdir, tmp_bytes=int(options.disk_mib) * 2**20)
    if isolation.rlimits:
        cmd += ["prlimit", *(f"--{name}={value}" for name, value in rlimits(options).items()), "--"]
    if isolation.unprivileged_user:
        if uid is None:
            raise ValueError("a kernel with an unprivileged user needs its user id")
        cmd += ["setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "--inh-caps=-all",
                "--bounding-set=-all", "--no-new-privs", "--"]
    if program is None:
        program = ("-m", "ipykernel_launcher", "-f", str(connection_file), *KERNEL_ARGUMENTS)
    cmd += [python, *program]
    return cmd


def rlimits(options: Options) -> dict[str, int]:
    """A kernel's rlimits, by ``prlimit``'s names: address space, processes of its user, written
    file size (bytes), open files, CPU seconds, core dumps.

    Examples
    --------
    >>> rlimits(Options(memory_mib=1024))["as"]
    1073741824
    """
    return {"as": int(options.memory_mib) * 2**20, "nproc": int(options.max_processes),
            "fsize": int(options.max_file_mib) * 2**20, "nofile": 256, "cpu": int(options.cpu_seconds), "core": 0}


def new_kernel_uid() -> int:
    """A user id no other kernel of this machine has now: one per kernel session (a submission's
    notebook), so what one student's kernel leaves behind cannot touch the next one's files.

    Each grader process draws from a block of its own (``UIDS_PER_PROCESS`` ids for each process
    id: Linux's process ids stay below 2**22, so no two live graders share a block); a block's
    ids come round again only after that many sessions, long after the kernel that had one was
    ended with all its processes."""
    return kernel_uids().start + next(_uid_counter) % UIDS_PER_PROCESS


def kernel_uids(pid: int | None = None) -> range:
    """The user ids this grader process (or grader process ``pid``) gives its kernels."""
    pid = os.getpid() if pid is None else pid
    first = UID_BASE + pid * UIDS_PER_PROCESS  # at most 2e6 + 2**22 * 256, about 1.08e9
    return range(first, first + UIDS_PER_PROCESS)


def end_user_processes(uid: int) -> None:
    """Kill every process of ``uid``, the kernel's user, once its kernel is stopped.

    Without bubblewrap's PID namespace a student's double-forked daemon would outlive its kernel
    and could read or rewrite the next kernel's work folder (the next kernels of this worker share
    the user). A child of the grader becomes that user and signals every process it may signal
    (``kill(-1)``): the kernel's user can signal only its own processes, and the kernel checks
    them all at once, so a process that forks meanwhile cannot slip through.
    """
    if os.geteuid() != 0 or uid == 0:
        return
    pid = os.fork()
    if pid == 0:
        try:
            os.setgroups([])
            os.setresgid(uid, uid, uid)
            os.setresuid(uid, uid, uid)
            os.kill(-1, signal.SIGKILL)
        except BaseException:  # noqa: BLE001 - nothing to report from here
            pass
        os._exit(0)
    os.waitpid(pid, 0)


def _pids_of(uid: int):
    """The processes of ``uid`` now (``/proc``; a process gone meanwhile is skipped)."""
    try:
        names = os.listdir("/proc")
    except OSError:
        return
    for name in names:
        if name.isdigit():
            try:
                if os.stat(f"/proc/{name}").st_uid == uid:
                    yield int(name)
            except OSError:
                continue


def user_memory_bytes(uid: int) -> int:
    """The memory every process of ``uid`` holds together (what the watchdog compares with the limit).

    Resident memory, plus the files only memory holds that the processes keep open (``memfd``,
    deleted tmpfs files: each counted once, by its blocks), plus System V shared memory the user
    created. Pages shared between processes are counted in each (an overestimate)."""
    total, page = 0, os.sysconf("SC_PAGE_SIZE")
    seen: set[tuple[int, int]] = set()
    for pid in _pids_of(uid):
        try:
            with open(f"/proc/{pid}/statm") as f:
                total += int(f.read().split()[1]) * page
            fds = os.listdir(f"/proc/{pid}/fd")
        except (OSError, ValueError, IndexError):
            continue  # gone meanwhile
        for fd in fds:
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
                if not (target.startswith("/memfd:") or target.endswith(" (deleted)")):
                    continue
                st = os.stat(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if (st.st_dev, st.st_ino) not in seen:
                seen.add((st.st_dev, st.st_ino))
                total += st.st_blocks * 512
    for row in _sysv("shm"):
        if row.get("uid") == str(uid):
            total += int(row.get("rss", 0) or 0)
    return total


def _sysv(kind: str) -> list[dict[str, str]]:
    """The System V IPC objects of a kind (``shm``, ``sem``, ``msg``) as ``/proc/sysvipc`` lists them."""
    try:
        lines = Path(f"/proc/sysvipc/{kind}").read_text().splitlines()
    except OSError:
        return []
    if not lines:
        return []
    names = lines[0].split()
    return [dict(zip(names, line.split())) for line in lines[1:]]


def remove_user_leftovers(uid: int) -> None:
    """Remove what a kernel without a file-system and IPC namespace of its own left behind, once its
    processes are gone: its user's System V IPC objects, and its files and folders at the top of
    the machine's shared temporary folders (``/tmp``, ``/var/tmp``, ``/dev/shm``)."""
    import ctypes

    if os.geteuid() != 0 or uid == 0:
        return
    libc = ctypes.CDLL(None, use_errno=True)
    IPC_RMID = 0
    removers = {"shm": lambda i: libc.shmctl(i, IPC_RMID, None), "sem": lambda i: libc.semctl(i, 0, IPC_RMID),
                "msg": lambda i: libc.msgctl(i, IPC_RMID, None)}
    for kind, remove in removers.items():
        id_key = {"shm": "shmid", "sem": "semid", "msg": "msqid"}[kind]
        for row in _sysv(kind):
            if row.get("uid") == str(uid) or row.get("cuid") == str(uid):
                try:
                    remove(int(row[id_key]))
                except (KeyError, ValueError):
                    continue
    for shared in ("/tmp", "/var/tmp", "/dev/shm"):
        try:
            entries = list(os.scandir(shared))
        except OSError:
            continue
        for entry in entries:
            try:
                if entry.stat(follow_symlinks=False).st_uid != uid:
                    continue
                if entry.is_dir(follow_symlinks=False):
                    shutil.rmtree(entry.path, ignore_errors=True)
                else:
                    os.unlink(entry.path)
            except OSError:
                continue


class MemoryGuard:
    """The memory and process limits of a kernel's whole process tree, not of each process alone.

    Where a cgroup can be made (``cgroup.py``) Linux holds them: a cold kernel's command joins
    the kernel's group before it starts the kernel (``wrap``), a warm kernel is moved into it as
    soon as it is forked and before any student code runs (``watch``), and when the OOM killer
    ends one of its processes the guard ends them all; a process of the kernel's user found
    outside the group is killed. Where no group can be made, a watchdog sums the memory of every
    process of the kernel's user each ``interval`` seconds (``user_memory_bytes``) and, past the
    limit, kills them all (the process count is then held by the per-user ``nproc`` rlimit, the
    user being the kernel's own). Either way the kernel dies, and the grader restarts it and runs
    the notebook again without the cell that did it. ``mechanism`` says which held
    (``"cgroup v1"``, ``"cgroup v2"`` or ``"watchdog"``).
    """

    def __init__(self, uid: int, limit_bytes: int, max_pids: int, interval: float = 0.5):
        import threading

        self.uid, self.limit, self.interval = uid, limit_bytes, interval
        self.tripped = False
        self.group: cgroup.KernelGroup | None = None
        try:
            self.group = cgroup.KernelGroup.create(memory_bytes=limit_bytes, max_pids=max_pids)
        except (cgroup.CgroupUnavailable, OSError):
            self.group = None
        self.mechanism = self.group.mechanism if self.group is not None else "watchdog"
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, name="jgrade-memory", daemon=True)

    def wrap(self, cmd: list[str]) -> list[str]:
        """``cmd``, run so that its process joins the kernel's group before it starts anything."""
        return self.group.join_command(cmd) if self.group is not None else cmd

    def watch(self) -> None:
        """Move what the kernel's user runs into its group (a warm kernel, just forked), then watch."""
        if self.group is not None:
            for _ in range(3):
                outside = set(_pids_of(self.uid)) - set(self.group.pids())
                if not outside:
                    break
                self.group.adopt(sorted(outside))
        self._thread.start()

    def _watch(self) -> None:
        while not self._stop.wait(self.interval):
            if self.tripped:
                continue
            if self.group is None:
                if user_memory_bytes(self.uid) > self.limit:
                    self.tripped = True
                    _kill_user_from_here(self.uid)
                continue
            if self.group.oom_kills() > 0:
                self.tripped = True
                self.group.kill()
                continue
            # nothing of the kernel's may run outside its group
            cgroup.sigkill(set(_pids_of(self.uid)) - set(self.group.pids()))

    def stop(self) -> None:
        """Stop watching (the kernel is being stopped); its group stays until ``close``."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5)
        if not self.tripped and self.group is not None and self.group.oom_kills() > 0:
            self.tripped = True  # between the last look and now

    def close(self) -> None:
        """Stop watching, kill whatever of the kernel is left and remove its group."""
        self.stop()
        if self.group is not None:
            self.group.close()
            self.group = None


def _kill_user_from_here(uid: int) -> None:
    """SIGKILL to every process of ``uid``, from any thread (no fork, unlike ``end_user_processes``:
    the watchdog runs beside the grader's own threads); a few passes catch what forked meanwhile."""
    for _ in range(3):
        pids = list(_pids_of(uid))
        if not pids:
            return
        cgroup.sigkill(pids)


def mount_tmpfs(path: Path, size_mib: int) -> str | None:
    """Mount a tmpfs of at most ``size_mib`` MiB on the folder ``path`` (root, with the right to
    mount); ``None`` when it is mounted, else why not. Undo with ``remove_folder``."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    flags = 2 | 4 | 8  # MS_NOSUID | MS_NODEV | MS_NOEXEC: nothing in it runs as more than its writer
    options = f"size={int(size_mib)}m,nr_inodes={TMPFS_INODES},mode=0755"
    if libc.mount(b"tmpfs", os.fsencode(path), b"tmpfs", flags, options.encode()) != 0:
        return os.strerror(ctypes.get_errno())
    return None


def remove_folder(path: Path) -> None:
    """Remove a folder of the grader's, first unmounting a tmpfs on it (``mount_tmpfs``) if there is one."""
    import ctypes

    if os.path.ismount(path):
        ctypes.CDLL(None, use_errno=True).umount2(os.fsencode(path), 2)  # MNT_DETACH
    shutil.rmtree(path, ignore_errors=True)


def remove_folders_of(pid: int, tmp: Path) -> None:
    """Remove grader process ``pid``'s folders in ``tmp``, tmpfs and all, once it has exited (its
    janitor's work: a killed grader is still a zombie for a moment, alive to ``sweep_folders``)."""
    for pattern in (f"jgrade-{int(pid)}-*", f"jgrade-warm-{int(pid)}-*"):
        for folder in tmp.glob(pattern):
            remove_folder(folder)


def sweep_folders(tmp: Path) -> None:
    """Remove the folders of grader processes that are gone (killed, say): kernels' session
    folders (``jgrade-<pid>-*``) and warm parents' (``jgrade-warm-<pid>-*``), tmpfs and all."""
    for folder in tmp.glob("jgrade-*-*"):
        parts = folder.name.split("-")
        try:
            os.kill(int(parts[2] if parts[1] == "warm" else parts[1]), 0)
        except (ValueError, IndexError):
            continue
        except ProcessLookupError:
            remove_folder(folder)
        except PermissionError:  # alive, someone else's
            continue


@functools.lru_cache(maxsize=1)
def _tmpfs_problem() -> str | None:
    """Why no size-limited folder can be mounted here; ``None`` when one can."""
    import tempfile

    if os.geteuid() != 0:
        return "the grader does not run as root"
    folder = Path(tempfile.mkdtemp(prefix=f"jgrade-{os.getpid()}-probe-tmpfs-"))
    try:
        return mount_tmpfs(folder, 1)
    finally:
        remove_folder(folder)


#: Settings of the machine that tell OpenBLAS how to compute: which CPU's kernels to run (where
#: it misdetects a virtual CPU, say) and the cache size and blocking to work with. They are
#: configuration, not secrets, so they pass into a kernel as the grader has them (``machine_settings``),
#: and the kernel computes as the machine is told to. Thread counts are not among them (a kernel
#: runs one thread), nor NumPy's ``NPY_*_CPU_FEATURES``, which stop NumPy's import outright where
#: the kernel's NumPy does not know a feature named. Grading does not rely on them: a value whose
#: last digits depend on the BLAS is judged by what rounding cannot change (``exercises/checks/wrong_values.py``).
MACHINE_SETTINGS = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OPENBLAS_BLOCK_FACTOR")


def _plain_setting(value: str) -> bool:
    """A short word of ASCII letters, digits and ``_.,+-``: what these settings' values are."""
    return 0 < len(value) <= 64 and value.isascii() and all(c.isalnum() or c in "_.,+-" for c in value)


def machine_settings(environ=None) -> dict[str, str]:
    """The ``MACHINE_SETTINGS`` that ``environ`` (the grader's own environment) sets, to pass into
    a kernel; a value that is not a short word of letters, digits and ``_.,+-`` is left out.

    Examples
    --------
    >>> machine_settings({"OPENBLAS_CORETYPE": "Haswell", "OPENBLAS_NUM_THREADS": "8", "HOME": "/root"})
    {'OPENBLAS_CORETYPE': 'Haswell'}
    >>> machine_settings({"OPENBLAS_CORETYPE": "Haswell; rm -rf /"})
    {}
    """
    environ = os.environ if environ is None else environ
    return {name: environ[name] for name in MACHINE_SETTINGS
            if name in environ and _plain_setting(environ[name])}


def kernel_env() -> dict[str, str]:
    """The whole environment of a kernel: nothing of the grader's own leaks in but the machine's
    numeric settings (``machine_settings``)."""
    return {
        **machine_settings(),
        "PATH": "/usr/local/bin:/usr/bin:/bin",
        "HOME": "/tmp/home",
        "LANG": "C.UTF-8",
        "MPLBACKEND": "agg",
        "MPLCONFIGDIR": "/tmp/home/.matplotlib",
        "IPYTHONDIR": "/tmp/home/.ipython",
        "JUPYTER_CONFIG_DIR": "/tmp/home/.jupyter",
        "JUPYTER_RUNTIME_DIR": "/tmp/home/.jupyter/runtime",
        "PYTHONDONTWRITEBYTECODE": "1",
        # the work folder is not put first on the module path: a file the notebook wrote there
        # (an ipykernel_launcher.py, say) is not what starts the next kernel
        "PYTHONSAFEPATH": "1",
        "PYTHONNOUSERSITE": "1",
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
    }


def bound_under_tmp(options: Options) -> list[str]:
    """What the sandbox binds under ``/tmp`` (the kernel's Python, when a checkout lives there)."""
    return [p for p in _python_roots(kernel_python(options)) if p.startswith("/tmp/")]


def warm_command(options: Options, *, sessions: Path, source: str) -> list[str]:
    """The command that starts a warm parent (``warm_parent.py``): bubblewrap as for a kernel, with
    the folder of session folders at ``/jgrade`` instead of one work folder, and root's capabilities
    kept, for the parent's children to set up their namespaces with before they drop them.

    The parent's Python is given the folder's path as its one argument, which it ignores: every
    process of the sandbox, the kernels it forks included, then shows in ``ps`` whose it is (the
    folder is ``jgrade-warm-<grader's pid>-...``)."""
    python = kernel_python(options)
    args = _bwrap_args(python, workdir=None, ipcdir=None, extra_binds=[(str(sessions), "/jgrade")])
    # a mount point for each kernel to see the parent's /tmp through while it makes its own
    return [*args[:-1], "--dir", "/jgrade-tmp", "--", python, "-c", source, str(sessions)]


@functools.lru_cache(maxsize=1)
def _bwrap_sizes_tmpfs() -> bool:
    """Whether this bubblewrap can give a tmpfs a size and a mode (``--size``, 0.8 and later)."""
    try:
        return "--size" in subprocess.run(["bwrap", "--help"], capture_output=True, text=True, timeout=20).stdout
    except (OSError, subprocess.TimeoutExpired):
        return False


def _bwrap_args(python: str, *, workdir: Path | None, ipcdir: Path | None, tmp_bytes: int | None = None,
                extra_binds: list[tuple[str, str]] = ()) -> list[str]:
    namespaces = ["--unshare-ipc", "--unshare-pid", "--unshare-net", "--unshare-uts", "--unshare-cgroup-try"]
    if os.geteuid() == 0:
        # no user namespace: setpriv inside switches to a real unprivileged user and drops every capability
        args = [*tether(), "bwrap", *namespaces, "--die-with-parent"]
    else:
        args = ["bwrap", "--unshare-user", *namespaces, "--die-with-parent", "--cap-drop", "ALL"]
    made: set[str] = set()

    def parents(path: str) -> list[str]:
        """Create the folders above ``path`` traversable (bwrap would make them root-only)."""
        out = []
        parts = Path(path).parts[1:-1]
        for k in range(1, len(parts) + 1):
            d = "/" + "/".join(parts[:k])
            if d not in made:
                made.add(d)
                out += ["--perms", "0755", "--dir", d]
        return out

    system = [p for p in ("/usr", "/bin", "/lib", "/lib64", "/sbin", "/etc/alternatives", "/etc/ld.so.cache",
                          "/etc/fonts", "/etc/localtime", "/etc/passwd", "/etc/group", "/etc/nsswitch.conf")
              if os.path.lexists(p)]
    for path in system:
        args += [*parents(path), "--ro-bind", path, path]
    # the private /tmp comes before the binds that may live under it (a checkout in /tmp, say)
    # /tmp and /dev/shm of their own, writable by all as usual, of at most ``tmp_bytes`` each
    # where this bubblewrap can say so (0.8 and later)
    sized = ["--perms", "1777", "--size", str(int(tmp_bytes))] if tmp_bytes and _bwrap_sizes_tmpfs() else []
    args += ["--proc", "/proc", "--dev", "/dev", *sized, "--tmpfs", "/dev/shm", *sized, "--tmpfs", "/tmp",
             "--perms", "0777", "--dir", "/tmp/home"]
    made.add("/tmp")
    for path in _python_roots(python):
        args += [*parents(path), "--ro-bind", path, path]
    for path in (str(p) for p in (workdir, ipcdir) if p is not None):
        args += [*parents(path), "--bind", path, path]
    for source, target in extra_binds:
        args += [*parents(target), "--bind", source, target]
    args += ["--chdir", str(workdir or "/"), "--clearenv"]
    for key, value in kernel_env().items():
        args += ["--setenv", key, value]
    return args + ["--"]


@functools.lru_cache(maxsize=8)
def _python_roots(python: str) -> tuple[str, ...]:
    """Folders a Python needs to run: its prefix (a venv), its base installation, its site-packages."""
    code = ("import sys, site, sysconfig; print(sys.prefix); print(sys.base_prefix); "
            "print('\\n'.join(site.getsitepackages()))")
    out = subprocess.run([python, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    roots = []
    for p in out:
        p = os.path.realpath(p)
        if os.path.isdir(p) and not any(p == r or p.startswith(r + "/") for r in roots):
            roots.append(p)
    real = os.path.dirname(os.path.dirname(os.path.realpath(python)))
    if real not in roots and not any(real.startswith(r + "/") for r in roots):
        roots.append(real)
    return tuple(roots)
