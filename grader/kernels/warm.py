"""Warm kernels: each submission's kernel forked from a parent that has already imported the libraries.

Starting a Python, importing numpy, sympy, matplotlib and ipykernel costs about two seconds per
kernel, more than grading most notebooks. A grader process therefore keeps one *warm parent*
(``warm_parent.py``, in the sandbox) that pays it once; every kernel is a fresh process forked
from it, in namespaces of its own, under an unprivileged user of its own, with the same limits
as a kernel started from scratch (see ``warm_parent.py`` for how, and ``SECURITY.md``).

The parent holds nothing but the libraries: requests name a session folder and carry the
kernel's connection details, never a student's id, notebook or answers, and never the secret.

Warm kernels need what the sandbox needs plus root (to set up each kernel's namespaces before it
becomes its unprivileged user). Where that is missing, or the parent fails its self-test, the
grader starts every kernel from scratch, as before, and says so once.

Examples
--------
>>> from grader.options import Options
>>> parent_for(Options(warm_kernels=False)) is None
True
"""

from __future__ import annotations

import atexit
import concurrent.futures as cf
import json
import multiprocessing.util
import os
import queue
import secrets
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from jupyter_client.provisioning import LocalProvisioner

from grader.kernels import sandbox
from grader.options import Options

SOURCE = (Path(__file__).resolve().parent / "warm_parent.py").read_text(encoding="utf-8")
WORK, IPC = "/tmp/submission", "/tmp/.jgrade-ipc"  # where a warm kernel sees its folders
REPLY_TIMEOUT = 120.0


class WarmParentError(RuntimeError):
    """The warm parent cannot be started or stopped answering."""


class WarmParent:
    """One warm parent process and its folder of session folders (one grader process owns it)."""

    def __init__(self, options: Options):
        self.options = options
        sandbox.sweep_folders(Path(tempfile.gettempdir()))
        self.sessions = Path(tempfile.mkdtemp(prefix=f"jgrade-warm-{os.getpid()}-"))
        # one kernel at a time has a session here: a tmpfs of Options.disk_mib bounds what it can write
        if sandbox.probe(options).sized_folders:
            sandbox.mount_tmpfs(self.sessions, options.disk_mib)
        os.chmod(self.sessions, 0o755)
        # closed at exit, also in a process pool's worker (which skips atexit)
        multiprocessing.util.Finalize(None, self.close, exitpriority=10)
        self._lock = threading.Lock()
        self._hello = None
        # a session of its own: a terminal's Ctrl-C reaches the grader, which then closes it in order
        self.proc = _start_lasting(sandbox.warm_command(options, sessions=self.sessions, source=SOURCE),
                                   stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                   env=sandbox.kernel_env(), cwd="/", start_new_session=True)

    # --- requests --------------------------------------------------------------------------

    def ready(self) -> dict:
        """Wait for the imports to finish; the parent's hello (``ready`` false: it cannot fork safely)."""
        with self._lock:
            if self._hello is None:
                self._hello = self._read()
        return self._hello

    def request(self, **req) -> dict:
        self.ready()
        with self._lock:
            if self.proc.poll() is not None:
                raise WarmParentError(f"the warm parent has exited (status {self.proc.returncode})")
            try:
                self.proc.stdin.write((json.dumps(req) + "\n").encode())
                self.proc.stdin.flush()
            except OSError as exc:
                raise WarmParentError(f"the warm parent does not take requests: {exc}") from None
            reply = self._read()
        if not reply.get("ok"):
            raise WarmParentError(f"the warm parent refused {req.get('op')}: {reply.get('error')}")
        return reply

    def _read(self) -> dict:
        deadline = time.monotonic() + REPLY_TIMEOUT
        out = self.proc.stdout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise WarmParentError("the warm parent did not answer in time")
            ready, _, _ = select.select([out], [], [], left)
            if ready:
                line = out.readline()
                if not line:
                    raise WarmParentError(f"the warm parent has exited (status {self.proc.wait()})")
                return json.loads(line)

    # --- sessions --------------------------------------------------------------------------

    def new_session(self, uid: int | None) -> Path:
        """A fresh session folder with its ``work`` folder, owned by the kernel's user."""
        root = self.sessions / f"s-{secrets.token_hex(6)}"
        (root / "work").mkdir(parents=True)
        for path in (root, root / "work"):
            if uid is not None:
                os.chown(path, uid, uid)
        return root

    def spawn(self, session: Path, ipc: str, connection: dict, uid: int | None, mode: str = "kernel") -> int:
        o = self.options
        limits = sandbox.rlimits(o) if sandbox.probe(o).rlimits else {}
        return int(self.request(op="spawn", session=session.name, ipc=ipc, connection=connection, uid=uid,
                                limits=limits, tmp_mib=o.disk_mib, keep_in_tmp=sandbox.bound_under_tmp(o),
                                mode=mode, arguments=list(sandbox.KERNEL_ARGUMENTS))["pid"])

    def poll(self, pid: int) -> int | None:
        code = self.request(op="poll", pid=pid)["code"]
        return None if code is None else int(code)

    def signal(self, pid: int, signum: int) -> None:
        self.request(op="signal", pid=pid, signal=int(signum))

    def forget(self, pid: int) -> None:
        self.request(op="forget", pid=pid)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def close(self) -> None:
        """End the parent and every kernel it forked, and remove its folder of session folders.

        A parent still importing is killed (it has forked nothing to wait for), one that has said
        hello is asked to end (its input closed) and killed if it has not within 5 s. Killing it
        is killing its tether, and so its whole sandbox at whatever step it is (``sandbox.tether``).
        """
        if self.proc.returncode is not None and not self.sessions.exists():
            return  # closed already
        if self._hello is None and self.proc.poll() is None:
            self.proc.kill()  # still importing (no kernel forked yet): nothing to wait for
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        sandbox.remove_folder(self.sessions)

    def self_test(self) -> str | None:
        """Fork one child the way a kernel is forked, without starting the kernel; ``None`` when it works."""
        uid = sandbox.new_kernel_uid()
        root = self.new_session(uid)
        try:
            (root / "ipc-0").mkdir()
            os.chown(root / "ipc-0", uid, uid)
            hello = self.ready()
            if not hello.get("ready"):
                return f"the warm parent runs {hello.get('threads')} threads and cannot fork safely"
            pid = self.spawn(root, "ipc-0", {}, uid, mode="selftest")
            deadline = time.monotonic() + 30
            while (code := self.poll(pid)) is None:
                if time.monotonic() > deadline:
                    self.signal(pid, signal.SIGKILL)
                    return "the self-test child did not finish"
                time.sleep(0.01)
            self.forget(pid)
            error = root / "spawn-error"
            if code != 0 or not (root / "work" / "selftest").exists():
                why = error.read_text()[:200] if error.exists() else f"exit status {code}"
                return f"a forked kernel could not be set up ({why})"
            seen = json.loads((root / "work" / "selftest").read_text())
            if (seen["uid"] != uid or seen["pid"] != 2 or any(c.strip("0") for c in seen["caps"]) or seen["sessions"]
                    or seen["old_tmp"] or not seen["python"]):
                return f"a forked kernel is not isolated as it must be ({seen})"
            return None
        except WarmParentError as exc:
            return str(exc)
        finally:
            shutil.rmtree(root, ignore_errors=True)


def _start_lasting(cmd: list[str], **popen) -> subprocess.Popen:
    """``subprocess.Popen(cmd, **popen)``, started from a thread that lasts as long as this process.

    A sandbox's death signal fires when the *thread* that started it ends (``sandbox.tether``):
    a warm parent started from a thread that ends sooner (a thread a caller grades in, say) would
    die with it. The main thread starts it itself; any other hands it to a daemon thread of this
    process, which lives until the process exits.
    """
    if threading.current_thread() is threading.main_thread():
        return subprocess.Popen(cmd, **popen)
    started: cf.Future = cf.Future()
    _starter().put((started, cmd, popen))
    return started.result()


_starters: dict[int, queue.SimpleQueue] = {}
_starters_lock = threading.Lock()


def _starter() -> queue.SimpleQueue:
    """This process's queue of commands to start, served by its daemon thread (made on first use)."""
    with _starters_lock:
        if os.getpid() not in _starters:  # a forked child has the queue, not the thread
            _starters[os.getpid()] = queue.SimpleQueue()
            threading.Thread(target=_serve, args=(_starters[os.getpid()],), name="jgrade-starter",
                             daemon=True).start()
        return _starters[os.getpid()]


def _serve(commands: queue.SimpleQueue) -> None:
    """Start each command put in ``commands``, settling its future with the process or the error."""
    while True:
        started, cmd, popen = commands.get()
        try:
            started.set_result(subprocess.Popen(cmd, **popen))
        except BaseException as exc:  # noqa: BLE001 - raised in the caller's thread
            started.set_exception(exc)


_parents: dict[tuple, WarmParent | None] = {}
_warned: set[str] = set()


def _key(options: Options) -> tuple:
    return (os.getpid(), sandbox.kernel_python(options), options.memory_mib, options.disk_mib)


def available(options: Options) -> str | None:
    """Why warm kernels cannot be used with ``options`` here; ``None`` when they can."""
    if not options.warm_kernels:
        return "warm kernels are turned off"
    iso = sandbox.probe(options)
    if not (iso.filesystem and iso.unprivileged_user and iso.processes and iso.network):
        return "warm kernels need the full sandbox, run as root"
    if not sandbox.tether():
        return "warm kernels need util-linux's setpriv and unshare, to end with their grader"
    return None


def prepare(options: Options) -> None:
    """Start this process's warm parent now (it imports while the caller does other work)."""
    key = _key(options)
    if key not in _parents and available(options) is None:
        try:
            _parents[key] = WarmParent(options)
        except OSError as exc:
            _parents[key] = None
            _warn(f"warm kernels are unavailable ({exc}); every kernel starts from scratch")


def parent_for(options: Options) -> WarmParent | None:
    """This process's warm parent for ``options``, started and self-tested on first use; ``None``
    when kernels have to start from scratch."""
    if available(options) is not None:
        return None
    key = _key(options)
    parent = _parents.get(key)
    if parent is not None and not parent.alive():
        parent.close()
        del _parents[key]
        parent = None
    if key not in _parents:
        prepare(options)
        parent = _parents.get(key)
        if parent is not None:
            problem = parent.self_test()
            if problem:
                parent.close()
                _parents[key] = parent = None
                _warn(f"warm kernels are unavailable: {problem}; every kernel starts from scratch")
    return _parents.get(key)


def _warn(text: str) -> None:
    if text not in _warned:
        _warned.add(text)
        print(f"jgrade: {text}", file=sys.stderr)


@atexit.register
def close_all() -> None:
    """Close this process's warm parents (the next kernel starts a new one)."""
    for key, parent in list(_parents.items()):
        if parent is not None and key[0] == os.getpid():
            parent.close()
    _parents.clear()


class WarmProvisioner(LocalProvisioner):
    """A jupyter_client provisioner whose kernel is forked by a warm parent instead of started."""

    warm: WarmParent | None = None
    session: Path | None = None
    ipc: str = ""
    uid: int | None = None
    warm_pid: int | None = None
    exit_code: int | None = None

    @classmethod
    def for_session(cls, warm: WarmParent, session: Path, ipc: str, uid: int | None) -> "WarmProvisioner":
        """A provisioner forking from ``warm`` a kernel for ``session`` with socket folder ``ipc``."""
        p = cls()
        p.warm, p.session, p.ipc, p.uid = warm, session, ipc, uid
        return p

    @property
    def has_process(self) -> bool:
        return self.warm_pid is not None

    async def launch_kernel(self, cmd, **kwargs):
        assert self.warm is not None and self.session is not None
        connection = json.loads(Path(self.parent.connection_file).read_text())
        connection["ip"] = f"{IPC}/{Path(connection['ip']).name}"
        self.warm_pid = self.warm.spawn(self.session, self.ipc, connection, self.uid)
        self.exit_code = None
        return self.connection_info

    async def poll(self) -> int | None:
        if self.warm_pid is None:
            return self.exit_code
        try:
            self.exit_code = self.warm.poll(self.warm_pid)
        except WarmParentError:
            self.exit_code = -1
        return self.exit_code

    async def wait(self) -> int | None:
        while await self.poll() is None:
            await _sleep(0.02)
        return self.exit_code

    async def send_signal(self, signum: int) -> None:
        if self.warm_pid is not None:
            try:
                self.warm.signal(self.warm_pid, signum)
            except WarmParentError:
                pass

    async def kill(self, restart: bool = False) -> None:
        await self.send_signal(signal.SIGKILL)

    async def terminate(self, restart: bool = False) -> None:
        await self.send_signal(signal.SIGTERM)

    async def cleanup(self, restart: bool = False) -> None:
        if self.warm_pid is not None:
            try:
                self.warm.forget(self.warm_pid)
            except WarmParentError:
                pass
            self.warm_pid = None


async def _sleep(seconds: float) -> None:
    import asyncio

    await asyncio.sleep(seconds)
