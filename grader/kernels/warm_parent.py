"""The warm parent: runs inside the sandbox, imports the notebooks' libraries once, forks kernels.

This file is not imported by the grader. ``warm.py`` sends its source to the kernel environment's
Python (``python -c``) inside bubblewrap, as root without network, holding a folder of session
folders at ``/jgrade``. It imports numpy, sympy, matplotlib and ipykernel and then holds nothing
else: no reference, no secret, no student's data (a request names a session folder and carries a
kernel's connection details, nothing more).

For each kernel it forks three processes::

    warm parent ─ monitor ──(new mount, PID, network, IPC and UTS namespaces)── init (PID 1) ─ kernel

* the **monitor** stays in the parent's namespaces, forwards signals to init, and exits with the
  kernel's status, so that the warm parent can report it; it dies with the warm parent;
* **init** mounts a fresh ``/proc``, ``/tmp`` and ``/dev/shm`` (tmpfs of ``tmp_mib`` each), binds the session's work and socket folders
  into ``/tmp``, detaches ``/jgrade`` (other sessions' folders are then out of reach), brings up
  the loopback interface, forwards signals to the kernel and exits when it does, which kills
  every process the kernel left behind;
* the **kernel** closes every inherited descriptor, sets its rlimits, drops every capability,
  becomes the session's unprivileged user with ``no_new_privs``, reseeds its random generators
  and starts ``ipykernel`` exactly as ``ipykernel_launcher`` would.

Each of the three dies with the one before it (a death signal), and the whole sandbox dies with
its grader (``sandbox.tether``); the warm parent ends by itself when its input closes. Its one
argument, which it ignores, names its folder of session folders on the grader's side, so that
``ps`` shows whose every process of the sandbox is.

Requests and replies are JSON lines on stdin and stdout::

    {"op": "spawn", "session": "s-1a2b", "ipc": "ipc-0", "connection": {...}, "uid": 2001234,
     "limits": {"as": 2147483648, ...}, "mode": "kernel"}   ->  {"ok": true, "pid": 12}
    {"op": "poll", "pid": 12}                                 ->  {"ok": true, "code": null}
    {"op": "signal", "pid": 12, "signal": 2}                  ->  {"ok": true}
    {"op": "forget", "pid": 12}                               ->  {"ok": true}

``mode`` ``"selftest"`` does everything but start the kernel, and writes ``selftest`` into the
work folder instead.
"""

import ctypes
import gc
import json
import os
import signal
import sys
import threading

WORK = "/tmp/submission"
IPC = "/tmp/.jgrade-ipc"
HOME = "/tmp/home"
SESSIONS = "/jgrade"
OLD_TMP = "/jgrade-tmp"  # where the parent's /tmp is seen for a moment, while a kernel's is made

CLONE_NEWNS, CLONE_NEWUTS, CLONE_NEWIPC = 0x00020000, 0x04000000, 0x08000000
CLONE_NEWPID, CLONE_NEWNET = 0x20000000, 0x40000000
MS_RDONLY, MS_NOSUID, MS_NODEV, MS_NOEXEC, MS_REMOUNT = 1, 2, 4, 8, 32
MS_BIND, MS_REC, MS_PRIVATE = 4096, 16384, 1 << 18
MNT_DETACH = 2
PR_SET_PDEATHSIG, PR_CAPBSET_DROP, PR_SET_NO_NEW_PRIVS = 1, 24, 38
FORWARDED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1, signal.SIGUSR2)
RLIMITS = {"as": "RLIMIT_AS", "nproc": "RLIMIT_NPROC", "fsize": "RLIMIT_FSIZE", "nofile": "RLIMIT_NOFILE",
           "cpu": "RLIMIT_CPU", "core": "RLIMIT_CORE"}

libc = ctypes.CDLL(None, use_errno=True)


def _check(result, what):
    if result != 0:
        err = ctypes.get_errno()
        raise OSError(err, f"{what}: {os.strerror(err)}")


def _mount(source, target, fstype, flags, data=None):
    _check(libc.mount(source.encode(), target.encode(), fstype.encode() if fstype else None, flags,
                      data.encode() if data else None), f"mount {target}")


# --- the kernel ------------------------------------------------------------------------------


def _kernel(req):
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    for s in FORWARDED:
        signal.signal(s, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    devnull = os.open("/dev/null", os.O_RDWR)
    for fd in (0, 1, 2):
        os.dup2(devnull, fd)
    os.closerange(3, 65536)
    import resource

    for key, name in RLIMITS.items():
        if key in req["limits"]:
            value = int(req["limits"][key])
            resource.setrlimit(getattr(resource, name), (value, value))
    uid = req.get("uid")
    if uid is not None:
        for cap in range(64):
            if libc.prctl(PR_CAPBSET_DROP, cap, 0, 0, 0) != 0:
                break  # past the last capability this kernel knows
        os.setgroups([])
        os.setresgid(uid, uid, uid)
        os.setresuid(uid, uid, uid)
    _check(libc.prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0), "no_new_privs")
    os.chdir(WORK)
    import random

    random.seed()
    if "numpy" in sys.modules:
        sys.modules["numpy"].random.seed()
    if req.get("mode") == "selftest":
        status = open("/proc/self/status").read()
        caps = [line.split()[1] for line in status.splitlines() if line.startswith("CapEff")]
        with open("selftest", "w") as f:
            json.dump({"uid": os.getuid(), "pid": os.getpid(), "caps": caps,
                       "sessions": os.listdir(SESSIONS) if os.path.isdir(SESSIONS) else [],
                       "old_tmp": os.listdir(OLD_TMP) if os.path.isdir(OLD_TMP) else [],
                       "python": os.access(sys.executable, os.X_OK) and os.path.isdir(sys.prefix),
                       "tmp": sorted(os.listdir("/tmp"))}, f)
        os._exit(0)
    connection = os.path.join(HOME, ".jgrade-kernel.json")
    fd = os.open(connection, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        json.dump(req["connection"], f)
    if sys.path and sys.path[0] in ("", "."):
        del sys.path[0]  # as ipykernel_launcher does: the work folder is not a package root
    argv = ["-f", connection, *req.get("arguments", ())]
    sys.argv = ["ipykernel_launcher", *argv]
    try:
        from ipykernel import kernelapp

        kernelapp.launch_new_instance(argv=argv)
    finally:
        os._exit(0)


# --- init, PID 1 of the kernel's namespaces ------------------------------------------------


def _loopback_up():
    import fcntl
    import socket
    import struct

    SIOCGIFFLAGS, SIOCSIFFLAGS, IFF_UP = 0x8913, 0x8914, 0x1
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        flags = struct.unpack("16sH", fcntl.ioctl(s, SIOCGIFFLAGS, struct.pack("16sH", b"lo", 0)))[1]
        fcntl.ioctl(s, SIOCSIFFLAGS, struct.pack("16sH", b"lo", flags | IFF_UP))


def _init(req):
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    session = os.path.join(SESSIONS, req["session"])
    _mount("none", "/", None, MS_REC | MS_PRIVATE)
    _mount("proc", "/proc", "proc", MS_NOSUID | MS_NODEV | MS_NOEXEC)
    # a fresh /tmp, keeping what the parent's sandbox bound under it (a kernel environment that
    # lives in /tmp, say), read-only as it was
    keep = [p for p in req.get("keep_in_tmp", ()) if os.path.isdir(p)]
    if keep:
        _mount("/tmp", OLD_TMP, None, MS_BIND | MS_REC)
    _mount("tmpfs", "/tmp", "tmpfs", MS_NOSUID | MS_NODEV, f"mode=1777,size={int(req['tmp_mib'])}m,nr_inodes=65536")
    for path in keep:
        os.makedirs(path, mode=0o755, exist_ok=True)
        _mount(OLD_TMP + path[len("/tmp"):], path, None, MS_BIND | MS_REC)
        _mount("none", path, None, MS_REMOUNT | MS_BIND | MS_RDONLY)
    if keep:
        _check(libc.umount2(OLD_TMP.encode(), MNT_DETACH), "detach the parent's /tmp")
    # a /dev/shm of its own too, as small as /tmp (the parent's is shared by every kernel it forks)
    _mount("tmpfs", "/dev/shm", "tmpfs", MS_NOSUID | MS_NODEV, f"mode=1777,size={int(req['tmp_mib'])}m,nr_inodes=65536")
    for path in (WORK, IPC, HOME):
        os.mkdir(path)
    os.chmod(HOME, 0o777)
    _mount(os.path.join(session, "work"), WORK, None, MS_BIND)
    _mount(os.path.join(session, req["ipc"]), IPC, None, MS_BIND)
    _check(libc.umount2(SESSIONS.encode(), MNT_DETACH), "detach the session folders")
    _loopback_up()
    libc.sethostname(b"jgrade", 6)
    kernel = os.fork()
    if kernel == 0:
        _kernel(req)

    def forward(signum, _frame):
        try:
            os.kill(kernel, signum)
        except OSError:
            pass

    for s in FORWARDED:
        signal.signal(s, forward)
    while True:  # reap everything; leave when the kernel is gone (the namespace dies with us)
        try:
            pid, status = os.waitpid(-1, 0)
        except ChildProcessError:
            os._exit(0)
        if pid == kernel:
            os._exit(_exit_code(status))


# --- the monitor ---------------------------------------------------------------------------


def _monitor(req, reply_fds, parent):
    # dies with the warm parent (checked after arming: the parent may have gone just before)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(73)
    for fd in reply_fds:
        os.close(fd)
    devnull = os.open("/dev/null", os.O_RDWR)
    for fd in (0, 1):
        os.dup2(devnull, fd)
    target = []

    def forward(signum, _frame):
        if target:
            try:
                os.kill(target[0], signum)
            except OSError:
                pass

    for s in FORWARDED:
        signal.signal(s, forward)
    try:
        _check(libc.unshare(CLONE_NEWNS | CLONE_NEWPID | CLONE_NEWNET | CLONE_NEWIPC | CLONE_NEWUTS), "unshare")
        child = os.fork()
        if child == 0:
            try:
                _init(req)
            except BaseException as exc:  # noqa: BLE001 - told through the exit status and the work folder
                _tell(req, f"{type(exc).__name__}: {exc}")
                os._exit(71)
        target.append(child)
    except BaseException as exc:  # noqa: BLE001
        _tell(req, f"{type(exc).__name__}: {exc}")
        os._exit(70)
    while True:
        try:
            _, status = os.waitpid(child, 0)
            os._exit(_exit_code(status))
        except ChildProcessError:
            os._exit(72)


def _tell(req, text):
    """Leave why a kernel could not start where the grader finds it (its session folder)."""
    try:
        path = os.path.join(SESSIONS, req["session"], "spawn-error")
        if not os.path.isdir(os.path.dirname(path)):
            path = os.path.join(WORK, "spawn-error")
        with open(path, "w") as f:
            f.write(text)
    except OSError:
        pass


def _exit_code(status):
    code = os.waitstatus_to_exitcode(status)
    return 128 - code if code < 0 else code & 0xFF


# --- the warm parent -----------------------------------------------------------------------


def _warm_up():
    import importlib

    loaded = []
    for name in ("numpy", "numpy.random", "sympy", "matplotlib", "matplotlib.pyplot", "matplotlib_inline.backend_inline",
                 "IPython", "IPython.core.debugger", "IPython.core.completerlib", "IPython.core.oinspect",
                 "IPython.extensions.storemagic", "ipykernel.kernelapp", "ipykernel.ipkernel", "ipykernel.zmqshell",
                 "ipykernel.debugger", "zmq", "tornado.ioloop", "tornado.platform.asyncio", "jupyter_client.session",
                 "sqlite3", "pdb", "faulthandler", "secrets"):
        try:
            importlib.import_module(name)
            loaded.append(name)
        except Exception:  # noqa: BLE001 - a missing library is imported by the notebook, as usual
            pass
    return loaded


def main():
    loaded = _warm_up()
    # what is imported now is shared with every kernel until written to; keep the kernels'
    # garbage collector off it, or each collection would touch (and so copy) all of its pages
    gc.collect()
    gc.freeze()
    running, exited = set(), {}
    out = sys.stdout.fileno()

    def send(obj):
        os.write(out, (json.dumps(obj) + "\n").encode())

    def reap():
        while True:
            try:
                pid, status = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                return
            if pid == 0:
                return
            running.discard(pid)
            exited[pid] = _exit_code(status)

    # forking is only safe from a single thread
    send({"ready": threading.active_count() == 1, "threads": threading.active_count(), "loaded": loaded})
    for line in sys.stdin:
        try:
            req = json.loads(line)
            op = req.get("op")
            reap()
            if op == "spawn":
                me = os.getpid()
                pid = os.fork()
                if pid == 0:
                    _monitor(req, (out, sys.stdin.fileno()), me)
                running.add(pid)
                send({"ok": True, "pid": pid})
            elif op == "poll":  # null while it runs; its status once it has exited, until forgotten
                pid = int(req["pid"])
                send({"ok": True, "code": None if pid in running else exited.get(pid, -1)})
            elif op == "forget":
                exited.pop(int(req["pid"]), None)
                send({"ok": True})
            elif op == "signal":
                try:
                    os.kill(int(req["pid"]), int(req["signal"]))
                except ProcessLookupError:
                    pass
                send({"ok": True})
            else:
                send({"ok": False, "error": f"unknown request {op!r}"})
            del req
        except Exception as exc:  # noqa: BLE001 - a bad request is answered, the parent goes on
            send({"ok": False, "error": f"{type(exc).__name__}: {exc}"})


if __name__ == "__main__":
    main()
