"""``jgrade serve`` in a real browser: headless Chromium (Playwright, driving the system's
``chromium``) walks through the pages as a student and an instructor do.

A real ``jgrade serve --course DIR`` on a free loopback port (one grading worker, real kernels),
started once for the module; sign-in links from ``jgrade serve students import`` and
``jgrade serve instructors add``. In the walk-through, the student signs in by clicking the
button, sees every notebook with its attempts left, chooses two files (a solved 01, a 02 with
one function wrong) and hands them in, is told both are received and queued, sees the one
waiting with its place in line, reloads until both are graded (the pages carry no script),
reads the wrong one's feedback, which names the failing function, and sees one attempt fewer
left of each. The instructor, signed in in a second browser context, sees the class page before
(the student's row, nothing handed in) and after (the student's scores). A second student
reloads the page a hand-in answers with, as a person checking on it does.

Every assertion is on what a page shows, as text a person reads; the browser must report no
Content-Security-Policy violation, no console error and no page error, and every page must
carry the CSP. A screenshot of every step goes to ``$JGRADE_TEST_ARTIFACTS`` (else
``build/test-artifacts/service/``), named by test and step, with the service's log beside them.
"""

from __future__ import annotations

import io
import os
import re
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import psutil
import pytest

from browser import CHROMIUM
from exercises.catalog import EXERCISES
from grader.course import cells, solve
from grader.outputs.numbers import score_text
from grader.service import command
from servicebench import free_port
from test_serve_end_to_end import Service

pytestmark = [pytest.mark.kernel,
              pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (make test installs it: "
                                                          "tools/install-report-browser.sh)")]
playwright_sync = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (the 'dev' extra)")

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = Path(os.environ.get("JGRADE_TEST_ARTIFACTS") or ROOT / "build" / "test-artifacts" / "service")
SOLVED, WRONG = "01_rigid_motion", "02_velocity_propagation"
WRONG_FUNCTION = "tip_twist"
#: tip_twist as a student who forgot to rotate the twist into the base frame writes it
WRONG_ANSWER = '''
def tip_twist(dh, joint_types, q, qd):
    omega, v = propagate_velocities(dh, joint_types, q, qd)
    return np.concatenate([v[-1], omega[-1]])   # still in frame n
'''
#: The most the walk-through may take, the service's start and two gradings included.
BUDGET_SECONDS = 60
CAPACITY = 5  # the default bucket (grader/service/settings.py)
#: Chromium as the tests drive it: the system's, no sandbox (a container), loopback only.
CHROMIUM_ARGS = ["--no-sandbox", "--disable-dev-shm-usage", "--no-proxy-server"]


@dataclass
class Served:
    """The module's running service, the notebooks its students hand in, and the browser."""

    course: Path
    base: str
    solved: Path
    wrong: Path
    browser: object
    setup_seconds: float


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """``jgrade serve`` on a free loopback port and one headless Chromium, both stopped at the end,
    with every process the service started; the service's log is kept with the screenshots."""
    started = time.monotonic()
    folder = tmp_path_factory.mktemp("browser")
    course, port = folder / "course", free_port()
    solved, wrong = hand_ins(folder)
    log = folder / "serve.log"
    service = Service(course, port, log)
    left = []
    try:
        service.ready()
        with playwright_sync.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, timeout=30_000, args=CHROMIUM_ARGS)
            try:
                yield Served(course, f"http://127.0.0.1:{port}", solved, wrong, browser, time.monotonic() - started)
            finally:
                browser.close()
    finally:
        family = _family(service.process.pid)
        service.stop()
        _, left = psutil.wait_procs(family, timeout=10)
        for process in left:  # ours, by pid: reported below, not left running
            process.kill()
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        shutil.copy(log, ARTIFACTS / "browser-serve.log")
    assert not left, f"left running after the service stopped: {[(p.pid, p.name()) for p in left]}"


def hand_ins(folder: Path) -> tuple[Path, Path]:
    """A solved 01, and a solved 02 with ``tip_twist`` wrong, under the names a student saves them."""
    solve.main(out=folder / "solved")
    solved = folder / "solved" / f"{SOLVED}.ipynb"
    nb = cells.read(folder / "solved" / f"{WRONG}.ipynb")
    (answer,) = [c for c in nb.cells if cells.role(c) == "answer" and cells.function_of(c) == WRONG_FUNCTION]
    answer.source = WRONG_ANSWER.strip() + "\n"
    wrong = folder / "mine" / f"{WRONG}.ipynb"
    wrong.parent.mkdir()
    cells.write(nb, wrong)
    return solved, wrong


def student_link(served: Served, login: str, name: str) -> str:
    """A new student's sign-in link, as ``jgrade serve students import`` prints it."""
    roster = served.course.parent / f"roster-{login}.csv"
    roster.write_text(f"login,name\n{login},{name}\n")
    out = io.StringIO()
    assert command.import_students(course=served.course, roster=roster, base_url=served.base, stream=out) == 0
    (line,) = out.getvalue().splitlines()[1:]
    assert line.startswith(f"{login},{name},{served.base}/signin/"), line
    return line.rsplit(",", 1)[1]


def instructor_link(served: Served) -> str:
    """The instructor's sign-in link, as ``jgrade serve instructors add`` prints it."""
    out = io.StringIO()
    assert command.add_instructor(course=served.course, login="grace", name="Grace Hopper", base_url=served.base,
                                  stream=out) == 0
    link = out.getvalue().strip()
    assert link.startswith(f"{served.base}/instructor/signin/"), link
    return link


class Steps:
    """Screenshots of one test, one a step, numbered in the order taken: ``browser-<test>-<nn>-<step>.png``."""

    def __init__(self, folder: Path, test: str):
        self.folder, self.test = folder, test
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.glob(f"browser-{test}-*"):  # this test's files of an earlier run, and only those
            old.unlink()
        self.taken: list[str] = []
        self.started = time.monotonic()

    def shot(self, page, name: str) -> str:
        file = f"browser-{self.test}-{len(self.taken) + 1:02d}-{name}.png"
        page.screenshot(path=str(self.folder / file), full_page=True)
        self.taken.append(file)
        print(f"{time.monotonic() - self.started:6.1f} s  {file}")
        return file


class Watched:
    """What a browser context's pages reported: console errors (CSP violations among them) and page errors."""

    def __init__(self):
        self.problems: list[str] = []

    def watch(self, page) -> None:
        page.on("console", lambda m: self.problems.append(f"console {m.type}: {m.text} ({page.url})")
                if m.type in ("error", "warning") or "Content Security Policy" in m.text else None)
        page.on("pageerror", lambda e: self.problems.append(f"page error: {e} ({page.url})"))
        page.on("response", lambda r: self.problems.append(f"missing CSP: {r.url}")
                if r.request.resource_type == "document" and r.url.startswith("http://127.0.0.1")
                and "default-src 'none'" not in (r.header_value("content-security-policy") or "") else None)


def text_of(page) -> str:
    """The page's text as a person reads it (whitespace made single spaces)."""
    return re.sub(r"\s+", " ", page.inner_text("body"))


def notebook_text(page, name: str) -> str:
    """The text of one notebook's section of the student's page."""
    return re.sub(r"\s+", " ", page.inner_text(section_of(name))).strip()


def reload_until(page, done, seconds: float, steps: Steps, name: str) -> None:
    """Reload ``page`` as a student does, every second, until ``done(text)``; a screenshot at the end."""
    deadline = time.monotonic() + seconds
    while not done(text_of(page)):
        if time.monotonic() > deadline:
            steps.shot(page, name + "-gave-up")
            raise AssertionError(f"{name}: not shown after {seconds} s; the page says: {text_of(page)[:1500]}")
        time.sleep(1)
        page.reload()
    steps.shot(page, name)


def test_a_student_hands_in_in_a_real_browser_and_the_instructor_sees_the_class(served):
    started = time.monotonic()
    steps = Steps(ARTIFACTS, "walk")
    student, teacher = Watched(), Watched()
    link, teacher_link = student_link(served, "ada", "Ada Lovelace"), instructor_link(served)
    them = served.browser.new_context(viewport={"width": 1100, "height": 900})
    me = served.browser.new_context(viewport={"width": 1100, "height": 900})
    try:
        walk(them, me, steps, student, teacher, link, teacher_link, served.solved, served.wrong)
    except BaseException:
        for context in (them, me):  # what each page showed when the walk stopped
            for page in context.pages:
                steps.shot(page, "at-failure")
        raise
    finally:
        them.close()
        me.close()
    assert student.problems == [], student.problems
    assert teacher.problems == [], teacher.problems
    took = served.setup_seconds + time.monotonic() - started
    assert took < BUDGET_SECONDS, f"the walk-through took {took:.0f} s"


def test_reloading_the_page_of_a_hand_in_hands_nothing_in_again(served):
    steps = Steps(ARTIFACTS, "resubmit")
    watched = Watched()
    context = served.browser.new_context(viewport={"width": 1100, "height": 900})
    context.set_default_timeout(15_000)
    try:
        page = context.new_page()
        watched.watch(page)
        page.goto(student_link(served, "ben", "Ben Reloader"))
        page.get_by_role("button", name="Sign in", exact=True).click()
        page.wait_for_url("**/")
        page.set_input_files("input[name=notebooks]", [str(served.solved)])
        page.get_by_role("button", name="Hand in", exact=True).click()
        page.wait_for_url("**/submit")
        steps.shot(page, "handed-in")
        assert f"{SOLVED}.ipynb: received as {SOLVED}, attempt 1, and queued." in text_of(page)
        page.reload()  # a student checking on it: Chromium resends the form (a person is asked, and says yes)
        steps.shot(page, "reloaded")
        assert "this form was already sent, so nothing was handed in again" in text_of(page)
        page.goto(served.base + "/")
        steps.shot(page, "their-page")
        mine = notebook_text(page, SOLVED)
        assert watched.problems == [], watched.problems
        assert f"Attempts left: {CAPACITY - 1} of {CAPACITY}" in mine, mine
    finally:
        context.close()


def walk(them, me, steps: Steps, student: Watched, teacher: Watched, link: str, teacher_link: str,
         solved: Path, wrong: Path) -> None:
    """The walk-through itself: the instructor's browser context (``them``) and the student's (``me``)."""
    for context in (them, me):
        context.set_default_timeout(15_000)

    # the instructor signs in (a browser of their own) and sees the class before anyone hands in
    desk = them.new_page()
    teacher.watch(desk)
    desk.goto(teacher_link)
    assert "Sign in as Grace Hopper, instructor" in text_of(desk)
    steps.shot(desk, "instructor-sign-in-link")
    desk.get_by_role("button", name="Sign in", exact=True).click()
    desk.wait_for_url("**/instructor/")
    before = text_of(desk)
    steps.shot(desk, "instructor-class-before")
    assert "The class" in before and "Students by total, lowest first" in before, before
    assert class_row(desk, "ada") == "ada 0" + " not handed in" * len(EXERCISES)  # on the roster, nothing yet
    assert f"{WRONG} {WRONG_FUNCTION}" not in re.sub(r"\s+", " ", desk.inner_text("body"))  # no 02 graded yet

    # the student opens their link and signs in by clicking the button
    page = me.new_page()
    student.watch(page)
    page.goto(link)
    assert "Sign in as Ada Lovelace" in text_of(page)
    steps.shot(page, "student-sign-in-link")
    page.get_by_role("button", name="Sign in", exact=True).click()
    page.wait_for_url("**/")
    home = text_of(page)
    steps.shot(page, "student-signed-in")
    assert "Your notebooks" in home and "Ada Lovelace (ada)" in home
    for name, exercise in EXERCISES.items():  # every notebook, its title, its attempts left, nothing yet
        section = notebook_text(page, name)
        assert section.startswith(f"{name} — {exercise.title}"), section
        assert f"Attempts left: {CAPACITY} of {CAPACITY}" in section and "Nothing handed in yet." in section

    # two files chosen in the form, handed in at once
    page.set_input_files("input[name=notebooks]", [str(solved), str(wrong)])
    steps.shot(page, "student-files-chosen")
    page.get_by_role("button", name="Hand in", exact=True).click()
    page.wait_for_url("**/submit")
    handed = text_of(page)
    steps.shot(page, "student-handed-in")
    assert "Your hand-in" in handed
    for name in (SOLVED, WRONG):
        assert f"{name}.ipynb: received as {name}, attempt 1, and queued." in handed, handed

    # back on their page: one attempt fewer of each, 02 queued with its place in line (one worker: 01 goes first)
    page.get_by_role("link", name="Back to your page").click()
    page.wait_for_url("**/")
    queued = {name: notebook_text(page, name) for name in (SOLVED, WRONG)}
    steps.shot(page, "student-queued")
    assert re.search(r"queued \(1st in line\)|being graded", queued[SOLVED]), queued[SOLVED]
    assert re.search(r"queued \((1st|2nd) in line\)", queued[WRONG]), queued[WRONG]
    for name in (SOLVED, WRONG):
        assert f"Attempts left: {CAPACITY - 1} of {CAPACITY}" in queued[name], queued[name]
    # the attempt's own page says where it is
    page.locator(section_of(WRONG)).get_by_role("link", name="1", exact=True).click()
    page.wait_for_url("**/attempts/*")
    waiting = text_of(page)
    steps.shot(page, "student-attempt-waiting")
    assert f"{WRONG} — {EXERCISES[WRONG].title}: attempt 1" in waiting and "received, and kept" in waiting
    assert re.search(r"Queued: \d+(st|nd|rd|th) in line\. This page refreshes itself|Being graded now|Graded:", waiting), waiting
    page.get_by_role("link", name="Back to your page").click()
    page.wait_for_url("**/")

    # reloading, as a student would, until both are graded
    def both_graded(_: str) -> bool:
        states = [page.inner_text(f"{section_of(name)} td:nth-child(4)") for name in (SOLVED, WRONG)]
        return states == ["graded", "graded"]

    reload_until(page, both_graded, 45, steps, "student-graded")
    mine = {name: notebook_text(page, name) for name in EXERCISES}
    assert "your grade is your best attempt: 4 / 4 (attempt 1)" in mine[SOLVED], mine[SOLVED]
    got = re.search(r"your grade is your best attempt: ([\d.]+) / (\d+) \(attempt 1\)", mine[WRONG])
    assert got and float(got.group(1)) < int(got.group(2)) == EXERCISES[WRONG].max_score, mine[WRONG]
    wrong_score = got.group(1)  # as the pages write it (tip_twist may pass a few of its cases)
    for name in EXERCISES:  # one attempt fewer of each notebook handed in, and when it comes back; the others untouched
        if name in (SOLVED, WRONG):
            assert re.search(rf"Attempts left: {CAPACITY - 1} of {CAPACITY} · the next comes "
                             r"\d{4}-\d\d-\d\d \d\d:\d\d UTC \(in (59|60) min\)", mine[name]), mine[name]
        else:
            assert f"Attempts left: {CAPACITY} of {CAPACITY} · one more every 1 h" in mine[name], mine[name]

    # the wrong one's feedback names the failing function; the other function of 02 passed every case
    page.locator(f"{section_of(WRONG)} td:last-child a").click()  # its score: the link to its feedback
    page.wait_for_url("**/feedback")
    feedback = text_of(page)
    steps.shot(page, "student-feedback-wrong")
    assert "Feedback for ada" in feedback and f"{WRONG} — {EXERCISES[WRONG].title}" in feedback
    assert f"Score: {wrong_score} / {EXERCISES[WRONG].max_score:g}" in feedback, feedback
    failed = re.search(rf"{WRONG_FUNCTION} (\d+) of (\d+)", feedback)  # its row in the table of tasks
    assert failed and int(failed.group(1)) < int(failed.group(2)), feedback
    assert re.search(r"propagate_velocities (\d+) of \1 ", feedback), feedback
    assert page.get_by_role("heading", name=WRONG_FUNCTION, exact=True).count() == 1  # the section on what failed
    assert "First failing case" in feedback and "Inputs, to try it yourself" in feedback
    page.go_back()  # the browser's Back: the feedback page has no link to the student's page (a finding)
    page.wait_for_url("**/")

    # the instructor reloads the class page: the student's row and scores are there
    row = (f"ada {score_text(4 + float(wrong_score))} 4 · 1 att. {wrong_score} · 1 att."
           + " not handed in" * (len(EXERCISES) - 2))
    reload_until(desk, lambda _: class_row(desk, "ada") == row, 30, steps, "instructor-class-after")
    tasks = re.sub(r"\s+", " ", desk.inner_text("section#tasks"))
    assert f"{WRONG} {WRONG_FUNCTION} 1 0 (0 %)" in tasks, tasks
    desk.get_by_role("link", name="ada", exact=True).click()
    desk.wait_for_url("**/instructor/students/*")
    steps.shot(desk, "instructor-student-page")
    theirs = text_of(desk)
    assert "Ada Lovelace (ada)" in theirs
    for name in (SOLVED, WRONG):
        assert f"Attempts left: {CAPACITY - 1} ({CAPACITY - 1} of the {CAPACITY} the bucket holds)" \
            in re.sub(r"\s+", " ", desk.inner_text(section_of(name)))


def _family(pid: int) -> list:
    """The processes the service started (its grading workers, their kernels), while it runs."""
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def section_of(notebook: str) -> str:
    """The selector of a notebook's section (its id starts with a digit: no ``#`` selector)."""
    return f'section[id="{notebook}"]'


def class_row(page, login: str) -> str:
    """The class page's row of one student, as its cells read."""
    (row,) = [text for r in page.locator("section#students tr").all()[1:]
              if (text := re.sub(r"\s+", " ", r.inner_text()).strip()).split(" ", 1)[0] == login]
    return row
