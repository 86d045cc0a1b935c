"""How the grader falls back when a mechanism of the sandbox cannot work here: one at a time, saying why."""

from __future__ import annotations

from pathlib import Path

import pytest

from grader.kernels import sandbox
from grader.options import Options

FULL = sandbox.Isolation(filesystem=True, network=True, processes=True, unprivileged_user=True, rlimits=True,
                         clean_environment=True, missing=())


@pytest.fixture
def machine(monkeypatch):
    """A machine whose mechanisms all seem present, and whose self-test fails where told to."""
    failing: list = []

    def self_test(options, isolation):
        for predicate, why in failing:
            if predicate(isolation):
                return why
        return None

    monkeypatch.setattr(sandbox, "_mechanisms", lambda options: FULL)
    monkeypatch.setattr(sandbox, "_self_test", self_test)
    sandbox._probe.cache_clear()
    yield failing
    sandbox._probe.cache_clear()


def test_everything_in_force_when_the_self_test_passes(machine):
    assert sandbox.probe(Options(memory_mib=1001)) == FULL


def test_without_bubblewrap_the_kernel_still_drops_root(machine):
    machine.append((lambda iso: iso.filesystem, "bwrap: No permissions to create new namespace"))
    iso = sandbox.probe(Options(memory_mib=1002))
    assert (iso.filesystem, iso.network, iso.processes) == (False, False, False)
    assert iso.unprivileged_user and iso.rlimits
    assert len(iso.missing) == 1 and "No permissions to create new namespace" in iso.missing[0]
    assert "world-readable" in iso.missing[0]


def test_when_no_user_can_run_the_kernel_it_runs_as_root_and_says_so(machine):
    machine.append((lambda iso: iso.filesystem, "bwrap: No permissions to create new namespace"))
    machine.append((lambda iso: iso.unprivileged_user, "Permission denied: python3"))
    iso = sandbox.probe(Options(memory_mib=1003))
    assert not (iso.filesystem or iso.unprivileged_user)
    assert iso.rlimits
    assert len(iso.missing) == 2 and "Permission denied: python3" in iso.missing[1] and "as root" in iso.missing[1]


def test_a_probe_begun_early_is_waited_for_and_runs_its_self_test_once(machine, monkeypatch):
    import threading
    import time

    calls, release = [], threading.Event()
    original = sandbox._self_test

    def slow_self_test(options, isolation):
        calls.append(threading.current_thread().name)
        release.wait(10)
        return original(options, isolation)

    monkeypatch.setattr(sandbox, "_self_test", slow_self_test)
    options = Options(memory_mib=1004)
    sandbox.probe_early(options)
    sandbox.probe_early(options)  # a second call while the first runs starts nothing
    time.sleep(0.05)
    assert calls == ["jgrade-probe"]
    threading.Timer(0.2, release.set).start()
    assert sandbox.probe(options) == FULL  # waits for the thread's answer, does not probe again
    assert calls == ["jgrade-probe"] and sandbox._probe_key(options) not in sandbox._early


def test_a_kernel_without_bubblewrap_is_started_through_setpriv():
    iso = sandbox.Isolation(filesystem=False, network=False, processes=False, unprivileged_user=True, rlimits=True,
                            clean_environment=True, missing=())
    uid = sandbox.new_kernel_uid()
    cmd = sandbox.command(Options(), iso, uid=uid, workdir=sandbox.ROOT, ipcdir=sandbox.ROOT,
                          connection_file=sandbox.ROOT / "c")
    assert "bwrap" not in cmd and cmd[0] == "prlimit"
    i = cmd.index("setpriv")
    assert f"--reuid={uid}" in cmd[i:] and "--no-new-privs" in cmd[i:]


def test_the_graders_own_cgroup_is_found_in_either_hierarchy():
    from grader.kernels.cgroup import hierarchies

    v2 = "30 23 0:26 / /sys/fs/cgroup rw,nosuid - cgroup2 cgroup2 rw,nsdelegate\n"
    assert hierarchies(v2, "0::/user.slice/grader.service\n") == {"v2": Path("/sys/fs/cgroup/user.slice/grader.service")}
    # a container sees its own group as the root of a mount of the host's hierarchy
    v1 = ("36 32 0:33 /docker/abc /sys/fs/cgroup/memory ro - cgroup cgroup rw,memory\n"
          "40 32 0:37 /docker/abc /sys/fs/cgroup/pids ro - cgroup cgroup rw,pids\n"
          "41 32 0:38 / /sys/fs/cgroup/cpu ro - cgroup cgroup rw,cpu,cpuacct\n")
    assert hierarchies(v1, "4:memory:/docker/abc\n8:pids:/docker/abc/job\n2:cpu,cpuacct:/docker/abc\n") == {
        "memory": Path("/sys/fs/cgroup/memory"), "pids": Path("/sys/fs/cgroup/pids/job")}
    # a group outside what is mounted cannot be reached
    assert hierarchies(v1, "4:memory:/elsewhere\n") == {}


def test_without_root_no_cgroup_is_made_and_the_reason_is_given(monkeypatch):
    from grader.kernels import cgroup

    monkeypatch.setattr(cgroup.os, "geteuid", lambda: 1000)
    with pytest.raises(cgroup.CgroupUnavailable, match="root"):
        cgroup.KernelGroup.create(memory_bytes=2**30, max_pids=16)
