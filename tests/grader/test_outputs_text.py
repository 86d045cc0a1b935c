"""Text the grader writes for people: scores as text, the batch's progress line, the feedback page,
and where the instructor's secret is kept and how it is checked."""

from __future__ import annotations

import io
import json
from html.parser import HTMLParser
import pytest

from grader.batch import command
from grader.batch.progress import Progress
from grader.gradescope.config import CONFIG_NAME, SECRET_NAME, ConfigError, config_for, read_config
from grader.outputs.feedback import markdown, to_html, write_feedback
from grader.outputs.numbers import score_csv, score_text
from grader.results import FirstFailure, SubmissionResult, TaskFeedback, TaskResult
from grader.seeds import check_secret, load_secret

# --- scores as text ----------------------------------------------------------------------------


@pytest.mark.parametrize("x, text, cell", [
    (4, "4", "4"), (4.0, "4", "4"), (0.0, "0", "0"), (2.5, "2.50", "2.5"), (1 / 3, "0.33", "0.3333"),
    (2 / 3, "0.67", "0.6667"), (0.1 + 0.2, "0.30", "0.3"), (12.345678, "12.35", "12.3457"),
    (2.999, "3.00", "2.999"),
    # a sum of floats a hair under a whole number: a spreadsheet gets the whole number, never "3."
    (2.9999999999999996, "3.00", "3"), (3.00004, "3.00", "3"),
])
def test_a_score_as_people_and_as_spreadsheets_read_it(x, text, cell):
    assert score_text(x) == text
    assert score_csv(x) == cell


# --- the progress line -------------------------------------------------------------------------

def _done(student, notebook="01_rigid_motion", error=None):
    return SubmissionResult(student, notebook, 0.0 if error else 4.0, 4.0, [], error=error)


class _Terminal(io.StringIO):
    def isatty(self):
        return True


class _Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_on_a_terminal_the_progress_is_one_line_redrawn_with_counts_errors_and_the_last_submission():
    out = _Terminal()
    bar = Progress(5, 2, out)
    first = out.getvalue()
    assert "2/5 graded" in first and "0 could not be graded" in first and "left" not in first
    bar.step(_done("ada"))
    bar.step(_done("ben", "03_explicit_jacobian", error="not a readable notebook"))
    bar.close()
    text = out.getvalue()
    assert text.endswith("\n") and text.count("\n") == 1  # one line, redrawn in place, ended once
    last = text.rstrip("\n").split("\r")[-1]
    assert "4/5 graded" in last and "1 could not be graded" in last and "ben/03_explicit_jacobian" in last
    assert (bar.count, bar.errors) == (4, 1)


def test_off_a_terminal_the_progress_is_plain_lines_every_twentieth_and_at_the_end():
    out, clock = io.StringIO(), _Clock()  # a pipe or a log file: no isatty
    bar = Progress(100, 10, out, clock=clock)
    for k in range(87):
        clock.now += 60 if k == 0 else 2  # the first pays for starting kernels
        bar.step(_done(f"s{k:02}"))
    bar.close()
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue() and len(lines) == 18  # 15, 20, ..., 95, then 97 at the end
    assert lines[0] == "15/100 graded · 0 could not be graded · about 3 min left · last: s04/01_rigid_motion"
    assert lines[-1] == "97/100 graded · 0 could not be graded · about 6 s left · last: s86/01_rigid_motion"


def test_the_time_left_waits_for_a_few_graded_and_leaves_out_the_first_ones_start():
    out, clock = _Terminal(), _Clock()
    bar = Progress(40, 0, out, clock=clock)
    clock.now += 300  # five minutes to the first result: the warm parents and kernels starting
    bar.step(_done("a"))
    clock.now += 3
    bar.step(_done("b"))
    assert "left" not in bar._desc()  # two results say nothing of the pace
    clock.now += 3
    bar.step(_done("c"))
    bar.close()
    assert "about 2 min left" in out.getvalue().split("\r")[-1]  # 37 to go at 3 s each, not at 102 s


def test_the_progress_line_keeps_a_student_id_from_driving_the_terminal():
    out = io.StringIO()
    bar = Progress(1, 0, out)
    bar.step(_done("eve\x1b[2J\x1b]0;owned\x07"))
    bar.close()
    assert "\x1b" not in out.getvalue() and "\x07" not in out.getvalue()
    assert "eve [2J ]0;owned /01_rigid_motion" in out.getvalue()


def test_no_stream_no_progress_line(capsys):
    bar = Progress(3, 1, None)
    bar.step(_done("ada", error="not a readable notebook"))
    bar.close()
    assert capsys.readouterr() == ("", "")
    assert (bar.count, bar.errors) == (2, 1)


# --- the feedback page -------------------------------------------------------------------------

class _Elements(HTMLParser):
    """Every element's tag and its text, in document order; and every tag seen."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.open: list[list] = []
        self.elements: list[tuple[str, str]] = []
        self.tags: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag not in ("meta",):
            self.open.append([tag, ""])

    def handle_endtag(self, tag):
        while self.open:
            name, text = self.open.pop()
            self.elements.append((name, text.strip()))
            if self.open:
                self.open[-1][1] += text  # the parent's text holds its children's
            if name == tag:
                break

    def handle_data(self, data):
        if self.open:
            self.open[-1][1] += data

    def texts(self, tag):
        return [text for name, text in self.elements if name == tag]


HOSTILE_ID = "<b>mal</b>`ory"
MESSAGE = "ValueError: <img src=x onerror=alert(1)> & `q`\n## 01_rigid_motion"


def _feedback_results():
    failing = FirstFailure(case=3, label="near a singularity", inputs={"q": [0.5, -1.25], "name": "a<b>"},
                           status="raised", message=MESSAGE)
    wrong = FirstFailure(case=1, label="a random twist", inputs={"w": [1, 2, 3]}, status="wrong", message="",
                         mistake="skew transposed",
                         hint="the signs of the off-diagonal terms are <em>swapped</em>")  # HTML outside a code span
    rigid = SubmissionResult(HOSTILE_ID, "01_rigid_motion", 1.5, 4.0, [
        TaskResult("skew", 0.5, 1.0, 10, 20, TaskFeedback({"passed": 10, "wrong": 10}, wrong)),
        TaskResult("unskew", 0.0, 1.0, 0, 20, TaskFeedback({"raised": 20}, failing)),
        TaskResult("point_velocity", 1.0, 1.0, 20, 20, TaskFeedback({"passed": 20})),
    ])
    stray = SubmissionResult(HOSTILE_ID, "my <notes>", 0.0, 0.0, [], error="not a readable notebook (<i>bad</i>)")
    return [rigid, stray]


def test_the_feedback_page_shows_what_feedback_md_says_with_every_student_string_as_text():
    results = _feedback_results()
    md = markdown(HOSTILE_ID, results)
    page = to_html(HOSTILE_ID, results)
    html = _Elements()
    html.feed(page)

    # no element but the page's own: the id, the message and the file name are text
    assert set(html.tags) <= {"html", "head", "meta", "title", "style", "body", "h1", "h2", "h3", "p", "strong",
                              "code", "table", "thead", "tbody", "tr", "th", "td", "blockquote", "pre"}
    assert "<b>" not in page and "<img" not in page and "<i>" not in page and "<em>" not in page
    assert html.texts("title") == ["Feedback for <b>mal</b>`ory"]
    assert html.texts("h1") == ["Feedback for <b>mal</b>`ory"]

    assert html.texts("h2") == ["01_rigid_motion — Skew matrices and rigid motion",
                                "my <notes> — not one of the course's notebooks"]
    assert html.texts("h3") == ["skew", "unskew"]  # a heading per task that did not pass
    assert html.texts("th") == ["task", "passed", "score"]
    assert html.texts("td") == ["skew", "10 of 20", "0.50 / 1", "unskew", "0 of 20", "0 / 1",
                                "point_velocity", "20 of 20", "1 / 1"]
    assert html.texts("blockquote") == ["ValueError: <img src=x onerror=alert(1)> & `q` ## 01_rigid_motion"]
    assert html.texts("pre") == ["w = [1, 2, 3]", "q = [0.5, -1.25]\nname = 'a<b>'"]
    assert "Score: 1.50 / 4" in html.texts("p")
    assert "This notebook could not be graded: not a readable notebook (<i>bad</i>)" in html.texts("p")
    assert ("This looks like a known mistake: skew transposed. the signs of the off-diagonal terms are "
            "<em>swapped</em>") in html.texts("p")

    # every line of feedback.md that carries words is on the page, its Markdown marks aside
    shown = " ".join(text for _, text in html.elements)
    for line in md.splitlines():
        if line.startswith("```"):  # a fence: its info string names the language, it is not shown
            continue
        words = line.strip("#> |`*").replace("**", "").replace("`", "").replace(" | ", " ").strip()
        if words and set(words) - set("- |"):
            assert all(w in shown.replace("`", "") for w in words.split()), line


# --- the instructor's secret -------------------------------------------------------------------

def test_a_short_secret_is_refused_with_the_same_words_by_grade_and_by_the_autograder(tmp_path):
    with pytest.raises(ValueError, match=r"^k\.key: a secret must hold at least 16 bytes, found 5$"):
        check_secret(b"  short\n", "k.key")
    assert check_secret(b"0123456789abcdef\n", "k.key") == b"0123456789abcdef"

    (tmp_path / "mine.key").write_text("short\n")
    with pytest.raises(ValueError, match="mine.key: a secret must hold at least 16 bytes, found 5"):
        load_secret(tmp_path / "mine.key", tmp_path)

    (tmp_path / CONFIG_NAME).write_text(json.dumps(config_for(["01_rigid_motion"])))
    (tmp_path / SECRET_NAME).write_text("short\n")
    with pytest.raises(ConfigError, match=f"{SECRET_NAME}: a secret must hold at least 16 bytes, found 5"):
        read_config(tmp_path)
    (tmp_path / SECRET_NAME).write_text("0123456789abcdef0123\n")
    assert read_config(tmp_path)[1] == b"0123456789abcdef0123"


def test_the_secret_folder_follows_xdg_config_home_else_dot_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    assert command.default_secret_dir() == tmp_path / "xdg" / "jgrade"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert command.default_secret_dir() == tmp_path / "home" / ".config" / "jgrade"
    monkeypatch.setenv("XDG_CONFIG_HOME", "")  # set but empty: as if unset
    assert command.default_secret_dir() == tmp_path / "home" / ".config" / "jgrade"
    secret, path, created = load_secret(None, command.default_secret_dir())
    assert created and path == tmp_path / "home" / ".config" / "jgrade" / "jgrade-secret.key"
    assert path.stat().st_mode & 0o077 == 0 and len(secret) == 64
    assert load_secret(None, command.default_secret_dir()) == (secret, path, False)


def test_a_students_feedback_opens_with_the_course_total_and_names_what_was_not_handed_in(tmp_path):
    handed_in = [SubmissionResult("ada", "01_rigid_motion", 3.5, 4.0, []),
                 SubmissionResult("ada", "06_singularities", 0.0, 6.0, [], error="not a readable notebook")]
    write_feedback(tmp_path, "ada", handed_in)
    text = (tmp_path / "ada" / "feedback.md").read_text()
    lines = text.splitlines()
    assert lines[2] == "Total: **3.50 / 27** over the course's 6 notebooks (4 not handed in count 0)"
    missing = [line for line in lines if line.startswith("- `")]
    assert [line.split("`")[1] for line in missing] == ["02_velocity_propagation", "03_explicit_jacobian",
                                                         "04_jacobian_frames", "05_representations"]
    assert "could not be graded" in text  # 06 was handed in: it is not among the missing
    page = (tmp_path / "ada" / "feedback.html").read_text()
    assert "Total: <strong>3.50 / 27</strong>" in page and "Not handed in" in page
