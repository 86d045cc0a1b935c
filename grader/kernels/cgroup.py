"""A control group per kernel: Linux itself holds the memory and the process count of a kernel's
whole process tree.

rlimits bound each process alone (four processes of 1.8 GiB each pass a "2 GiB" limit together).
A cgroup bounds them together: every process the kernel starts is in its kernel's group, the
group's memory (tmpfs files written included) cannot pass ``memory.limit_in_bytes``
(``memory.max`` in cgroup v2) and its processes cannot pass ``pids.max``. When Linux's OOM killer
ends a process of the group, the grader ends the whole group (cgroup v2 does that itself with
``memory.oom.group``), so a kernel past its memory limit behaves the same whichever mechanism
holds it: it dies, and the notebook is re-run without the cell.

Both hierarchies are supported: cgroup v2 where its ``memory`` and ``pids`` controllers can be
given to a child of the grader's own group, else cgroup v1's ``memory`` and ``pids``
hierarchies (this project's CI machine). Groups are made inside the grader's own, so whatever
limit the grader runs under still holds. Where neither can be made (an unprivileged grader,
a container with a read-only ``/sys/fs/cgroup``, which is Gradescope's usual case)
``probe`` says why, and ``sandbox.MemoryGuard`` samples the tree's memory instead.

A cold kernel's command joins its group before it starts the kernel (``KernelGroup.join_command``);
a warm kernel, forked by a parent outside the group, is moved in as soon as it is forked, before
any of the student's code has run (``KernelGroup.adopt``). What the kernel starts is born in the
group, and a process cannot leave it (the group's files are root's, and not even mounted inside
the sandbox); the guard kills any process of the kernel's user it finds outside.
"""

from __future__ import annotations

import functools
import itertools
import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path

#: Where cgroup file systems are mounted, and which group this process is in.
MOUNTINFO, OWN_GROUPS = Path("/proc/self/mountinfo"), Path("/proc/self/cgroup")
_names = itertools.count()


class CgroupUnavailable(Exception):
    """No group can be made here; the message says why."""


@dataclass(frozen=True)
class _Hierarchy:
    """Where a new group goes: the grader's own group in one mounted hierarchy."""

    version: str  # "v1" or "v2"
    parent: Path


def _mounts(mountinfo: str) -> list[tuple[str, str, str, set[str]]]:
    """(root, mount point, file system type, super options) of each cgroup mount."""
    out = []
    for line in mountinfo.splitlines():
        left, _, right = line.partition(" - ")
        fields, after = left.split(), right.split()
        if len(fields) >= 5 and len(after) >= 3 and after[0] in ("cgroup", "cgroup2"):
            out.append((fields[3], fields[4], after[0], set(after[2].split(","))))
    return out


def _inside(mount_root: str, mount_point: str, own: str) -> Path | None:
    """The folder of group ``own`` under a mount of the hierarchy's ``mount_root``."""
    if own == mount_root or own.startswith(mount_root.rstrip("/") + "/"):
        return Path(mount_point + own[len(mount_root.rstrip("/")):])
    return None


def hierarchies(mountinfo: str, own_groups: str) -> dict[str, Path]:
    """The grader's own group folder for cgroup v2 (key ``"v2"``) and for v1's ``memory`` and
    ``pids`` controllers (keys ``"memory"``, ``"pids"``), where they are mounted.

    Examples
    --------
    >>> info = ("36 32 0:33 / /sys/fs/cgroup/memory rw - cgroup cgroup rw,memory\\n"
    ...         "40 32 0:37 / /sys/fs/cgroup/pids rw - cgroup cgroup rw,pids\\n")
    >>> sorted(hierarchies(info, "4:memory:/job\\n8:pids:/\\n").items())
    [('memory', PosixPath('/sys/fs/cgroup/memory/job')), ('pids', PosixPath('/sys/fs/cgroup/pids'))]
    """
    own: dict[str, str] = {}
    for line in own_groups.splitlines():
        parts = line.split(":", 2)
        if len(parts) == 3:
            for controller in (parts[1].split(",") if parts[1] else ["v2"]):
                own[controller] = parts[2]
    found: dict[str, Path] = {}
    for root, point, kind, options in _mounts(mountinfo):
        keys = ["v2"] if kind == "cgroup2" else [c for c in ("memory", "pids") if c in options]
        for key in keys:
            if key in own and key not in found:
                folder = _inside(root, point, own[key])
                if folder is not None:
                    found[key] = folder
    return found


class KernelGroup:
    """The group of one kernel: made with its limits, joined by the kernel, killed and removed.

    Examples
    --------
    >>> group = KernelGroup.create(memory_bytes=2**30, max_pids=64)  # doctest: +SKIP
    >>> group.adopt([kernel_pid]); ...; group.close()                  # doctest: +SKIP
    """

    def __init__(self, version: str, folders: tuple[Path, ...]):
        self.version = version
        self.folders = folders  # one in v2; the memory group then the pids group in v1

    @property
    def mechanism(self) -> str:
        return f"cgroup {self.version}"

    @classmethod
    def create(cls, *, memory_bytes: int, max_pids: int) -> "KernelGroup":
        """A new, empty group with these limits, inside the grader's own.

        Raises ``CgroupUnavailable`` (with the reason) where none can be made."""
        if os.geteuid() != 0:
            raise CgroupUnavailable("the grader does not run as root")
        from grader.kernels import janitor

        janitor.start()  # removes the group if this process is killed before it does
        try:
            found = hierarchies(MOUNTINFO.read_text(), OWN_GROUPS.read_text())
        except OSError as exc:
            raise CgroupUnavailable(f"cannot read this process's cgroups ({exc.strerror})") from None
        name = f"jgrade-{os.getpid()}-{next(_names)}"
        problems = []
        if "v2" in found:
            try:
                return cls._create_v2(found["v2"], name, memory_bytes, max_pids)
            except OSError as exc:
                problems.append(f"cgroup v2: {exc.strerror or exc}")
        if "memory" in found and "pids" in found:
            try:
                return cls._create_v1(found["memory"], found["pids"], name, memory_bytes, max_pids)
            except OSError as exc:
                problems.append(f"cgroup v1: {exc.strerror or exc}")
        elif "v2" not in found:
            problems.append("no cgroup hierarchy with the memory and pids controllers is mounted")
        raise CgroupUnavailable("; ".join(problems))

    @classmethod
    def _create_v2(cls, parent: Path, name: str, memory_bytes: int, max_pids: int) -> "KernelGroup":
        enabled = set((parent / "cgroup.subtree_control").read_text().split())
        if not {"memory", "pids"} <= enabled:
            # fails when the grader's own group holds processes (cgroup v2's "no internal
            # processes" rule), as in most containers: cgroup v1 or the watchdog then
            (parent / "cgroup.subtree_control").write_text("+memory +pids")
        _sweep(parent)
        folder = parent / name
        folder.mkdir(mode=0o755)
        group = cls("v2", (folder,))
        try:
            (folder / "memory.max").write_text(str(int(memory_bytes)))
            if (folder / "memory.swap.max").exists():
                (folder / "memory.swap.max").write_text("0")
            (folder / "memory.oom.group").write_text("1")
            (folder / "pids.max").write_text(str(int(max_pids)))
        except OSError:
            group.close()
            raise
        return group

    @classmethod
    def _create_v1(cls, memory: Path, pids: Path, name: str, memory_bytes: int, max_pids: int) -> "KernelGroup":
        made = []
        try:
            for parent in (memory, pids):
                _sweep(parent)
                (parent / name).mkdir(mode=0o755)
                made.append(parent / name)
            group = cls("v1", tuple(made))
            (made[0] / "memory.limit_in_bytes").write_text(str(int(memory_bytes)))
            if (made[0] / "memory.memsw.limit_in_bytes").exists():  # no escape into swap
                (made[0] / "memory.memsw.limit_in_bytes").write_text(str(int(memory_bytes)))
            (made[1] / "pids.max").write_text(str(int(max_pids)))
        except OSError:
            for folder in made:
                _remove(folder)
            raise
        return group

    def join_command(self, cmd: list[str]) -> list[str]:
        """``cmd`` behind a shell that moves itself into the group first, then becomes ``cmd``:
        everything ``cmd`` starts is born in the group (and if the move fails, nothing starts).

        Examples
        --------
        >>> KernelGroup("v2", (Path("/sys/fs/cgroup/g"),)).join_command(["python3", "-V"])[:3]
        ['/bin/sh', '-c', 'echo $$ > /sys/fs/cgroup/g/cgroup.procs && exec "$@"']
        """
        import shlex

        joins = " && ".join(f"echo $$ > {shlex.quote(str(folder / 'cgroup.procs'))}" for folder in self.folders)
        return ["/bin/sh", "-c", f'{joins} && exec "$@"', "jgrade-join", *cmd]

    def adopt(self, pids) -> None:
        """Move processes (each with all its threads) into the group; one gone meanwhile is skipped."""
        for pid in pids:
            for folder in self.folders:
                try:
                    (folder / "cgroup.procs").write_text(str(int(pid)))
                except ProcessLookupError:
                    break
                except OSError as exc:
                    if exc.errno == 3:  # ESRCH: it exited
                        break
                    raise

    def pids(self) -> list[int]:
        """The processes in the group now."""
        try:
            return [int(p) for p in (self.folders[0] / "cgroup.procs").read_text().split()]
        except OSError:
            return []

    def oom_kills(self) -> int:
        """How many processes of the group Linux's OOM killer has ended."""
        name = "memory.events" if self.version == "v2" else "memory.oom_control"
        try:
            for line in (self.folders[0] / name).read_text().splitlines():
                key, _, value = line.partition(" ")
                if key == "oom_kill":
                    return int(value)
        except (OSError, ValueError):
            pass
        return 0

    def kill(self) -> None:
        """End every process in the group, including what forks while they are being killed."""
        if self.version == "v2" and (self.folders[0] / "cgroup.kill").exists():
            try:
                (self.folders[0] / "cgroup.kill").write_text("1")
            except OSError:
                pass
        for _ in range(200):  # pids.max bounds what can fork meanwhile
            pids = self.pids()
            if not pids:
                return
            sigkill(pids)
            time.sleep(0.005)

    def close(self) -> None:
        """Kill what is left and remove the group (a group that cannot go yet is swept later)."""
        self.kill()
        for folder in self.folders:
            _remove(folder)


def sigkill(pids) -> None:
    """SIGKILL to each of ``pids``; one gone meanwhile (or not ours to signal) is skipped."""
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            continue


def _remove(folder: Path) -> None:
    for _ in range(100):  # a killed process leaves its group a moment after SIGKILL
        try:
            folder.rmdir()
            return
        except FileNotFoundError:
            return
        except OSError:
            time.sleep(0.01)


def remove_groups_of(pid: int) -> None:
    """Kill what is left in the groups grader process ``pid`` made and remove them (the work of
    its janitor, once it is gone: ``janitor.py``)."""
    try:
        found = hierarchies(MOUNTINFO.read_text(), OWN_GROUPS.read_text())
    except OSError:
        return
    for key, parent in found.items():
        try:
            folders = list(parent.glob(f"jgrade-{int(pid)}-*"))
        except OSError:
            continue
        for folder in folders:
            KernelGroup("v2" if key == "v2" else "v1", (folder,)).close()


def _sweep(parent: Path) -> None:
    """Remove the groups left by grader processes that are gone (killed, say)."""
    try:
        entries = list(parent.glob("jgrade-*-*"))
    except OSError:
        return
    for folder in entries:
        try:
            os.kill(int(folder.name.split("-")[1]), 0)
        except ValueError:
            continue
        except ProcessLookupError:
            try:
                folder.rmdir()
            except OSError:
                pass
        except PermissionError:
            continue


@functools.lru_cache(maxsize=1)
def probe() -> tuple[str | None, str | None]:
    """Which kernel groups can be made here, by making one: ``("cgroup v1", None)``, say, or
    ``(None, reason)`` where none can (the grader then samples memory with the watchdog)."""
    try:
        group = KernelGroup.create(memory_bytes=256 * 2**20, max_pids=16)
    except CgroupUnavailable as exc:
        return None, str(exc)
    group.close()
    return group.mechanism, None
