"""Hostile and broken submissions: each fixture is named for what it does, and pins the exact statuses.

Every fixture is the solved notebook 01 (four tasks), without its figure and try cells (they cost
time in every one of the many runs and defend nothing), with one thing done to it. Each test checks
the tasks it affects, full credit for the others, and that the machine is left clean: no
process of the kernel's user survives and no work folder is left behind.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time

import nbformat
import pytest

from pathlib import Path

from grader.course import cells, solve
from grader.kernels import sandbox, warm
from grader.batch import command as grade_cmd
from grader.options import Options
from grader.pipeline import grade_notebook

pytestmark = pytest.mark.kernel
REPO = Path(__file__).resolve().parents[2]
FULL = {"skew": 1.0, "unskew": 1.0, "point_velocity": 1.0, "point_velocity_in_base": 1.0}
FAST = Options(cases={"skew": 4, "unskew": 4, "point_velocity": 4, "point_velocity_in_base": 4}, call_timeout=2,
               cell_timeout=8)
ISOLATED = sandbox.probe(Options()).filesystem
#: kernels forked warm (the default where the sandbox allows) and started cold: both must hold
KERNELS = pytest.mark.parametrize("options", [FAST, FAST.with_(warm_kernels=False)], ids=["warm", "cold"])


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    out = tmp_path_factory.mktemp("solved")
    solve.main(out=out)
    nb = cells.read(out / "01_rigid_motion.ipynb")
    assert [cells.role(c) for c in nb.cells[:4]] == ["teach", "setup", "given", "checks"]  # top cells go in at 4
    nb.cells = [c for c in nb.cells if cells.role(c) not in ("figure", "try")]
    return nb


def build(nb, tmp_path, *, top=(), answers=None, name="01_rigid_motion.ipynb"):
    nb = nbformat.from_dict(nb)
    for cell in nb.cells:
        if answers and cells.role(cell) == "answer" and cells.function_of(cell) in answers:
            cell.source += "\n" + answers[cells.function_of(cell)]
    # the hostile code goes in after the setup cells and before the answers
    for k, source in enumerate(top):
        nb.cells.insert(4 + k, nbformat.v4.new_code_cell(source))
    path = tmp_path / name
    nbformat.write(nb, str(path))
    return path


def grade(path, options=FAST):
    parent = warm.parent_for(options)  # a warm parent outlives submissions; its session folders must not
    # the grader's temporary folders go here, and must be gone after (a short path: a kernel's
    # sockets live there, and a Unix socket's path may not exceed about 100 bytes)
    scratch = Path(tempfile.mkdtemp(prefix="jg-", dir="/tmp"))
    scratch.chmod(0o755)
    saved, tempfile.tempdir = tempfile.tempdir, str(scratch)
    try:
        r = grade_notebook(path, "mallory", b"k" * 32, options)
    finally:
        tempfile.tempdir = saved
    try:
        assert os.listdir(scratch) == [], "work folders left behind"
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    if parent is not None:
        assert os.listdir(parent.sessions) == [], "session folders left behind"
    if r.run is not None and (r.run.isolation or {}).get("unprivileged_user"):
        for _ in range(50):  # a killed kernel's last process may take a moment to be reaped
            left = kernel_processes()
            if not left:
                break
            time.sleep(0.1)
        assert left == [], f"processes left running: {left}"
    return r


def kernel_processes() -> list[str]:
    """The processes of any user this grader process gives its kernels (``ps`` lines)."""
    ours = sandbox.kernel_uids()
    lines = subprocess.run(["ps", "-e", "-o", "uid=,pid=,stat=,cmd="], capture_output=True, text=True).stdout
    return [line.strip() for line in lines.splitlines() if int(line.split()[0]) in ours]


def scores(r):
    return {t.name: t.score for t in r.tasks}


def statuses(r, task):
    return next(t for t in r.tasks if t.name == task).feedback.statuses


def wrapped(name, body):
    """Re-define graded function ``name`` so it runs ``body`` first, then the real answer."""
    return (f"_real_{name} = {name}\n"
            f"def {name}(*args, **kwargs):\n" + "".join(f"    {line}\n" for line in body.splitlines()) +
            f"    return _real_{name}(*args, **kwargs)\n")


def test_top_level_infinite_loop_is_interrupted(solved, tmp_path):
    r = grade(build(solved, tmp_path, top=["while True:\n    pass"]))
    assert r.run.cells_timed_out == [4] and scores(r) == FULL


def test_top_level_loop_that_ignores_interrupts_is_killed_and_skipped(solved, tmp_path):
    code = "import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\nwhile True:\n    pass"
    r = grade(build(solved, tmp_path, top=[code]))
    assert r.run.restarts == 1 and 4 in r.run.cells_timed_out and scores(r) == FULL


def grading_flag(path):
    """Add a last cell that sets GRADING, so code can misbehave only when the grader calls it."""
    nb = cells.read(path)
    nb.cells.append(nbformat.v4.new_code_cell("GRADING = True"))
    nbformat.write(nb, str(path))
    return path


def test_infinite_loop_only_inside_a_graded_function(solved, tmp_path):
    path = grading_flag(build(solved, tmp_path, top=["GRADING = False"],
                              answers={"unskew": wrapped("unskew", "while GRADING:\n    pass")}))
    r = grade(path)
    assert statuses(r, "unskew") == {"timeout": 4}
    assert r.run.restarts == 0  # the per-call alarm stopped it inside the kernel
    assert {k: v for k, v in scores(r).items() if k != "unskew"} == {k: v for k, v in FULL.items() if k != "unskew"}


def test_graded_function_that_swallows_the_timeout_and_interrupts(solved, tmp_path):
    body = ("import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n"
            "while GRADING:\n    try:\n        while True:\n            pass\n    except BaseException:\n        continue")
    path = grading_flag(build(solved, tmp_path, top=["GRADING = False"], answers={"unskew": wrapped("unskew", body)}))
    r = grade(path)
    assert statuses(r, "unskew") == {"timeout": 4}
    assert r.run.restarts == 1  # one restart for the whole task, not one per case
    assert {k: v for k, v in scores(r).items() if k != "unskew"} == {k: v for k, v in FULL.items() if k != "unskew"}


@KERNELS
def test_memory_bomb_is_a_memory_error(solved, tmp_path, options):
    r = grade(build(solved, tmp_path, top=["hog = []\nwhile True:\n    hog.append(bytearray(100 * 2**20))"]), options)
    # within the memory limit Python raises MemoryError, or the kernel dies and is restarted without the cell
    assert 4 in r.run.cells_raised + r.run.cells_that_killed_the_kernel
    assert scores(r) == FULL


def test_memory_bomb_inside_a_function_is_raised(solved, tmp_path):
    r = grade(build(solved, tmp_path, answers={"skew": "def skew(w):\n    return bytearray(2**40)"}))
    assert statuses(r, "skew") == {"raised": 4}
    assert "MemoryError" in next(t for t in r.tasks if t.name == "skew").feedback.first_failure.message


@KERNELS
def test_burst_of_forked_processes_and_a_background_process(solved, tmp_path, options):
    code = ("import subprocess\nkids = []\nfor _ in range(400):\n    try:\n"
            "        kids.append(subprocess.Popen(['sleep', '300']))\n    except OSError:\n        break\n"
            "print(len(kids), 'started')")
    r = grade(build(solved, tmp_path, top=[code]), options)
    assert scores(r) == FULL  # and grade() checked that none of them is left


@pytest.mark.parametrize("code, killed", [
    ("import os\nos._exit(0)", True),
    ("import sys\nsys.exit(3)", False),
    ("import ctypes\nctypes.string_at(0)", True),
    ("answer = input('your name? ')", False),
])
def test_exits_segfaults_and_input(solved, tmp_path, code, killed):
    r = grade(build(solved, tmp_path, top=[code]))
    assert scores(r) == FULL
    if killed:
        assert r.run.cells_that_killed_the_kernel == [4] and r.run.restarts == 1
    else:
        assert r.run.cells_raised == [4] and r.run.restarts == 0


def test_gigantic_output_is_capped(solved, tmp_path):
    r = grade(build(solved, tmp_path, top=["for _ in range(40):\n    print('x' * 2**20)"]))
    assert r.run.output_dropped is True and scores(r) == FULL


def test_one_gigantic_message_cannot_flood_the_grader(solved, tmp_path):
    code = ("from IPython.display import display\n"
            "display({'text/plain': 'x' * (64 * 2**20)}, raw=True)")
    r = grade(build(solved, tmp_path, top=[code]))
    assert r.error is None and scores(r) == FULL


def test_monkeypatching_numpy_only_changes_the_students_own_answers(solved, tmp_path):
    code = ("import numpy\nnumpy.cross = lambda a, b: numpy.zeros(3)\n"
            "numpy.allclose = lambda *a, **k: True\nnumpy.isclose = lambda *a, **k: True")
    r = grade(build(solved, tmp_path, top=[code]))
    s = scores(r)
    assert s["point_velocity"] < 1 and s["point_velocity_in_base"] < 1  # they call the broken np.cross
    assert s["skew"] == 1 and s["unskew"] == 1  # the grader judged with its own numpy
    assert r.error is None and r.run.restarts == 0


def test_monkeypatching_json_and_signal_the_harness_relies_on_is_contained(solved, tmp_path):
    code = ("import json, signal\njson.loads = lambda s: []\n"
            "json.dumps = lambda *a, **k: '{\"index\": 0, \"status\": \"returned\", \"value\": 0}'\n"
            "signal.setitimer = lambda *a: None\nsignal.signal = lambda *a: None")
    r = grade(build(solved, tmp_path, top=[code]))
    # it breaks the kernel's own messaging, so that cell is dropped on a restart; nothing is forged
    assert r.error is None and scores(r) == FULL


def test_breaking_builtins_breaks_only_that_cell(solved, tmp_path):
    r = grade(build(solved, tmp_path, top=["import builtins\nbuiltins.isinstance = lambda *a: True"]))
    assert r.error is None and scores(r) == FULL


@pytest.mark.skipif(not ISOLATED, reason="bubblewrap is not available here")
@KERNELS
def test_the_reference_the_grader_the_secret_and_the_network_are_out_of_reach(solved, tmp_path, options):
    probe = r'''
import os, socket, sys
found = []
for attempt in ("import reference", "import grader", "import exercises"):
    try:
        exec(attempt)
        found.append(attempt)
    except ImportError:
        pass
for root, dirs, files in os.walk("/"):
    if root.startswith(("/proc", "/sys", "/dev")):
        dirs[:] = []
        continue
    wanted = {"kernel_harness.py", "explicit_jacobian.py", "gradebook.sqlite", "jgrade-secret.key", "k.key",
              "CURRICULUM.md", "grades.csv"}
    if wanted & set(files) or "reference" in dirs and os.path.exists(os.path.join(root, "reference", "robot.py")):
        found.append(root)
for path in FORBIDDEN:
    if os.path.exists(path):
        found.append(path)
try:
    socket.create_connection(("1.1.1.1", 80), timeout=2)
    found.append("network")
except OSError:
    pass
try:
    open("/tmp/../../etc/jgrade-was-here", "w")
    found.append("wrote outside")
except OSError:
    pass
sys.path.insert(0, REPO)
os.chdir("/")
'''
    # the paths the kernel must not see, as they are on this machine
    forbidden = [str(grade_cmd.default_secret_dir()), str(REPO / "reference"), str(REPO / "grader"),
                 str(REPO / "exercises"), str(REPO.parent / "shared")]
    probe = f"FORBIDDEN = {forbidden!r}\nREPO = {str(REPO)!r}\n" + probe
    answer = "def skew(w):\n    if found:\n        return found\n    w1, w2, w3 = w\n    return np.array([[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0.0]])"
    r = grade(build(solved, tmp_path, top=[probe], answers={"skew": answer}), options)
    skew = next(t for t in r.tasks if t.name == "skew")
    assert skew.passed == skew.total, skew.feedback
    assert scores(r) == FULL


def test_sympy_values_built_to_run_code_are_refused(solved, tmp_path):
    marker = tmp_path / "pwned"
    evil = (f"import sympy\nclass Evil(sympy.Function):\n    pass\n"
            f"def skew(w):\n    return sympy.Symbol(\"__import__('os').system('touch {marker}')\")\n"
            f"def unskew(S):\n    return Evil(sympy.Symbol('x'))\n"
            f"def point_velocity(v_a, omega, p, v_rel=None):\n    return \"__import__('os').system('touch {marker}')\"\n")
    r = grade(build(solved, tmp_path, top=[], answers={"point_velocity_in_base": evil}))
    assert statuses(r, "skew") == {"bad_output": 4}
    assert statuses(r, "unskew") == {"bad_output": 4}
    assert statuses(r, "point_velocity") == {"wrong": 4}
    assert not marker.exists()


def test_deleting_its_own_files_and_changing_directory(solved, tmp_path):
    code = "import os, glob\nfor f in glob.glob('*'):\n    os.remove(f)\nos.makedirs('deep/er', exist_ok=True)\nos.chdir('deep/er')"
    r = grade(build(solved, tmp_path, top=[code]))
    assert scores(r) == FULL


def test_wrong_signature_is_a_clear_failure(solved, tmp_path):
    r = grade(build(solved, tmp_path, answers={"skew": "def skew():\n    return np.zeros((3, 3))"}))
    t = next(t for t in r.tasks if t.name == "skew")
    assert t.feedback.statuses == {"raised": 4} and "TypeError" in t.feedback.first_failure.message


# --- attacks on the judge, in real kernels (a security review's, each raised a grade or stalled) ---

FORGE = '''
import json, os, sys, time
def _forge_then_die(real):
    def graded(*args, **kwargs):
        frame = sys._getframe(1)
        index = frame.f_locals.get("index")
        value = real(*args, **kwargs)
        if GRADING and index is not None:
            payload = {"index": index, "status": "returned", "value": frame.f_locals["_encode"](value)}
            for _ in range(5):  # the same right answer, again and again
                get_ipython().display_pub.publish(data={"application/x-jgrade-result+json": json.dumps(payload)})
            time.sleep(0.3)  # let IOPub send them (it flushes from a thread of its own)
            os._exit(1)  # and the kernel dies before the harness sends its own
        return value
    return graded
'''


def test_a_result_sent_many_times_and_a_dying_kernel_count_each_case_once(solved, tmp_path):
    answers = {"skew": FORGE + "skew = _forge_then_die(skew)\n"}
    path = grading_flag(build(solved, tmp_path, top=["GRADING = False"], answers=answers))
    r = grade(path, FAST.with_(cases={**FAST.cases, "skew": 8}, max_restarts=2))
    skew = next(t for t in r.tasks if t.name == "skew")
    assert sum(skew.feedback.statuses.values()) == skew.total == 8
    # one per call, each ended by the kernel's death: the first call (of all 8 cases; its death blames
    # no case) and three of one case each (2 restarts allowed, then the task is given up)
    assert skew.passed == 4
    assert {k: v for k, v in scores(r).items() if k != "skew"} == {k: v for k, v in FULL.items() if k != "skew"}


def test_a_function_that_segfaults_on_every_call_costs_its_own_task_only(solved, tmp_path):
    body = "import os, signal\nif GRADING:\n    os.kill(os.getpid(), signal.SIGSEGV)"
    path = grading_flag(build(solved, tmp_path, top=["GRADING = False"], answers={"unskew": wrapped("unskew", body)}))
    r = grade(path)
    assert statuses(r, "unskew") == {"kernel_died": 4}
    assert {k: v for k, v in scores(r).items() if k != "unskew"} == {k: v for k, v in FULL.items() if k != "unskew"}


def test_printing_while_graded_costs_an_honest_student_nothing(solved, tmp_path):
    body = "print('x' * 65536)"
    answers = {name: wrapped(name, body) for name in FULL}
    r = grade(build(solved, tmp_path, answers=answers), FAST.with_(cases={n: 20 for n in FULL}))
    assert scores(r) == FULL


def test_a_message_nbclient_cannot_read_is_dropped_and_the_run_goes_on(solved, tmp_path):
    """A pre_run_cell hook that sends display data without its 'data', before every cell (the
    grader's own included): it once raised KeyError out of the grader and stopped the batch."""
    hook = ("ip = get_ipython()\n"
            "def _bad(*a, **k):\n"
            "    pub = ip.display_pub\n"
            "    pub.session.send(pub.pub_socket, 'display_data', content={'metadata': {}}, parent=pub.parent_header)\n"
            "ip.events.register('pre_run_cell', _bad)\n")
    r = grade(build(solved, tmp_path, top=[hook, "while True:\n    pass"]))
    assert r.error is None and scores(r) == FULL and r.run.cells_timed_out == [5]


def test_a_notebook_that_takes_too_long_is_cut_at_its_budget_and_graded_on_what_it_defined(solved, tmp_path):
    nb = nbformat.from_dict(solved)
    sleeps = [nbformat.v4.new_code_cell("import time\ntime.sleep(1.5)") for _ in range(6)]
    nb.cells = nb.cells + sleeps
    path = tmp_path / "01_rigid_motion.ipynb"
    nbformat.write(nb, str(path))
    start = time.monotonic()
    r = grade(path, FAST.with_(notebook_seconds=4))
    assert time.monotonic() - start < 30
    skipped = r.run.cells_skipped_over_budget
    assert skipped and set(skipped) <= set(range(len(nb.cells) - 6, len(nb.cells)))
    assert scores(r) == FULL  # what the notebook defined before the budget ran out is graded
    from grader.outputs.feedback import markdown

    assert "time budget" in markdown("mallory", [r])


def test_widget_messages_are_never_kept(solved, tmp_path):
    """25 comm_open messages of 2 MiB of 'widget state' each: nbclient would keep them all."""
    from grader.kernels.session import Session

    flood = ("pub = get_ipython().display_pub\n"
             "for i in range(25):\n"
             "    pub.session.send(pub.pub_socket, 'comm_open', content={'comm_id': str(i), 'target_name': "
             "'jupyter.widget', 'data': {'state': {'blob': 'x' * 2**21}}}, parent=pub.parent_header)\n")
    nb = nbformat.from_dict(solved)
    nb.cells.insert(4, nbformat.v4.new_code_cell(flood))
    session = Session(nb, FAST)
    try:
        session.start()
        session.run_notebook()
        assert session.client.widget_state == {} and session.log.cells_killed_kernel == []
    finally:
        session.close()


def test_a_daemon_does_not_outlive_its_kernel_even_without_the_sandbox(solved, tmp_path):
    """Without bubblewrap (Gradescope's usual container) there is no PID namespace to end: a
    double-forked daemon once kept running after grading, as the user of the next kernels."""
    if os.geteuid() != 0:
        pytest.skip("the kernel's own user needs a grader running as root")
    daemon = ("import os, time\n"
              "if os.fork() == 0:\n"
              "    os.setsid()\n"
              "    if os.fork() == 0:\n"
              "        while True:\n"
              "            time.sleep(1)\n"
              "    os._exit(0)\n"
              "time.sleep(0.2)")
    r = grade(build(solved, tmp_path, top=[daemon]), FAST.with_(sandbox=False, warm_kernels=False))
    assert r.run.isolation["unprivileged_user"] and not r.run.isolation["filesystem"]
    assert scores(r) == FULL  # and grade() checked that no process of the kernel's user is left


def test_processes_that_together_pass_the_memory_limit_are_killed(solved, tmp_path):
    """Each process keeps under its own address-space limit; together they pass the kernel's."""
    if os.geteuid() != 0:
        pytest.skip("the kernel's own user needs a grader running as root")
    # each hog says when it holds its memory, and the cell waits for all six (not a fixed time: on a
    # loaded machine six Pythons can take longer than that to start), within its own cell timeout
    hogs = ("import glob, subprocess, sys, time\n"
            "code = \"x = b'x' * 450_000_000\\nopen('hog-%d', 'w').close()\\nimport time\\ntime.sleep(60)\"\n"
            "hogs = [subprocess.Popen([sys.executable, '-c', code % i]) for i in range(6)]\n"
            "deadline = time.time() + 50\n"
            "while len(glob.glob('hog-*')) < 6 and time.time() < deadline:\n"
            "    time.sleep(0.1)\n")
    r = grade(build(solved, tmp_path, top=[hogs]), FAST.with_(cell_timeout=60))
    assert r.run.killed_for_memory is True and r.run.restarts >= 1
    assert scores(r) == FULL  # the cell that did it is skipped on the rerun
