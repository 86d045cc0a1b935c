"""``jgrade similarity`` on what a hostile or careless class hands in.

Student ids are folder names and file names are the students' too: they, and every line of
code, reach the page only as text, and the CSV files never hold a live formula. A file that
cannot be read, is not a course notebook, or is a link is listed as not compared, with the
reason, and the others are compared as usual. A notebook stuffed with code is compared up to
its first ``max_code_chars`` characters of code, and the page says what was left out. Nothing
here starts a kernel.
"""

from __future__ import annotations

import csv
import os

import nbformat
import pytest

from grader import cli
from grader.course import cells
from grader.course.styles import answer_styles, disguised, student_notebook
from grader.layout import NOTEBOOKS_DIR
from grader.options import SimilarityOptions

from browser import CHROMIUM, alive_with, chromium

NB = "01_rigid_motion"
STYLES = answer_styles()[NB]
XSS = "<img src=x onerror=alert(1)>"
SCRIPT = "</pre><script>alert(1)</script>"
FORMULA = '=HYPERLINK("evil.example")'


def answers(k: int) -> dict[str, str]:
    return {t: styles[sorted(styles)[k]] for t, styles in STYLES.items()}


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile")
    subs = root / "submissions"
    released = cells.read(NOTEBOOKS_DIR / f"{NB}.ipynb")
    source = answers(1)
    # the original, with a comment that would close the page's <pre> and open a script
    marked = dict(source, point_velocity_in_base=source["point_velocity_in_base"].replace("    return", f"    # {SCRIPT}\n    return", 1))
    cells.write(student_notebook(released, marked), subs / XSS / f"{NB} {XSS}.ipynb")
    copied = {t: disguised(src, seed=3) for t, src in source.items()}
    cells.write(student_notebook(released, copied), subs / FORMULA / f"{NB}.ipynb")
    cells.write(student_notebook(released, answers(2)), subs / "honest" / f"{NB}.ipynb")
    # a notebook stuffed with code: a long line, and far more code than a document keeps
    stuffed = student_notebook(released, answers(3))
    stuffed.cells.append(nbformat.v4.new_code_cell("x = [" + "1, " * 5000 + "]"))
    stuffed.cells.append(nbformat.v4.new_code_cell("\n".join(f"v{i} = np.cross(v{i - 1}, [1, 2, 3]) * {i}"
                                                             for i in range(1, 20000))))
    cells.write(stuffed, subs / "stuffer" / f"{NB}.ipynb")
    odd = subs / "odd"
    odd.mkdir()
    (odd / f"{NB}.ipynb").write_text('{"cells": [', encoding="utf-8")  # cut short
    (odd / "notes.ipynb").write_text(nbformat.writes(nbformat.v4.new_notebook()), encoding="utf-8")
    os.symlink(NOTEBOOKS_DIR / f"{NB}.ipynb", odd / "02_velocity_propagation.ipynb")
    # a lone surrogate in a cell (valid JSON, not encodable as UTF-8); a cell whose source is not text
    (subs / "surrogate").mkdir()
    (subs / "surrogate" / f"{NB}.ipynb").write_text(
        '{"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": ['
        '{"cell_type": "code", "id": "a", "metadata": {}, "outputs": [], "execution_count": null,'
        ' "source": "def skew(w):\\n    return \'\\ud800\' * 3 + str(np.cross(w, [0, 0, 1]))\\n"}]}', encoding="utf-8")
    (subs / "surrogate" / "02_velocity_propagation.ipynb").write_text(
        '{"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": ['
        '{"cell_type": "code", "id": "b", "metadata": {}, "outputs": [], "execution_count": null, "source": [1, 2]}]}',
        encoding="utf-8")
    out = root / "out"
    assert cli.main(["similarity", str(subs), "--out", str(out), "--workers", "1", "--threshold", "0.5"]) == 0
    return out


def test_names_and_code_reach_the_page_only_as_text(hostile):
    page = (hostile / "similarity.html").read_text(encoding="utf-8")
    assert "<script" not in page.lower() and "<img" not in page.lower()
    assert "&lt;img src=x onerror=alert(1)&gt;" in page
    assert "&lt;/pre&gt;&lt;script&gt;alert(1)&lt;/script&gt;" in page  # the comment, shown as written
    assert page.count("<pre") == page.count("</pre>")


def test_the_copy_is_shown_even_under_a_hostile_name(hostile):
    page = (hostile / "similarity.html").read_text(encoding="utf-8")
    assert "=HYPERLINK(&#34;evil.example&#34;)" in page and "<mark>" in page


def test_no_csv_cell_is_a_formula(hostile):
    with open(hostile / "similarity" / f"{NB}.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    assert rows[1:]
    for row in rows[1:]:
        for cell in row:
            assert not cell.startswith(("=", "+", "-", "@")), cell
    assert any(cell == "'" + FORMULA for row in rows for cell in row)


def test_what_cannot_be_compared_is_listed_with_its_reason(hostile):
    page = (hostile / "similarity.html").read_text(encoding="utf-8")
    assert "not a readable notebook" in page and "not one of the course&#39;s notebooks" in page
    assert "symbolic link" in page


def test_a_lone_surrogate_is_compared_as_a_question_mark(hostile):
    page = (hostile / "similarity.html").read_text(encoding="utf-8")
    assert "surrogate (02_velocity_propagation.ipynb)" not in page  # not readable: listed, not compared
    assert page.count("<td>surrogate</td><td>02_velocity_propagation.ipynb</td>") == 1
    with open(hostile / "similarity" / f"{NB}.csv", newline="", encoding="utf-8") as f:
        assert any(row["a"] == "surrogate" or row["b"] == "surrogate" for row in csv.DictReader(f))


def test_a_stuffed_notebook_is_cut_and_says_so(hostile):
    page = (hostile / "similarity.html").read_text(encoding="utf-8")
    assert "1 line(s) longer than 1000 characters of code" in page
    assert f"code past a document&#39;s first {SimilarityOptions().max_code_chars} characters of code" in page


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (make test installs it: tools/install-report-browser.sh)")
def test_the_page_in_a_real_browser(hostile, tmp_path):
    from matplotlib.image import imread

    page = hostile / "similarity.html"
    profile = tmp_path / "chromium-profile"
    dom = chromium(profile, "--dump-dom", page.as_uri())
    assert 'id="method"' in dom and 'id="not-compared"' in dom and f'id="{NB}-whole"' in dom
    assert "<script" not in dom.lower() and "<img" not in dom.lower()  # text, never an element
    assert dom.count('class="pair"') >= 1 and dom.count('<pre class="code-a">') == dom.count('<pre class="code-b">')
    assert "<mark>" in dom.split('<pre class="code-a">', 1)[1] and "<mark>" in dom.split('<pre class="code-b">', 1)[1]
    shot = tmp_path / "shot.png"
    chromium(profile, "--window-size=1280,2400", f"--screenshot={shot}", page.as_uri())
    pixels = imread(shot)[..., :3]
    marked = (abs(pixels - [1.0, 210 / 255, 122 / 255]).max(axis=-1) < 0.03).sum()
    assert marked > 2000  # the shared code's highlight was painted
    assert alive_with(str(profile)) == []
