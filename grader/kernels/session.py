"""A submission's kernel: run its notebook as the student left it, then call its functions.

Built on nbclient's ``NotebookClient``. The three failures nbclient tells apart are kept apart
here: a cell that raises is the student's business (the run goes on), a cell that times out is
interrupted (and its kernel restarted if it does not answer), and a kernel that dies is
restarted with the notebook re-run without the cell that killed it.

What this module overrides of nbclient's and jupyter_client's own classes lives in
``compat.py``, the one module that knows their internals.
"""

from __future__ import annotations

import json
import math
import os
import secrets
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import zmq
from jupyter_core.utils import run_sync
from nbclient.exceptions import CellTimeoutError, DeadKernelError

from exercises import wire

from grader.kernels import sandbox
from grader.kernels.compat import CappedClient, ReadyClient, SandboxKernelManager, cleanup_kernel
from grader.kernels import warm as warm_kernels
from grader.options import Options

#: The code sent into kernels: the wire module's source (``exercises/wire.py``), then the harness.
HARNESS = f"__jgrade_wire_source = {wire.source()!r}\n" + (Path(__file__).resolve().parent / "harness.py").read_text(
    encoding="utf-8")
MIME = "application/x-jgrade-result+json"


class KernelLost(Exception):
    """The kernel died or stopped answering; it has to be restarted."""

    def __init__(self, reason: str, cell_index: int | None = None):
        super().__init__(reason)
        self.reason = reason
        self.cell_index = cell_index


class KernelStartFailed(RuntimeError):
    """No kernel could be started for a submission: the grader's failure, not the student's."""


@dataclass
class SessionLog:
    """What happened while the notebook ran: for the instructor's eyes and the feedback."""

    cells_run: int = 0
    cells_raised: list[int] = field(default_factory=list)
    cells_timed_out: list[int] = field(default_factory=list)
    cells_killed_kernel: list[int] = field(default_factory=list)
    restarts: int = 0
    seconds: float = 0.0
    output_dropped: bool = False
    #: cells not run because the run had spent its budget (``Options.notebook_seconds``)
    cells_over_budget: list[int] = field(default_factory=list)
    #: the kernel's processes together passed the memory limit and were killed
    memory_killed: bool = False
    #: what held the kernel's process tree to its limits: "cgroup v1", "cgroup v2", "watchdog", or "" (none)
    memory_guard: str = ""


_swept: list[bool] = []  # this process has removed what killed graders left in the temporary folder


class SessionFolders:
    """A session's folders: the work folder, and a fresh socket folder and home for each start.

    All in one session folder: a tmpfs of at most ``Options.disk_mib`` where one can be mounted
    (a warm parent's session folders are all on one such tmpfs). Each start finds the work folder
    as the first did, holding the notebook alone: nothing a run wrote there is seen by the next
    kernel. Each folder is the kernel's own (mode 0700, owned by its user when it has one).
    """

    def __init__(self) -> None:
        self.workdir: Path | None = None
        self.made: list[Path] = []  # everything made, removed by remove()

    def prepare(self, nb, source_name: str, *, start: int, uid: int | None, warm, sized: bool,
                disk_mib: int) -> tuple[Path, Path]:
        """The work folder, holding the notebook alone, and start ``start``'s socket folder and home.

        ``warm`` is the warm parent that makes the session folder (``None``: a cold one, a tmpfs
        of ``disk_mib`` when ``sized``). Returns ``(ipcdir, home)``.
        """
        if self.workdir is None:
            root = warm.new_session(uid) if warm is not None else _cold_folder(sized, disk_mib)
            self.made.append(root)
            self.workdir = root / "work"
        else:  # a restart
            _empty(self.workdir)
        import nbformat

        nbformat.write(nb, str(self.workdir / source_name))
        if uid is not None:
            os.chown(self.workdir / source_name, uid, uid)
        ipcdir = self.workdir.parent / f"ipc-{start}"
        home = self.workdir.parent / f"home-{start}"  # used where the kernel has no /tmp of its own
        for path in (ipcdir, home):
            path.mkdir()
        for path in (self.workdir, ipcdir, home):  # the kernel's own: no other kernel's user may look in
            os.chmod(path, 0o700)
            if uid is not None:
                os.chown(path, uid, uid)
        return ipcdir, home

    def remove(self) -> None:
        """Remove every folder this session made."""
        for d in self.made:
            sandbox.remove_folder(d)


def _cold_folder(sized: bool, disk_mib: int) -> Path:
    """A new session folder in the temporary folder (a tmpfs when ``sized``), with its ``work``."""
    if not _swept:
        _swept.append(True)
        sandbox.sweep_folders(Path(tempfile.gettempdir()))
    root = Path(tempfile.mkdtemp(prefix=f"jgrade-{os.getpid()}-"))
    if sized:
        sandbox.mount_tmpfs(root, disk_mib)
    (root / "work").mkdir()
    return root


def _empty(folder: Path) -> None:
    """Empty ``folder``, as root, without following anything the kernel made."""
    for entry in os.scandir(folder):
        try:
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path, ignore_errors=True)
            else:
                os.unlink(entry.path)
        except OSError:
            continue  # gone already


class Session:
    """One kernel for one submission, in a work folder of its own that is removed afterwards."""

    def __init__(self, nb, options: Options, source_name: str = "submission.ipynb"):
        self.nb = nb
        self.options = options
        self.source_name = source_name
        self.client: CappedClient | None = None
        self.log = SessionLog()
        self.skip: set[int] = set()  # the cells that killed an earlier kernel
        self._call = None
        self._folders = SessionFolders()  # everything this session made, removed by close()
        self.isolation = None
        self.warm: warm_kernels.WarmParent | None = None
        self._starts = 0
        self.uid: int | None = None  # the kernel's own user, one per session (when the grader is root)
        self._user_to_end: int | None = None  # whose processes to kill when the kernel stops
        self._guard: sandbox.MemoryGuard | None = None

    @property
    def workdir(self) -> Path | None:
        """The kernel's work folder (``None`` before the first start)."""
        return self._folders.workdir

    # --- lifecycle -------------------------------------------------------------------------

    def start(self) -> None:
        """Start a kernel in a freshly emptied work folder, and send the harness in."""
        uid = self._choose_user()
        ipcdir, home = self._folders.prepare(self.nb, self.source_name, start=self._starts, uid=uid, warm=self.warm,
                                             sized=self.isolation.sized_folders, disk_mib=self.options.disk_mib)
        self._starts += 1
        if uid is not None and self.options.memory_mib:  # the whole tree's memory, not each process's alone
            self._guard = sandbox.MemoryGuard(uid, self.options.memory_mib * 2**20, self.options.max_processes)
            self.log.memory_guard = self._guard.mechanism
        km = self._kernel_manager(ipcdir, uid)
        env = self._kernel_env(home)
        self.client = self._notebook_client(km)
        # the kernel's own stdout and stderr go nowhere: what it prints reaches the grader only
        # through the capped Jupyter channels
        self.client.start_new_kernel(cwd=str(self.workdir), env=env, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
        self.client.start_new_kernel_client()
        if self._guard is not None:
            self._guard.watch()
        self._call = None
        self._install_harness()

    def _choose_user(self) -> int | None:
        """Probe the isolation, pick the warm parent (first start) and the kernel's user."""
        self.isolation = sandbox.probe(self.options)
        if self._starts == 0:
            self.warm = warm_kernels.parent_for(self.options)
        if self.uid is None and self.isolation.unprivileged_user:
            self.uid = sandbox.new_kernel_uid()
        # with a PID namespace of its own, everything the kernel started dies with it; without, its
        # user's processes are killed when it stops
        self._user_to_end = self.uid if not self.isolation.processes else None
        if self.warm is not None and not self.warm.alive():  # its parent is gone: go on cold
            self.warm, self._folders.workdir = None, None
        return self.uid

    def _kernel_manager(self, ipcdir: Path, uid: int | None) -> SandboxKernelManager:
        """A manager for a kernel forked by the warm parent, or started by the sandbox's command."""
        connection_file = ipcdir / "connection.json"
        km = SandboxKernelManager(kernel_name=self.options.kernel_name, transport="ipc", ip=str(ipcdir / "kernel"),
                                  connection_file=str(connection_file), client_factory=ReadyClient)
        if self.warm is not None:
            km.warm_provisioner = warm_kernels.WarmProvisioner.for_session(self.warm, self.workdir.parent, ipcdir.name,
                                                                           uid)
        else:
            cmd = sandbox.command(self.options, self.isolation, uid=uid, workdir=self.workdir, ipcdir=ipcdir,
                                  connection_file=connection_file)
            km.sandbox_command = self._guard.wrap(cmd) if self._guard is not None else cmd
            km.kernel_uid = uid
        # the grader connects before the kernel has bound its sockets: retry every 10 ms, not 100.
        # (No ZMQ_MAXMSGSIZE: a SUB socket that refuses a message never reconnects, and IOPub
        # would be lost for the rest of the notebook. A message is received whole, at most what
        # the kernel's address space can build, and dropped by the output cap.)
        km.socket_options = {zmq.RECONNECT_IVL: 10}
        return km

    def _kernel_env(self, home: Path) -> dict[str, str]:
        env = sandbox.kernel_env()
        if not self.isolation.filesystem:  # no private /tmp: a fresh home in the session folder
            env.update(HOME=str(home), MPLCONFIGDIR=str(home / ".matplotlib"), IPYTHONDIR=str(home / ".ipython"),
                       JUPYTER_CONFIG_DIR=str(home / ".jupyter"), JUPYTER_RUNTIME_DIR=str(home / ".jupyter" / "runtime"))
        return env

    def _notebook_client(self, km: SandboxKernelManager) -> CappedClient:
        client = CappedClient(
            self.nb,
            km=km,
            kernel_name=self.options.kernel_name,
            timeout=int(self.options.cell_timeout),
            allow_errors=True,
            interrupt_on_timeout=False,
            shutdown_kernel="immediate",
            startup_timeout=60,
            resources={"metadata": {"path": str(self.workdir)}},
        )
        client.max_output_bytes = self.options.max_output_bytes
        client.max_result_bytes = self.options.max_value_bytes + 100_000  # a result's JSON around its value
        client.result_mime = MIME
        client.grader_cells_from = len(self.nb.cells)  # the grader's own cells go past the notebook's
        return client

    def stop(self) -> None:
        """Stop the kernel, then everything it left: its cgroup, its user's processes and files."""
        guard, self._guard = self._guard, None
        if guard is not None:
            guard.stop()  # stopping the kernel is not its memory running out
        if self.client is not None:
            cleanup_kernel(self.client)
        self.client = None
        if guard is not None:  # and every process of its tree, in its cgroup
            guard.close()
            self.log.memory_killed |= guard.tripped
        if self._user_to_end is not None:  # and whatever the kernel left running (no PID namespace)
            sandbox.end_user_processes(self._user_to_end)
            if not self.isolation.filesystem:  # and what it left in the machine's shared places
                sandbox.remove_user_leftovers(self._user_to_end)

    def close(self) -> None:
        """Stop the kernel and remove the session's folders."""
        self.stop()
        self._folders.remove()

    def __enter__(self) -> Session:
        """The session, its kernel started; closed (kernel stopped, folders removed) on leaving.

        Raises :class:`KernelStartFailed` when no kernel starts (an infrastructure failure).
        """
        try:
            self.start()
        except BaseException as exc:
            self.close()
            if isinstance(exc, Exception):
                raise KernelStartFailed(f"could not start a kernel ({self.options.kernel_name}): {exc}") from exc
            raise
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def restart(self) -> None:
        self.log.restarts += 1
        self.stop()
        self.start()

    # --- the notebook ----------------------------------------------------------------------

    def run_notebook(self) -> None:
        """Run every code cell in order, but those the run does not need and those that killed an
        earlier kernel.

        One run has ``Options.notebook_seconds`` for the notebook's cells: a cell gets at most
        what is left of it, and once it is spent the remaining cells are skipped (in later runs
        too) and recorded in ``log.cells_over_budget``.

        Raises ``KernelLost`` when the kernel dies or cannot be brought back from a timeout;
        the caller restarts and runs again (the offending cell is then skipped).
        """
        start = time.perf_counter()
        client = self.client
        assert client is not None
        budget = self.options.notebook_seconds
        try:
            for index, cell in enumerate(self.nb.cells):
                if cell.cell_type != "code" or index in self.skip:
                    continue
                left = budget - (time.perf_counter() - start)
                if left <= 0:
                    self.skip.add(index)
                    self.log.cells_over_budget.append(index)
                    continue
                client.timeout = max(1, min(int(self.options.cell_timeout), math.ceil(left)))
                self._run_cell(client, cell, index)
        finally:
            client.timeout = int(self.options.cell_timeout)
            self.log.seconds += time.perf_counter() - start

    def _run_cell(self, client, cell, index: int) -> None:
        try:
            client.execute_cell(cell, index)
            self.log.cells_run += 1
            if any(o.get("output_type") == "error" for o in cell.get("outputs", [])) and not _is_check(cell):
                self.log.cells_raised.append(index)
        except CellTimeoutError:
            self.log.cells_timed_out.append(index)
            if not self._interrupt():
                self.skip.add(index)
                raise KernelLost("a cell ran past the cell timeout and the kernel did not respond", index) from None
        except DeadKernelError:
            self.skip.add(index)
            self.log.cells_killed_kernel.append(index)
            raise KernelLost("the kernel died while running a cell", index) from None
        except Exception as exc:  # noqa: BLE001 - e.g. a forged, badly signed message
            self.skip.add(index)
            self.log.cells_killed_kernel.append(index)
            raise KernelLost(f"the kernel sent something that cannot be read ({type(exc).__name__})", index) from None
        finally:
            cell.outputs = []  # the grader reads values, never outputs
            self.log.output_dropped |= client.output_dropped

    def _interrupt(self) -> bool:
        """Interrupt the kernel and see whether it answers again within a few seconds."""
        assert self.client is not None
        try:
            run_sync(self.client.km.interrupt_kernel)()
            probe = _cell("pass")
            saved = self.client.timeout
            self.client.timeout = 5
            try:
                self._execute_extra(probe)
            finally:
                self.client.timeout = saved
            return True
        except Exception:  # noqa: BLE001 - whatever went wrong, the kernel is not answering as it should
            return False

    # --- calls -----------------------------------------------------------------------------

    def call(self, name: str, cases: list[dict], first: int = 0) -> list[dict]:
        """Call the student's ``name`` on ``cases[first:]``; one result dict per case reached.

        A case that hangs past its timeout in a way the kernel cannot stop, or that kills the
        kernel, ends the list early: its result is the last one, with status ``timeout`` or
        ``kernel_died``, and the caller restarts the kernel to go on with the next case.
        """
        assert self.client is not None
        if self._call is None:
            raise KernelLost("the harness is not installed")
        cell = _cell(f"{self._call}({name!r}, {json.dumps(json.dumps(cases))}, {first})")
        saved = self.client.timeout
        self.client.timeout = int(self.options.call_timeout * (len(cases) - first) + 10)
        self.client.expect_results(len(cases) - first)
        lost = None
        try:
            self._execute_extra(cell)
        except CellTimeoutError:
            lost = "timeout"
        except DeadKernelError:
            lost = "kernel_died"
        except Exception:  # noqa: BLE001 - e.g. a forged, badly signed message
            lost = "bad_output"
        finally:
            self.client.timeout = saved
            self.client.expect_results(0)
            self.log.output_dropped |= self.client.output_dropped
        results = _results(cell)
        if lost is not None:
            raise self._lost(lost, results, len(cases), first)
        return results

    def _lost(self, lost: str, results: list[dict], count: int, first: int) -> KernelLost:
        """The ``KernelLost`` of a call that ended early, carrying ``results`` and, when a case
        was left without one, the first such case's result with status ``lost``."""
        seen = {r["index"] for r in results}
        reached = next((i for i in range(first, count) if i not in seen), count)
        if reached < count:
            message = {"timeout": f"the call did not return within {self.options.call_timeout:g} s and could not be stopped",
                       "kernel_died": "the kernel died during this call",
                       "bad_output": "the kernel sent a message that cannot be read"}[lost]
            results.append({"index": reached, "status": lost, "message": message})
        error = KernelLost(lost)
        error.results = results  # type: ignore[attr-defined]
        return error

    def _install_harness(self) -> None:
        """Send the harness in before the notebook runs, so that it holds the real json, signal and
        display functions whatever the student's code later does to those modules."""
        name = f"_jgrade_call_{secrets.token_hex(6)}"
        install = _cell(
            # exec'd from one string: IPython's input transformers would take 0.1 s over the source itself
            f"exec(compile({HARNESS!r}, 'jgrade_harness', 'exec'))\n"
            + f"{name} = __jgrade_install({MIME!r}, {self.options.max_value_bytes}, {self.options.call_timeout})\n"
            + "del __jgrade_install\n"
            # the grader drops every output, so a figure is never turned into an image
            + "get_ipython().config.InlineBackend.figure_formats = set()\n"
        )
        self._execute_extra(install)
        self._call = name

    def _execute_extra(self, cell) -> None:
        """Run a cell that is not the student's. nbclient stores an executed cell back at its
        index in the notebook, so it gets an index of its own, past the end, removed after."""
        assert self.client is not None
        self.nb.cells.append(cell)
        try:
            self.client.execute_cell(cell, len(self.nb.cells) - 1)
        finally:
            self.nb.cells.pop()


def call_in_process(funcs: dict, name: str, wire: list[dict], *, max_value_bytes: int,
                    call_timeout: float) -> list[dict]:
    """Run the very harness that goes into kernels, here, with ``funcs`` as its user namespace.

    For code the grader trusts (the known-wrong answers, in ``validate`` and the tests): the
    values cross the same JSON boundary as in grading, without a kernel.
    """

    class _IPython:
        def __init__(self):
            self.sent, self.display_pub, self.user_ns = [], self, dict(funcs)

        def publish(self, data, metadata=None):
            payload = data[MIME]
            self.sent.append(json.loads(payload) if isinstance(payload, str) else payload)

    ip = _IPython()
    ns = {"get_ipython": lambda: ip}
    exec(compile(HARNESS, "kernel_harness", "exec"), ns)  # noqa: S102 - our own harness source
    ns["__jgrade_install"](MIME, max_value_bytes, call_timeout)(name, json.dumps(wire), 0)
    return ip.sent


def _results(cell) -> list[dict]:
    out = []
    for o in cell.get("outputs", []):
        data = o.get("data", {}) if o.get("output_type") in ("display_data", "execute_result") else {}
        if MIME in data:
            payload = data[MIME]
            if isinstance(payload, str):
                try:
                    payload = json.loads(payload)
                except (ValueError, RecursionError):  # a forged result nested too deep to parse
                    continue
            if isinstance(payload, dict) and isinstance(payload.get("index"), int) \
                    and not isinstance(payload.get("index"), bool):
                out.append(payload)
    # keep the first result per index, in order
    seen, ordered = set(), []
    for r in out:
        if r["index"] not in seen:
            seen.add(r["index"])
            ordered.append(r)
    return ordered


def _is_check(cell) -> bool:
    """Whether ``cell`` is a public check cell, whose error is the check's verdict (the grader
    judges the same function on its own cases), not a problem of the run."""
    meta = cell.get("metadata", {}).get("jacobian", {})
    return isinstance(meta, dict) and meta.get("role") == "check"


def _cell(source: str):
    """A code cell of the grader's own: built as ``new_code_cell`` builds it, without validating
    it against the notebook schema (a jsonschema pass of 0.6 ms, a fifth of the cell's round trip)."""
    from nbformat import NotebookNode

    return NotebookNode(cell_type="code", id=secrets.token_hex(4), metadata=NotebookNode(), execution_count=None,
                        source=source, outputs=[])
